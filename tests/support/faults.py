"""Fault injection for tests: SIGKILL one service of a running `jettison run` at a step.

The step is read off the bus, as any observer would: a session connected to the run's
endpoint (bus.json) sees the coordinator's step commands; when the first one of step
`step` or later arrives, the named service's process (found by its command line, which
holds the run id) is killed.
"""

from __future__ import annotations

import json
import os
import signal
import threading
import time
from pathlib import Path

import zenoh
from processes import pids_of, wait_for

from jettison.interface import messages, topics, transport


def kill_at_step(run_dir: Path, service: str, step: int, timeout_s: float = 60.0) -> dict:
    """Kill `service` once step `step` is commanded; returns {"pid", "step", "killed_s"}
    (the step whose command was seen, and time.monotonic() of the kill).

    The process is found first and killed from the subscriber's callback itself: a run
    without air takes about a millisecond a step, so the time to close a session and
    scan the processes after the command was seen let it run dozens of steps past it
    (once past its next checkpoint, once to its end)."""
    bus = run_dir / "bus.json"
    assert wait_for(bus.exists, timeout_s), f"{bus} never appeared"
    time.sleep(0.05)  # written in one go, but let the writer close it
    info = json.loads(bus.read_text())
    assert wait_for(lambda: len(pids_of("jettison", f"service {service}", info["run_id"])) == 1,
                    timeout_s), f"{service}: no single process of run {info['run_id']}"
    (pid,) = pids_of("jettison", f"service {service}", info["run_id"])
    seen = threading.Event()
    killed: dict = {}

    def on_step(sample: zenoh.Sample) -> None:
        command = messages.decode(sample.payload.to_bytes())
        if command["step"] >= step and not seen.is_set():
            os.kill(pid, signal.SIGKILL)
            killed.update(step=command["step"], killed_s=time.monotonic())
            seen.set()

    with transport.open_session(connect=[info["connect"]]) as session:
        sub = session.declare_subscriber(topics.key(info["run_id"], topics.STEP), on_step)
        try:
            assert seen.wait(timeout_s), f"step {step} was never commanded"
        finally:
            sub.undeclare()
    return {"pid": pid, **killed, "run_id": info["run_id"]}
