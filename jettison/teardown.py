"""Stopping a run's processes, on every path (completed, failed, interrupted): in order,
so that the recorder's file gets the final status and counts, and within 3 s.

1. The coordinator, if still running, gets SIGTERM: it publishes the final status
   ("interrupted"), on which every participant leaves by itself.
2. The participants get PARTICIPANTS_S to leave; then SIGTERM, then SIGKILL.
3. The recorder gets until RECORDER_S (from the start) to drain, that is to receive what
   the final status counted and finish its file; then SIGTERM (it still finishes the
   file, naming the run's state), then SIGKILL.

Services turn SIGTERM into SystemExit (jettison.service.exit_on_signals), so a SIGTERM
unwinds their stack: the recorder finishes its MCAP, sessions close.
"""

from __future__ import annotations

import subprocess
import time
from typing import Protocol

PARTICIPANTS_S = 1.2  # after the final status, a participant between steps leaves at once
RECORDER_S = 2.2  # the recorder settles 0.3 s after the last counted message
KILL_AFTER_S = 0.6  # after a SIGTERM: a service unwinding takes well under this


class Stoppable(Protocol):
    name: str
    popen: subprocess.Popen


def stop_all(processes: list[Stoppable], recorder_name: str = "recorder",
             coordinator_name: str = "coordinator") -> None:
    started = time.monotonic()
    coordinator = [p for p in processes if p.name == coordinator_name]
    recorder = [p for p in processes if p.name == recorder_name]
    others = [p for p in processes if p.name not in (coordinator_name, recorder_name)]
    for proc in coordinator:
        if proc.popen.poll() is None:
            proc.popen.terminate()
    _stop(coordinator + others, started + PARTICIPANTS_S)
    _stop(recorder, started + RECORDER_S)


def _stop(processes: list[Stoppable], leave_by: float) -> None:
    """Wait until `leave_by` for them to exit, then SIGTERM the rest, then SIGKILL."""
    _wait(processes, leave_by)
    running = [p for p in processes if p.popen.poll() is None]
    for proc in running:
        proc.popen.terminate()
    _wait(running, time.monotonic() + KILL_AFTER_S)
    for proc in running:
        if proc.popen.poll() is None:
            proc.popen.kill()
            proc.popen.wait()


def _wait(processes: list[Stoppable], until: float) -> None:
    for proc in processes:
        try:
            proc.popen.wait(timeout=max(until - time.monotonic(), 0.001))
        except subprocess.TimeoutExpired:
            pass
