"""A one-line progress display on stderr for the long tool commands."""

from __future__ import annotations

import sys
import time

MIN_INTERVAL_S = 0.5  # redraw at most twice a second: cheap even in tight loops


class Progress:
    """`Progress("replay", total)`, then `update(done)` often and `close()` once.

    Silent when `enabled` is false (tests, --quiet). On a terminal the line is redrawn
    in place (carriage return); into a log file only the final line is written, by
    `close()`.
    """

    def __init__(self, label: str, total: int | None, enabled: bool = True):
        self.label, self.total, self.enabled = label, total, enabled
        self.started = time.monotonic()
        self.last_draw = 0.0
        self.done = 0
        self.live = sys.stderr.isatty()

    def update(self, done: int) -> None:
        self.done = done
        now = time.monotonic()
        if self.enabled and self.live and now - self.last_draw >= MIN_INTERVAL_S:
            self.last_draw = now
            self._draw(end="\r")

    def close(self) -> None:
        if self.enabled:
            self._draw(end="\n")

    def _draw(self, end: str) -> None:
        elapsed = time.monotonic() - self.started
        if self.total:
            text = f"{self.label}: {self.done}/{self.total} ({100.0 * self.done / self.total:.0f} %)"
        else:
            text = f"{self.label}: {self.done}"
        print(f"{text}, {elapsed:.1f} s", end=end, file=sys.stderr, flush=True)
