"""The one progress line of every long command: `jettison run` and the run tools.

On a terminal a counting command (report, export-vtk, export-foxglove, replay,
inspect) shows a tqdm bar, as people expect from the terminal (count, rate, time
left); the launcher's run status is its own line, redrawn in place. Into a log file
(not a terminal) only the final line is written, or, with `log_every`, lines as
often as a log can bear.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

MIN_INTERVAL_S = 0.5  # redraw at most twice a second: cheap even in tight loops
LOG_PERIOD_S = 30.0  # into a log, with `log_every`: a line at least this often


class Progress:
    """Counting (the tools): `Progress("replay", total)`, then `update(done)` often and
    `close()` once: on a terminal a tqdm bar, into a log the final line "replay: 400/400
    (100 %), 1.2 s". Any other line (the launcher's run status): `show(text, fraction,
    state, final)`, redrawn in place on a terminal at most every `redraw_s` but always
    when the state changes and at the end.

    Into a log (`stream`, default stderr, not a terminal) only the final line is written,
    unless `log_every` is set: then a line whenever the progress has grown by that
    fraction, the state has changed, or LOG_PERIOD_S has passed. Silent when `enabled`
    is false (tests, --quiet).
    """

    def __init__(self, label: str = "", total: int | None = None, enabled: bool = True,
                 stream: TextIO | None = None, redraw_s: float = MIN_INTERVAL_S,
                 log_every: float | None = None, unit: str = "msg"):
        self.label, self.total, self.enabled, self.unit = label, total, enabled, unit
        self._bar = None  # the tqdm bar of a counting command on a terminal
        self.stream = sys.stderr if stream is None else stream
        self.live = self.stream.isatty()
        self.redraw_s, self.log_every = redraw_s, log_every
        self.started = time.monotonic()
        self.done = 0
        self.last_draw = 0.0
        self.last_logged = (-1.0, "")  # progress, state

    def update(self, done: int) -> None:
        self.done = done
        if self.enabled and self.live:  # tqdm decides itself when to redraw (mininterval)
            bar = self._tqdm()
            bar.update(done - bar.n)
        # Most calls draw nothing: decide that before any arithmetic, for tight loops.
        elif self.enabled and self.log_every is not None and self._due(
                self._fraction(), "", final=False):
            self._write(self._count_text(), final=False)

    def close(self) -> None:
        if self.enabled and self.live:
            bar = self._tqdm()
            bar.update(self.done - bar.n)
            bar.close()
        elif self._due(self._fraction(), "", final=True):
            self._write(self._count_text(), final=True)

    def _tqdm(self):
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(total=self.total, desc=self.label, unit=self.unit, file=self.stream,
                             mininterval=self.redraw_s, dynamic_ncols=True, leave=True)
        return self._bar

    def show(self, text: str, fraction: float | None = None, state: str = "",
             final: bool = False) -> None:
        if self._due(fraction, state, final):
            self._write(text, final)

    def _due(self, fraction: float | None, state: str, final: bool) -> bool:
        if not self.enabled:
            return False
        now, (logged, last_state) = time.monotonic(), self.last_logged
        changed = state != last_state
        if self.live:
            due = final or changed or now - self.last_draw >= self.redraw_s
        elif self.log_every is None:
            due = final
        else:  # a final status is a change of state: it needs no rule of its own here
            grown = fraction is not None and fraction - logged >= self.log_every
            due = changed or grown or now - self.last_draw >= LOG_PERIOD_S
        if due:
            self.last_draw, self.last_logged = now, (logged if fraction is None else fraction, state)
        return due

    def _write(self, text: str, final: bool) -> None:
        if self.live:  # back to the line's start and clear it: the new text may be shorter
            self.stream.write("\r\033[K" + text + ("\n" if final else ""))
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def _fraction(self) -> float | None:
        return self.done / self.total if self.total else None

    def _count_text(self) -> str:
        elapsed = time.monotonic() - self.started
        if self.total:
            text = f"{self.label}: {self.done}/{self.total} ({100.0 * self.done / self.total:.0f} %)"
        else:
            text = f"{self.label}: {self.done}"
        return f"{text}, {elapsed:.1f} s"
