"""`jettison run --in-process`: one run in this process, the lockstep done by direct calls.

For studies of many cheap cases (a Monte Carlo of the table-driven standard case), where
starting four processes and passing every message through Zenoh costs several times the
physics. The same participant classes take the same steps in the same order and see the
same messages: each is stamped and encoded as on the bus, and one that a participant
reads or summary.json uses is decoded and checked as a receiver would (msgpack arrays
become numpy arrays the same way); one that only the recorder takes (springs, joints,
step commands) goes to the recording as bytes, as on the bus, where the recorder does
not decode what it keeps. The inputs of a step are chosen by the runner's own InputBook
from the coordinator's own ledger, and the recorder writes the same MCAP, from which
summary.json is made as always. tests/test_in_process.py checks that the states and the
summary equal those of `jettison run` bit for bit.

What it does not do: no network (no observer can attach, no `--live`), no checkpoints,
no signals or timeouts between services (a participant that hangs hangs the run), and
every participant must be launched by jettison (`launch = true`).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from jettison.interface import join, messages, topics
from jettison.interface.participant import Inputs, Participant, RunContext
from jettison.interface.runner import InputBook, compute_step
from jettison.scenario import load_scenario
from jettison.services.coordinator.schedule import Ledger, StepTimes, stages_of
from jettison.services.recorder.recorder import Recorder

from . import summary as summary_mod
from .service import load_class, participant_entry, runnable

INITIAL_STEP = -1
COORDINATOR = "coordinator"


class LocalBus:
    """Delivers every message at once: to the recorder, and to each participant that reads it."""

    def __init__(self, run_id: str, recorder: Recorder):
        self.run_id, self.recorder = run_id, recorder
        self.collected = summary_mod.Collector()  # summary.json's messages, without reading them back
        self.readers: list[tuple[Participant, InputBook]] = []
        self.routes: dict[str, list[InputBook]] = {}  # key -> the books of those who read it
        self.ledger = Ledger()
        self.published: dict[str, int] = {}  # of the participant whose step runs now

    def publish(self, sender: str, suffix: str, body: dict, step: int, t: float) -> None:
        stamped = messages.stamp(body, self.run_id, sender, step, t)
        payload = messages.encode(stamped)
        books = self._books_of(suffix)
        if books or self.collected.kind_of(suffix) is not None:
            message = messages.decode_checked(payload, topics.schema_of(suffix))
        else:  # on the bus only the recorder takes it, and keeps its bytes unread
            message = stamped
        self.recorder.record_decoded(suffix, payload, message)
        self.collected.add(suffix, message)
        for book in books:
            book.keep(suffix, message)
        self.published[suffix] = self.published.get(suffix, 0) + 1

    def _books_of(self, suffix: str) -> list[InputBook]:
        books = self.routes.get(suffix)
        if books is None:  # matching patterns per message cost more than the physics' messages
            books = self.routes[suffix] = [book for participant, book in self.readers
                                           if any(topics.matches(p, suffix) for p in participant.reads)]
        return books


class InProcessRun:
    """The run of `scenario` (resolved) into `run_dir`, every service an object here."""

    def __init__(self, scenario: dict, run_dir: Path, run_id: str):
        self.scenario, self.run_dir, self.run_id = scenario, run_dir, run_id
        run = scenario["run"]
        self.times = StepTimes(run["t_start"], run["t_end"], run["coupling_dt"])
        self.recorder = Recorder(run_dir / "run.mcap")
        self.bus = LocalBus(run_id, self.recorder)
        self.participants = {name: load_class(participant_entry(name, scenario, None))()
                             for name in scenario["participants"]}
        self.books = {name: InputBook() for name in self.participants}
        self.stages = {n: p["stage"] for n, p in scenario["participants"].items()}
        self.steps_done = 0

    def context(self, name: str, observer_publish=None) -> RunContext:
        """As the participant's runner makes it from the coordinator's Welcome (its bytes)."""
        welcome = messages.decode_checked(join.welcome(self.scenario, name, self.run_id, COORDINATOR),
                                          "jettison.Welcome")
        return RunContext(run_id=self.run_id, name=name, scenario=welcome["scenario"],
                          t_start=welcome["t_start"], t_end=welcome["t_end"], dt=welcome["dt"],
                          stage=welcome["stage"], options=welcome["options"], publish=observer_publish)

    def run(self) -> tuple[str, str]:
        """(status, error) once the run has ended; the recording is finished either way."""
        self.recorder.setup(self.context("recorder"))
        status, error = "failed", ""
        try:
            for name, participant in self.participants.items():
                participant.setup(self.context(name, self._publisher(name)))
                self.bus.readers.append((participant, self.books[name]))
            self._status("running")
            self._step(INITIAL_STEP)
            for n in range(self.times.count):
                self._step(n)
            status = "completed"
        except Exception as err:  # a participant's error ends the run, named, as on the bus
            error = f"{type(err).__name__}: {err}"
        self._status(status, error)
        for participant in self.participants.values():
            participant.teardown(status)
        self.recorder.teardown(status)
        return status, error

    def _publisher(self, name: str):
        def publish(suffix: str, body: dict, step: int = -1, t: float = 0.0) -> None:
            self.bus.publish(name, suffix, body, step, t)
        return publish

    def _step(self, n: int) -> None:
        t, dt = (self.times.t_start, 0.0) if n == INITIAL_STEP else (self.times.t(n), self.times.dt_of(n))
        for stage, names in stages_of(self.stages):
            expect = self.bus.ledger.expect()
            command = messages.make("jettison.StepCommand", dt=dt, stage=stage, expect=expect)
            self._put(topics.STEP, command, n, t)
            for name in names:
                self._participant_step(name, n, t, dt, expect)
        self.steps_done = n + 1

    def _participant_step(self, name: str, n: int, t: float, dt: float, expect: dict) -> None:
        """What the participant's runner does with a step command (runner._run_step)."""
        participant, book = self.participants[name], self.books[name]
        due = {k: s for k, s in expect.items() if any(topics.matches(p, k) for p in participant.reads)}
        if missing := book.missing(due):
            raise RuntimeError(f"{name}: step {n}: inputs {missing} were never published")
        self.bus.published = {}
        inputs: Inputs = book.as_due(due)
        compute_s = compute_step(participant, n, t, dt, inputs,
                                 lambda suffix, body, step, t: self.bus.publish(name, suffix, body, step, t))
        published = dict(self.bus.published)
        done = messages.make("jettison.StepDone", published=published, compute_s=compute_s)
        self.bus.publish(name, topics.done(name), done, n, t + dt)
        self.bus.ledger.record(published, n)
        self._count(topics.done(name))

    def _put(self, suffix: str, body: dict, step: int, t: float) -> None:
        self.bus.publish(COORDINATOR, suffix, body, step, t)
        self._count(suffix)

    def _count(self, suffix: str) -> None:
        counts = self.bus.ledger.counts
        counts[suffix] = counts.get(suffix, 0) + 1

    def _status(self, state: str, error: str = "") -> None:
        done = self.steps_done
        progress = 1.0 if state == "completed" else done / self.times.count
        body = messages.make("jettison.RunStatus", state=state, t_end=self.times.t_end,
                             progress=progress, eta_s=-1.0, error=error, roster=[],
                             published=dict(self.bus.ledger.counts))
        self._put(topics.STATUS, body, max(done - 1, 0), min(self.times.t(done), self.times.t_end))


def run_in_process(scenario_path: str | Path, out: str | Path, no_aero: bool = False) -> dict:
    """Run a scenario in this process into `out`; returns its summary (also summary.json)."""
    scenario = runnable(load_scenario(scenario_path), no_aero)
    external = [n for n, p in scenario["participants"].items() if not p["launch"]]
    if external:
        raise ValueError(f"{scenario_path}: participants {external} have launch = false; an "
                         "in-process run has no bus for them to join (use `jettison run`)")
    run_dir = Path(out)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "scenario.json").write_text(json.dumps(scenario, indent=2))
    name = scenario["run"]["name"]
    started = time.monotonic()
    run = InProcessRun(scenario, run_dir, f"{name}-in-process".replace(".", "_"))
    status, error = run.run()
    summary = summary_mod.build(run_dir / "run.mcap", scenario, status, error, time.monotonic() - started,
                                run.bus.collected)
    (run_dir / "summary.json").write_text(summary_mod.to_json(summary))
    return summary
