"""Until the main CLI lists them: `python -m jettison.tools COMMAND ...`."""

from __future__ import annotations

import argparse
import sys

from . import COMMANDS


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="jettison")
    sub = parser.add_subparsers(dest="command", required=True)
    for add_cli in COMMANDS:
        add_cli(sub)
    args = parser.parse_args(argv if argv is not None else sys.argv[1:])
    try:
        return args.func(args)
    except ValueError as err:
        print(f"jettison: error: {err}", file=sys.stderr)
        return 2
