"""Attach a solver: subclass `Participant`, say what it reads and writes, implement `step`.

    class MyAero(Participant):
        reads = ("state/*",)
        writes = ("loads/*",)

        def step(self, t, dt, inputs):
            state = inputs["state/booster_right"]
            return {"loads/booster_right": messages.make("jettison.BodyLoads", body=..., ...)}

    run_participant(MyAero(), name="my_aero", run_id="standard")

The life of a participant. The base does everything but the methods named here, which
are yours to override (each has a default that does nothing):

1. join: the base opens a Zenoh session and asks the coordinator to admit `name`; the
   reply (a Welcome) holds the scenario, the run's times, and this participant's stage
   and options.
2. setup(run): called once, with those in a `RunContext`.
3. ready: the base announces the participant until the run starts; the coordinator
   starts once every participant has heard every other one.
4. initial stage (step -1): initial_outputs(t_start, inputs), once: the outputs at
   t_start (the initial states, the steady loads at t0), which step 0 then starts from.
5. steps: step(t, dt, inputs) once per coupling step, from t to t + dt, once every input
   due at this step has arrived. Stages order the participants within a step: a stage
   sees this step's outputs of the stages before it and the last step's of the others.
   Return {topic suffix: message body} (or a list of bodies for one key); the base
   stamps each with the step, the time t + dt and the sender, publishes it, and then
   reports the step done.
6. leave: on the run's final status, teardown(status) with 'completed', 'failed' or
   'interrupted' (the run was stopped by a signal);
   the base says goodbye and closes the session.

Checkpoints (`jettison run --resume`): when a step command asks for one, after the step
the base saves what checkpoint() returns (with the inputs it holds) before reporting the
step done. A resumed run calls restore(state) right after setup, instead of the initial
stage, and goes on with the step after the checkpoint. checkpoint() must return
everything the next steps depend on, so that a resumed run repeats an uninterrupted one
exactly; its default, None, says "this participant cannot checkpoint" (such a run cannot
be resumed). A stateless participant returns {}.

An exception in your code fails the run: the base tells the coordinator (whose failed
status then names the participant and the error) and re-raises it. Raise
`ParticipantError` when its message says it all.

An observer (`observer = True`: a monitor, the recorder) skips 4 and 5. It gets
`on_sample` for every message it reads, as it arrives, may publish from there with
`run.publish`, and may linger after the end (`linger_s`, `settled`) for messages
still in flight.

How the base does it (the queue behind the Zenoh callbacks, the wait for due inputs,
noticing a lost coordinator) is in runner.py; docs/interface.md section 5 gives the
messages one by one.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field

from . import topics

log = logging.getLogger("jettison.participant")
JOIN_TIMEOUT_S = 120.0  # how long to ask before giving up: the coordinator may start later


class ParticipantError(RuntimeError):
    """The run cannot go on for this participant; the message says why."""


@dataclass
class RunContext:
    """What a participant knows of the run once it has joined (times in s)."""

    run_id: str
    name: str
    scenario: dict  # the resolved scenario, every default filled in
    t_start: float
    t_end: float
    dt: float  # the coupling step; the last step may be shorter, to end at t_end
    stage: int
    options: dict  # participants.<name>.options of the scenario
    # A resumed run: {"step": the last step done, "t": its end, "checkpoint": this
    # participant's file, "recording": the earlier MCAP}; None for a run from the start.
    resume: dict | None = None
    # publish(suffix, body, step=-1, t=0.0): for observers, which have no step to return from.
    publish: Callable[..., None] | None = None


@dataclass
class Inputs(Mapping):
    """The message of each key this participant reads, by topic suffix: at a step, the
    one due at that step (see docs/interface.md, 5.3)."""

    latest: dict[str, dict] = field(default_factory=dict)

    def __getitem__(self, suffix: str) -> dict:
        return self.latest[suffix]

    def __iter__(self) -> Iterator[str]:
        return iter(self.latest)

    def __len__(self) -> int:
        return len(self.latest)

    def matching(self, pattern: str) -> dict[str, dict]:
        """The inputs whose key matches `pattern`, e.g. "loads/*"."""
        return {k: v for k, v in self.latest.items() if topics.matches(pattern, k)}


class Participant:
    """Base class of every solver in a run. Override what you need."""

    reads: tuple[str, ...] = ()  # topic suffix patterns, e.g. "state/*"
    writes: tuple[str, ...] = ()  # what it may publish: others refuse what it publishes elsewhere
    observer: bool = False
    software: str = ""  # name and version, for the roster (default: the class name)
    # Observers that must see the last messages (the recorder) linger after the end.
    linger_s: float = 0.0
    # An observer that attaches to a run already going: how long its links to the peers
    # must stay unchanged before it subscribes (transport.await_settled_links), so that the
    # first step it sees is followed by every later one. 0 for those started with the run.
    settle_links_s: float = 0.0

    def setup(self, run: RunContext) -> None:
        """Called once after joining, before the initial stage."""

    def initial_outputs(self, t: float, inputs: Inputs) -> dict[str, dict | list[dict]]:
        """The initial stage (step -1, before step 0): outputs at t_start, e.g. the states
        or the steady loads at t0, so that step 0 starts from them. Default: none."""
        return {}

    def step(self, t: float, dt: float, inputs: Inputs) -> dict[str, dict | list[dict]]:
        """Advance from t to t + dt; return {topic suffix: message body, or a list of
        them published in order (several events in one step)}."""
        return {}

    def on_sample(self, suffix: str, payload: bytes) -> None:
        """Observers only: every message matching `reads`, as it arrives (msgpack bytes),
        once it has passed the checks on arrival (its schema, its sender's right)."""

    def on_rejected(self, suffix: str, payload: bytes, reason: str) -> None:
        """Observers only: a message matching `reads` that failed the checks on arrival, its
        bytes as received (the recorder keeps them); the run has been told (events/bus)."""

    def checkpoint(self) -> object | None:
        """The state after the step just done, as any picklable object; None: cannot."""
        return None

    def restore(self, state: object) -> None:
        """A resumed run: take back what checkpoint() returned (called after setup)."""
        raise ParticipantError(f"{type(self).__name__} cannot restore a checkpoint")

    def settled(self) -> bool:
        """While lingering: True once nothing more is expected."""
        return True

    def teardown(self, status: str) -> None:
        """Called once at the end: status is 'completed', 'failed' or 'interrupted'."""


def run_participant(participant: Participant, name: str, run_id: str,
                    connect: list[str] | None = None, listen: list[str] | None = None,
                    join_timeout_s: float = JOIN_TIMEOUT_S) -> int:
    """Join the run `run_id` as `name` and take part until it ends; returns the exit
    code: 0 when the run completed, 1 when it failed or this participant could not go on
    (a `ParticipantError`). Other exceptions propagate, after the leave that names them."""
    # runner.py builds on the classes above, so it can only be imported once they exist.
    from .runner import ParticipantRunner

    try:
        return ParticipantRunner(participant, name, run_id, connect, listen, join_timeout_s).run()
    except ParticipantError as err:
        log.error("%s", err)
        return 1
