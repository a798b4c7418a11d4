"""`python -m jettison.tools COMMAND ...` is `jettison COMMAND ...`: one command line."""

from __future__ import annotations

from jettison.cli import main

__all__ = ["main"]
