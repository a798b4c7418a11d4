"""The participant base: subclass it, say what you read and write, implement `step`.

    class MyAero(Participant):
        reads = ("state/*",)
        writes = ("loads/*",)

        def step(self, t, dt, inputs):
            state = inputs["state/booster_right"]
            return {"loads/booster_right": make("jettison.BodyLoads", body=..., ...)}

    run_participant(MyAero(), name="my_aero", run_id="standard")

The base owns the Zenoh session, a liveliness token, the join handshake and the
lockstep: `step(t, dt, inputs)` is called once per coupling step, after every
input that the coordinator's step command says is due has arrived. Outputs are
message bodies (see `messages.make`) keyed by topic suffix; the base stamps them
with the step, the time t + dt and the sender, publishes them, then reports done.

An observer (`observer = True`) is not in the lockstep: it gets `on_sample` for
every message it reads and may publish from there (a monitor, the recorder).
"""

from __future__ import annotations

import logging
import os
import queue
import threading
import time
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import zenoh

from . import messages, topics, transport

log = logging.getLogger("jettison.participant")

READY_REPEAT_S = 0.25  # ready is repeated until the run starts: it proves the routes work
READY_PATTERN = "participants/*/ready"
RECENT_STEPS = 3  # messages kept per input key, to hand each step the one it is due
# Inputs due at a step were published before the step was released: they are in flight.
INPUT_GRACE_S = 30.0
LEAVE_HEAD_START_S = 0.3  # s between a failing leave and dropping the liveliness token


class ParticipantError(RuntimeError):
    """The run cannot go on for this participant; the message says why."""


@dataclass
class RunContext:
    """What a participant knows of the run once it has joined."""

    run_id: str
    name: str
    scenario: dict
    t_start: float
    t_end: float
    dt: float
    stage: int
    options: dict
    publish: Any = None  # publish(suffix, body, step=-1, t=...) for observers


@dataclass
class Inputs(Mapping):
    """Latest message of each key this participant reads, by topic suffix."""

    latest: dict[str, dict] = field(default_factory=dict)

    def __getitem__(self, suffix: str) -> dict:
        return self.latest[suffix]

    def __iter__(self):
        return iter(self.latest)

    def __len__(self) -> int:
        return len(self.latest)

    def matching(self, pattern: str) -> dict[str, dict]:
        return {k: v for k, v in self.latest.items() if topics.matches(pattern, k)}


class Participant:
    """Base class of every solver in a run. Override what you need."""

    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()
    observer: bool = False
    software: str = ""

    def setup(self, run: RunContext) -> None:
        """Called once after joining, before step 0."""

    def initial_outputs(self, t: float, inputs: Inputs) -> dict[str, dict | list[dict]]:
        """The initial stage (step -1, before step 0): outputs at t_start, e.g. the states
        or the steady loads at t0, so that step 0 starts from them. Default: none."""
        return {}

    def step(self, t: float, dt: float, inputs: Inputs) -> dict[str, dict | list[dict]]:
        """Advance from t to t + dt; return {topic suffix: message body, or a list of
        them published in order (several events in one step)}."""
        return {}

    def on_sample(self, suffix: str, payload: bytes) -> None:
        """Observers only: every message matching `reads`, as it arrives."""

    def teardown(self, status: str) -> None:
        """Called once at the end: status is 'completed' or 'failed'."""

    # Observers that must see the last messages (the recorder) linger after the end.
    linger_s: float = 0.0

    def settled(self) -> bool:
        """While lingering: True once nothing more is expected."""
        return True


@dataclass
class _Pending:
    kind: str  # "data" | "step" | "status" | "alive"
    suffix: str
    payload: bytes | None
    message: dict | None = None


class ParticipantRunner:
    """Drives one Participant through a run. Use `run_participant` unless testing."""

    def __init__(self, participant: Participant, name: str, run_id: str,
                 connect: list[str] | None = None, listen: list[str] | None = None,
                 join_timeout_s: float = 120.0):
        self.participant, self.name, self.run_id = participant, name, run_id
        self.connect, self.listen = connect, listen
        self.join_timeout_s = join_timeout_s
        self.queue: queue.SimpleQueue[_Pending] = queue.SimpleQueue()
        self.inputs = Inputs()
        self.publishers: dict[str, zenoh.Publisher] = {}
        self.published_in_step: dict[str, int] = {}
        self.pending_steps: list[dict] = []
        self.context: RunContext | None = None
        self.seen: set[str] = set()  # participants whose ready messages reached us
        self.started = False
        self.ended = False
        self.recent: dict[str, deque] = {}  # the last few messages of each input key
        self._lock = threading.Lock()

    # -- Zenoh plumbing. Callbacks only enqueue: Zenoh calls must not block there.
    def _on_data(self, sample: zenoh.Sample) -> None:
        suffix = topics.suffix(self.run_id, str(sample.key_expr))
        kind = {topics.STEP: "step", topics.STATUS: "status"}.get(suffix, "data")
        self.queue.put(_Pending(kind, suffix, sample.payload.to_bytes()))

    def _on_alive(self, sample: zenoh.Sample) -> None:
        if sample.kind == zenoh.SampleKind.DELETE:
            self.queue.put(_Pending("alive", topics.suffix(self.run_id, str(sample.key_expr)), None))

    def publish(self, suffix: str, body: dict, step: int = -1, t: float = 0.0) -> None:
        message = messages.stamp(body, self.run_id, self.name, step, t)
        with self._lock:
            pub = self.publishers.get(suffix)
            if pub is None:
                pub = transport.declare_publisher(self.session, topics.key(self.run_id, suffix))
                self.publishers[suffix] = pub
            pub.put(messages.encode(message))
            self.published_in_step[suffix] = self.published_in_step.get(suffix, 0) + 1

    # -- The run.
    def run(self) -> int:
        with transport.open_session(self.listen, self.connect) as session:
            self.session = session
            token = session.liveliness().declare_token(topics.key(self.run_id, topics.alive(self.name)))
            subs = self._subscribe(session)
            try:
                status = self._run_joined()
            finally:
                for sub in subs:
                    sub.undeclare()
                token.undeclare()
        return 0 if status == "completed" else 1

    def _subscribe(self, session: zenoh.Session) -> list:
        patterns = minimal_patterns({topics.STEP, topics.STATUS, READY_PATTERN,
                                     *self.participant.reads})
        subs = [session.declare_subscriber(topics.key(self.run_id, p), self._on_data)
                for p in patterns]
        subs.append(session.liveliness().declare_subscriber(
            topics.key(self.run_id, topics.alive("coordinator")), self._on_alive))
        return subs

    def _run_joined(self) -> str:
        welcome = self._join()
        self.context = RunContext(
            run_id=self.run_id, name=self.name, scenario=welcome["scenario"],
            t_start=welcome["t_start"], t_end=welcome["t_end"], dt=welcome["dt"],
            stage=welcome["stage"], options=welcome["options"], publish=self.publish)
        status = "failed"
        try:
            self.participant.setup(self.context)
            self._announce_ready()
            status = self._loop()
        except Exception as err:
            # Say why before going: the coordinator then names the cause, not just a death.
            log.error("%s: %s", self.name, err)
            reason = f"error: {err}" if isinstance(err, ParticipantError) else (
                f"error: {type(err).__name__}: {err}")
            self.publish(topics.leave(self.name), messages.make("jettison.ParticipantLeave",
                                                                reason=reason))
            # The token's loss travels apart from the leave and may overtake it: give the
            # leave a head start, so the coordinator names the error, not a death.
            time.sleep(LEAVE_HEAD_START_S)
            raise
        finally:
            self.participant.teardown(status)
        self.publish(topics.leave(self.name), messages.make("jettison.ParticipantLeave", reason=status))
        return status

    def _join(self) -> dict:
        deadline = time.monotonic() + self.join_timeout_s
        selector = topics.key(self.run_id, topics.JOIN)
        while time.monotonic() < deadline:
            request = messages.encode({"name": self.name, "observer": self.participant.observer})
            replies = self.session.get(selector, payload=request, timeout=2.0)
            for reply in replies:
                if reply.ok is not None:
                    return messages.decode(reply.ok.payload.to_bytes())
                raise ParticipantError(f"coordinator refused {self.name!r}: "
                                       f"{reply.err.payload.to_string()}")
            time.sleep(0.2)
        raise ParticipantError(f"no coordinator answered on {selector} within {self.join_timeout_s} s")

    def _announce_ready(self) -> None:
        p = self.participant
        body = messages.make("jettison.ParticipantReady", name=self.name, stage=self.context.stage,
                             observer=p.observer, reads=list(p.reads), writes=list(p.writes),
                             pid=os.getpid(), software=p.software or type(p).__name__,
                             seen=sorted(self.seen))
        self.publish(topics.ready(self.name), body)

    def _loop(self) -> str:
        while True:
            try:
                item = self.queue.get(timeout=None if self.started else READY_REPEAT_S)
            except queue.Empty:
                self._announce_ready()
                continue
            outcome = self._handle(item)
            if outcome is not None:
                self._linger()
                return outcome

    def _linger(self) -> None:
        deadline = time.monotonic() + self.participant.linger_s
        while not self.participant.settled() and (left := deadline - time.monotonic()) > 0:
            try:  # poll: settled() may turn true with time alone (a quiet bus)
                self._handle(self.queue.get(timeout=min(left, 0.05)))
            except queue.Empty:
                continue

    def _handle(self, item: _Pending) -> str | None:
        if item.kind == "alive":
            if self.ended or not transport.confirm_gone(
                    self.session, topics.key(self.run_id, topics.alive("coordinator"))):
                return None  # gone once the run is over, or back at once: expected
            raise ParticipantError("the coordinator is gone")
        reads_it = any(topics.matches(p, item.suffix) for p in self.participant.reads)
        is_ready = topics.matches(READY_PATTERN, item.suffix)
        if self.participant.observer and reads_it:
            self.participant.on_sample(item.suffix, item.payload)
            if item.kind == "data" and not is_ready:
                return None  # an observer keeps no inputs: nothing more to decode
        message = messages.decode(item.payload)
        if item.kind == "status":
            self.started = self.started or message["state"] == "running"
            self.ended = message["state"] in ("completed", "failed")
            return message["state"] if self.ended else None
        if item.kind == "step":
            if message["stage"] == self.context.stage and not self.participant.observer:
                self._run_step(message)
            return None
        if is_ready and message["name"] != self.name:
            self.seen.add(message["name"])
        if reads_it:
            self.inputs.latest[item.suffix] = message
            self.recent.setdefault(item.suffix, deque(maxlen=RECENT_STEPS)).append(message)
        return None

    def _run_step(self, command: dict) -> None:
        due = self._await_inputs(command["expect"], command["step"])
        n, t, dt = command["step"], command["t"], command["dt"]
        inputs = self._inputs_as_due(due)
        self.published_in_step = {}
        started = time.perf_counter()
        if n < 0:
            outputs = self.participant.initial_outputs(t, inputs)
        else:
            outputs = self.participant.step(t, dt, inputs)
        compute_s = time.perf_counter() - started
        for suffix, bodies in (outputs or {}).items():
            for body in bodies if isinstance(bodies, list) else [bodies]:
                self.publish(suffix, body, step=n, t=t + dt)
        done = messages.make("jettison.StepDone", published=dict(self.published_in_step),
                             compute_s=compute_s)
        self.publish(topics.done(self.name), done, step=n, t=t + dt)

    def _await_inputs(self, expect: dict[str, int], step: int) -> None:
        """Wait until every input due for this step has arrived.

        Zenoh orders samples per publisher only, so a step command can overtake the
        outputs it depends on; the command's `expect` says which step each is from.
        """
        due = {k: s for k, s in expect.items()
               if any(topics.matches(p, k) for p in self.participant.reads)}
        deadline = time.monotonic() + INPUT_GRACE_S
        while missing := [k for k, s in due.items()
                          if self.inputs.latest.get(k, {}).get("step", -2) < s]:
            try:
                item = self.queue.get(timeout=max(deadline - time.monotonic(), 0.001))
            except queue.Empty:
                raise ParticipantError(f"step {step}: inputs {missing} never arrived") from None
            if self._handle(item) is not None:
                raise ParticipantError(f"the run ended while step {step} waited for inputs")
        return due

    def _inputs_as_due(self, due: dict[str, int]) -> Inputs:
        """Each due key at the step it is due from, even if a participant of the same
        stage has already published a newer one; other keys at their latest."""
        latest = dict(self.inputs.latest)
        for key, step in due.items():
            fitting = [m for m in self.recent.get(key, ()) if m["step"] <= step]
            if fitting:
                latest[key] = fitting[-1]
        return Inputs(latest)


def minimal_patterns(patterns: set[str]) -> list[str]:
    """Drop patterns that another one covers: overlapping subscriptions deliver twice."""
    return sorted(p for p in patterns
                  if not any(q != p and topics.matches(q, p) for q in patterns))


def run_participant(participant: Participant, name: str, run_id: str,
                    connect: list[str] | None = None, listen: list[str] | None = None,
                    join_timeout_s: float = 120.0) -> int:
    """Join the run `run_id` as `name`, take part until it ends; returns an exit code."""
    runner = ParticipantRunner(participant, name, run_id, connect, listen, join_timeout_s)
    try:
        return runner.run()
    except ParticipantError as err:
        log.error("%s", err)
        return 1
