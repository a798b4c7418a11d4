"""Helpers of benchmarks/lockstep.py, imported by its subprocesses (PYTHONPATH = benchmarks/).

- `IdleParticipant`: a lockstep participant that reads and writes nothing and whose
  step returns {}: every microsecond a step takes is the bus's.
- `ProfiledIdleParticipant`: the same under cProfile from setup to teardown; the
  stats go to the file named by the participant option `profile`.
- `python _lockstep_participants.py echo ENDPOINT RUN_ID`: the raw Zenoh echo
  (subscribe ping, publish pong) that the raw round-trip time is measured against.
  It uses the bus's own session and publisher settings (peer mode, reliable, BLOCK)
  and its callback -> queue -> main thread hand-off, so that the two measurements
  differ only by what the lockstep adds.
"""

from __future__ import annotations

import cProfile
import queue
import sys
import time

from jettison.interface import transport
from jettison.interface.participant import Inputs, Participant, RunContext

STOP = b"stop"


class IdleParticipant(Participant):
    software = "jettison benchmark idle participant"

    def step(self, t: float, dt: float, inputs: Inputs) -> dict[str, dict]:
        return {}


class ProfiledIdleParticipant(IdleParticipant):
    def setup(self, run: RunContext) -> None:
        self.profile_path = run.options["profile"]
        self.profiler = cProfile.Profile()
        self.profiler.enable()

    def teardown(self, status: str) -> None:
        self.profiler.disable()
        self.profiler.dump_stats(self.profile_path)


def ping_key(run_id: str) -> str:
    return f"bench/{run_id}/ping"


def pong_key(run_id: str) -> str:
    return f"bench/{run_id}/pong"


def echo(endpoint: str, run_id: str) -> None:
    """Answer every ping with a pong of the same payload until a `stop` ping."""
    inbox: queue.SimpleQueue[bytes] = queue.SimpleQueue()
    with transport.open_session(listen=[endpoint], connect=[]) as session:
        pong = transport.declare_publisher(session, pong_key(run_id))
        sub = session.declare_subscriber(ping_key(run_id),
                                         lambda sample: inbox.put(sample.payload.to_bytes()))
        print("echo ready", flush=True)
        while (payload := inbox.get()) != STOP:
            pong.put(payload)
        sub.undeclare()


if __name__ == "__main__":
    if len(sys.argv) != 4 or sys.argv[1] != "echo":
        sys.exit("usage: _lockstep_participants.py echo ENDPOINT RUN_ID")
    echo(sys.argv[2], sys.argv[3])


class TimedIdleParticipant(IdleParticipant):
    """Idle, and writes the wall clock (ns) at each step's entry to the option `timing`."""

    def setup(self, run: RunContext) -> None:
        self.timing_path = run.options["timing"]
        self.entries: list[int] = []

    def step(self, t: float, dt: float, inputs: Inputs) -> dict[str, dict]:
        self.entries.append(time.time_ns())
        return {}

    def teardown(self, status: str) -> None:
        with open(self.timing_path, "w") as f:
            f.write("\n".join(map(str, self.entries)))
