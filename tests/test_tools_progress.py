"""The one Progress class: a tqdm bar on a terminal, one final line into a log, nothing
when disabled; the launcher's status line keeps its in-place redraw."""

from __future__ import annotations

import io

from jettison.tools.progress import Progress


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def _count(stream, enabled=True, total=400):
    progress = Progress("reading run.mcap", total, enabled, stream=stream, redraw_s=0.0)
    for n in range(1, total + 1):
        progress.update(n)
    progress.close()
    return stream.getvalue()


def test_terminal_shows_a_tqdm_bar_that_ends_full():
    text = _count(Terminal())
    last = text.replace("\r", "\n").strip().splitlines()[-1]
    assert last.startswith("reading run.mcap: 100%") and "400/400" in last and "msg" in last
    assert text.count("\r") > 1  # redrawn in place while counting
    assert text.endswith("\n")  # the bar is left on screen, the next line starts clean


def test_a_log_gets_only_the_final_line():
    lines = _count(io.StringIO()).splitlines()
    assert len(lines) == 1 and lines[0].startswith("reading run.mcap: 400/400 (100 %), ")


def test_disabled_is_silent():
    assert _count(Terminal(), enabled=False) == "" and _count(io.StringIO(), enabled=False) == ""


def test_status_lines_redraw_in_place_on_a_terminal():
    stream = Terminal()
    status = Progress(stream=stream, redraw_s=0.0, log_every=0.1)
    status.show("t = 0.1 s", 0.1, "running")
    status.show("t = 1.1 s", 1.0, "completed", final=True)
    assert stream.getvalue() == "\r\033[Kt = 0.1 s\r\033[Kt = 1.1 s\n"
