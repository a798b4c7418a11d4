"""The run tools: `jettison inspect`, `replay`, `report`, `export-foxglove`.

Each command's module has `add_cli(subparsers)`, which registers the subcommand with
`set_defaults(func=...)` (func(args) returns an exit code). Heavy imports
(matplotlib) happen inside the command functions. Each also runs alone, e.g.
`python -m jettison.tools.inspect inspect RUN.mcap`.
"""

from __future__ import annotations

from . import foxglove, inspect, replay, report

COMMANDS = [inspect.add_cli, replay.add_cli, report.add_cli, foxglove.add_cli]
