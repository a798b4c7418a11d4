"""The run tools: `jettison inspect`, `replay`, `report`, `export-foxglove`.

Each command's module has `add_cli(subparsers)`, which registers the subcommand with
`set_defaults(func=...)` (func(args) returns an exit code); `jettison.cli.COMMANDS`
lists them with every other command. Nothing is imported here, so that a tool's
module, or `progress` for the launcher, comes without the others.
"""
