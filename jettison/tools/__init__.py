"""The run tools: `jettison inspect`, `replay`, `report`, `export-foxglove`.

Each command's module has `add_cli(subparsers)`, which registers the subcommand with
`set_defaults(func=...)` (func(args) returns an exit code). Heavy imports
(matplotlib) happen inside the command functions, so that listing the commands
costs nothing. Each also runs alone: `python -m jettison.tools.inspect inspect RUN.mcap`.
"""

from __future__ import annotations


def _add_inspect(subparsers) -> None:
    from .inspect import add_cli

    add_cli(subparsers)


def _add_replay(subparsers) -> None:
    from .replay import add_cli

    add_cli(subparsers)


def _add_report(subparsers) -> None:
    from .report import add_cli

    add_cli(subparsers)


def _add_foxglove(subparsers) -> None:
    from .foxglove import add_cli

    add_cli(subparsers)


COMMANDS = [_add_inspect, _add_replay, _add_report, _add_foxglove]
