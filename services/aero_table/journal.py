"""The aero-table build's journal: each solved pose's result as it comes, so a build that
is killed or crashes goes on where it stopped (`jettison aero-table build` resumes from
it), and only the build it belongs to reads it."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np


def scenario_digest(scenario: dict) -> str:
    """SHA-256 of the resolved scenario, less where it was read from (meta)."""
    body = json.dumps({k: v for k, v in scenario.items() if k != "meta"}, sort_keys=True)
    return hashlib.sha256(body.encode()).hexdigest()


def journal_key(scenario: dict, grid: dict, preset: str, min_clearance_m: float) -> str:
    """What a journal's points depend on: the resolved scenario, the grid, preset, clearance."""
    body = json.dumps({"scenario": scenario_digest(scenario),
                       "grid": {k: np.asarray(v).tolist() for k, v in grid.items()},
                       "preset": preset, "min_clearance_m": min_clearance_m}, sort_keys=True)
    return hashlib.sha256(body.encode()).hexdigest()


class PointJournal:
    """Each solved point's result, one JSON line each, after a first line with the key."""

    def __init__(self, path: Path | None, key: str):
        self.path, self.key = path, key

    def start(self) -> dict[tuple, dict]:
        """The points a journal of the same key holds; else a new journal (none: {})."""
        if self.path is None:
            return {}
        known = self._read()
        if not known:
            self.path.write_text(json.dumps({"key": self.key}) + "\n")
        return known

    def _read(self) -> dict[tuple, dict]:
        if not self.path.exists():
            return {}
        entries = [_json_or_none(line) for line in self.path.read_text().splitlines()]
        if not entries or not entries[0] or entries[0].get("key") != self.key:
            return {}  # another build's, or none: started over
        # Only the last line can be cut short (by a kill): the points before it stand.
        return {tuple(e["idx"]): e["out"] for e in entries[1:] if e is not None}

    def add(self, idx: tuple, out: dict) -> None:
        if self.path is not None:
            with open(self.path, "a") as f:
                f.write(json.dumps({"idx": list(idx), "out": out}) + "\n")


def _json_or_none(line: str) -> dict | None:
    try:
        return json.loads(line)
    except json.JSONDecodeError:
        return None
