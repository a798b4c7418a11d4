"""The tools' command-line surface: every command registers through COMMANDS."""

from __future__ import annotations

import argparse

from jettison.tools import COMMANDS


def test_every_command_registers_with_a_function_returning_an_exit_code():
    """The main CLI adds each tool with add_cli(subparsers); each parses its documented
    arguments and sets func."""
    parser = argparse.ArgumentParser(prog="jettison")
    sub = parser.add_subparsers(dest="command", required=True)
    for add_cli in COMMANDS:
        add_cli(sub)
    cases = {
        "inspect": ["inspect", "run.mcap", "--json"],
        "replay": ["replay", "run.mcap", "--speed", "2", "--topics", "state/*", "--run-id", "n",
                   "--connect", "tcp/127.0.0.1:7447", "--wait", "all", "--serve-join"],
        "report": ["report", "run.mcap", "--compare", "a.mcap", "b.mcap", "--out", "dir"],
        "export-foxglove": ["export-foxglove", "run.mcap", "out.mcap"],
    }
    for name, argv in cases.items():
        args = parser.parse_args(argv)
        assert args.command == name and callable(args.func)
    replay = parser.parse_args(cases["replay"])
    assert replay.speed == 2.0 and replay.topics == ["state/*"]
    assert replay.connect == ["tcp/127.0.0.1:7447"]
    assert parser.parse_args(cases["report"]).compare == ["a.mcap", "b.mcap"]
