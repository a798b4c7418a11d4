"""Helpers for tests that start jettison's processes: find them, wait for a condition."""

from __future__ import annotations

import time
from pathlib import Path


def pids_of(*words: str) -> list[int]:
    """Processes whose command line holds every word."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if all(w in cmdline for w in words):
            found.append(int(entry.name))
    return found


def wait_for(predicate, timeout: float) -> bool:
    """True once predicate() is, False after `timeout` s."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.02)
    return False
