"""How the base drives a Participant through a run: the session, the join, the lockstep.

A solver author needs none of this (participant.py is the whole surface); a port to
another language does what it does, and docs/interface.md section 5 lists the messages.

One thread does all the work. Zenoh callbacks only put samples on a queue, because a
callback that blocks or calls Zenoh can deadlock; the runner's thread takes them off in
order and hands each to the method for its kind (`Kind`, `_handlers`). Three loops take
samples off the queue, one per phase of the run:

- `_until_final_status`: repeats ready until the run starts, and runs every step command
  of this participant's stage, until a final status (completed, failed or interrupted)
  arrives;
- `_await_inputs`: inside a step, until the inputs that the step command says are due
  have arrived. Samples of every kind are handled as always meanwhile, so that a lost
  coordinator or a final status ends the wait;
- `_linger`: after the end, for an observer that asked for it (`linger_s`), the samples
  still in flight.

Every message is checked on arrival (`_vet`) before anything uses it: it must decode,
fit the schema its key carries (messages.decode_checked), and come from a sender that
may write its key (writers.py, from the roster in the coordinator's status). A message
that fails is not used: an observer gets it through `on_rejected` (the recorder keeps
its bytes), an `events/bus` "rejected" event names its key, sender and reason, and the
runner goes on; the coordinator then fails the run or not (`[run] on_bad_message`).
A message from a sender that the roster does not name yet waits for the next status
(at most HOLD_S), as the status and the message travel apart.
"""

from __future__ import annotations

import enum
import logging
import os
import queue
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import zenoh

from . import checkpoint, join, messages, topics, transport, writers
from .participant import JOIN_TIMEOUT_S, Inputs, Participant, ParticipantError, RunContext

log = logging.getLogger("jettison.participant")

READY_REPEAT_S = 0.25  # ready is repeated until the run starts: it proves the routes work
READY_PATTERN = "participants/*/ready"
FINAL_STATES = ("completed", "failed", "interrupted")
JOIN_QUERY_TIMEOUT_S = 2.0  # each join query waits this long for a reply
JOIN_RETRY_S = 0.2  # before the next query, when nobody answered
RECENT_STEPS = 3  # messages kept per input key, to hand each step the one it is due
NEVER = -2  # the step of a key not received yet: before the initial stage (-1)
# Inputs due at a step were published before the step was released: they are in flight.
INPUT_GRACE_S = 30.0
LEAVE_HEAD_START_S = 0.3  # s between a failing leave and dropping the liveliness token
LINGER_POLL_S = 0.05  # settled() may turn true with time alone (a quiet bus): poll
# Closing a session drops what its links have not sent yet: under load the leave (and an
# observer's last messages) never reached a slow recorder. A moment for them to go out.
CLOSE_GRACE_S = 0.2
SETTLE_AT_MOST_S = 5.0  # a late observer's wait for its links (Participant.settle_links_s)
HOLD_S = 2.0  # a message from a sender no status has named is refused after this long (statuses: 0.5 s)


class Kind(enum.Enum):
    """What a sample on the queue is, and so which method acts on it."""

    STEP = "step"  # coord/step: a StepCommand for one stage
    STATUS = "status"  # coord/status: the coordinator's RunStatus
    READY = "ready"  # participants/*/ready: someone's ParticipantReady (ours too)
    INPUT = "input"  # a key this participant reads (it subscribes to nothing else)
    COORDINATOR_LOST = "coordinator lost"  # the token alive/coordinator was deleted


@dataclass(frozen=True)
class Sample:
    kind: Kind
    suffix: str  # the key after jettison/<run_id>/
    payload: bytes | None  # None for COORDINATOR_LOST, which is no message
    arrived_s: float = 0.0  # time.monotonic() at arrival: how long it has been held


def kind_of(suffix: str) -> Kind:
    if suffix == topics.STEP:
        return Kind.STEP
    if suffix == topics.STATUS:
        return Kind.STATUS
    if topics.matches(READY_PATTERN, suffix):
        return Kind.READY
    return Kind.INPUT


def minimal_patterns(patterns: set[str]) -> list[str]:
    """Drop patterns that another one covers: overlapping subscriptions deliver twice."""
    return sorted(p for p in patterns
                  if not any(q != p and topics.matches(q, p) for q in patterns))


class InputBook:
    """The messages received on the keys a participant reads: the latest of each key, and
    its last few, so that a step can be handed the message it is due rather than a newer one."""

    def __init__(self) -> None:
        self.latest: dict[str, dict] = {}
        self.recent: dict[str, deque[dict]] = {}

    def keep(self, suffix: str, message: dict) -> None:
        self.latest[suffix] = message
        self.recent.setdefault(suffix, deque(maxlen=RECENT_STEPS)).append(message)

    def missing(self, due: dict[str, int]) -> list[str]:
        """The keys of `due` ({key: step}) not yet received at (or past) their step."""
        return [k for k, step in due.items() if self.latest.get(k, {}).get("step", NEVER) < step]

    def as_due(self, due: dict[str, int]) -> Inputs:
        """Each due key at the step it is due from, even if a participant of the same stage
        has already published a newer one; other keys at their latest."""
        chosen = dict(self.latest)
        for key, step in due.items():
            fitting = [m for m in self.recent.get(key, ()) if m["step"] <= step]
            if fitting:
                chosen[key] = fitting[-1]
        return Inputs(chosen)


def compute_step(participant: Participant, n: int, t: float, dt: float, inputs: Inputs,
                 publish: Callable[..., None]) -> float:
    """The participant's step n (its initial outputs for n < 0), each body it returns
    published at t + dt through publish(suffix, body, step=, t=); the compute time, s.
    The bus runner and the in-process executor (jettison/in_process.py) share it."""
    started = time.perf_counter()
    if n < 0:  # the initial stage, before step 0
        outputs = participant.initial_outputs(t, inputs)
    else:
        outputs = participant.step(t, dt, inputs)
    compute_s = time.perf_counter() - started
    for suffix, bodies in (outputs or {}).items():
        for body in bodies if isinstance(bodies, list) else [bodies]:
            publish(suffix, body, step=n, t=t + dt)
    return compute_s


class ParticipantRunner:
    """Drives one Participant through a run. Use `participant.run_participant` unless testing."""

    def __init__(self, participant: Participant, name: str, run_id: str,
                 connect: list[str] | None = None, listen: list[str] | None = None,
                 join_timeout_s: float = JOIN_TIMEOUT_S):
        self.participant, self.name, self.run_id = participant, name, run_id
        self.connect, self.listen = connect, listen
        self.join_timeout_s = join_timeout_s
        self.samples: queue.SimpleQueue[Sample] = queue.SimpleQueue()
        self.inputs = InputBook()
        self.seen: set[str] = set()  # participants whose ready messages reached us
        self.started = False  # a `running` status has arrived: ready need not be repeated
        self.final_state: str | None = None  # completed | failed | interrupted: the coordinator's
        self.session: zenoh.Session | None = None
        self.context: RunContext | None = None
        self.publishers: dict[str, zenoh.Publisher] = {}
        self.published_in_step: dict[str, int] = {}  # suffix -> messages, for StepDone
        self._publish_lock = threading.Lock()  # RunContext.publish may be called from any thread
        self.rights = writers.WriteRights()  # from the coordinator's status
        self.held: list[tuple[Sample, dict]] = []  # senders the roster does not name yet
        self.now = (-1, 0.0)  # (step, t) of the last step command: when a rejection happened
        self._handlers: dict[Kind, Callable[[Sample, dict], dict | None]] = {
            Kind.STEP: self._on_step, Kind.STATUS: self._on_status, Kind.READY: self._on_ready,
            Kind.INPUT: self._on_input, Kind.COORDINATOR_LOST: self._on_coordinator_lost}

    # -- Zenoh callbacks: they only enqueue.
    def _on_data(self, sample: zenoh.Sample) -> None:
        suffix = topics.suffix(self.run_id, str(sample.key_expr))
        self.samples.put(Sample(kind_of(suffix), suffix, sample.payload.to_bytes(), time.monotonic()))

    def _on_alive(self, sample: zenoh.Sample) -> None:
        if sample.kind == zenoh.SampleKind.DELETE:
            suffix = topics.suffix(self.run_id, str(sample.key_expr))
            self.samples.put(Sample(Kind.COORDINATOR_LOST, suffix, None))

    def publish(self, suffix: str, body: dict, step: int = -1, t: float = 0.0) -> None:
        """Stamp `body` with the header and put it on `suffix`; any thread may call it."""
        message = messages.stamp(body, self.run_id, self.name, step, t)
        with self._publish_lock:
            pub = self.publishers.get(suffix)
            if pub is None:
                pub = transport.declare_publisher(self.session, topics.key(self.run_id, suffix))
                self.publishers[suffix] = pub
            pub.put(messages.encode(message))
            self.published_in_step[suffix] = self.published_in_step.get(suffix, 0) + 1

    # -- The run, from the session's opening to its closing.
    def run(self) -> int:
        """Take part in the run; returns the exit code: 0 when it completed, else 1."""
        with transport.open_session(self.listen, self.connect) as session:
            self.session = session
            token = session.liveliness().declare_token(topics.key(self.run_id, topics.alive(self.name)))
            if self.participant.settle_links_s > 0:
                transport.await_settled_links(session, self.participant.settle_links_s, SETTLE_AT_MOST_S)
            subs = self._subscribe(session)
            try:
                status = self._take_part()
                time.sleep(CLOSE_GRACE_S)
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

    def _take_part(self) -> str:
        """join -> setup -> ready -> steps -> teardown -> leave; returns the final status.
        An error after the join is announced with a leave before it propagates."""
        self.context = self._join()
        status = "failed"
        try:
            self.participant.setup(self.context)
            if self.context.resume and not self.participant.observer:
                self._restore(self.context.resume)
            self._announce_ready()
            final = self._until_final_status()
            # No status will name their senders now; refused before the linger, so that the
            # "rejected" events of an observer (the recorder) still reach its own file.
            self._refuse_held(older_than_s=0.0)
            self._linger()
            status = final
        except (SystemExit, KeyboardInterrupt):
            # Stopped by a signal (services turn SIGTERM/SIGINT into SystemExit): say so and
            # end as the run ended, if it did, so that the recorder's file names the state.
            status = self.final_state or "interrupted"
            self._leave("interrupted")
            raise
        except Exception as err:
            self._leave_with_error(err)
            raise
        finally:
            self._refuse_held(older_than_s=0.0)  # the run is over: no status will name them
            self.participant.teardown(status)
        self._leave(status)
        return status

    def _join(self) -> RunContext:
        """Ask to be admitted until the coordinator answers; its Welcome makes the context."""
        deadline = time.monotonic() + self.join_timeout_s
        selector = topics.key(self.run_id, topics.JOIN)
        while time.monotonic() < deadline:
            request = join.request(self.name, self.participant.observer)
            for reply in self.session.get(selector, payload=request, timeout=JOIN_QUERY_TIMEOUT_S):
                if reply.ok is None:
                    raise ParticipantError(f"coordinator refused {self.name!r}: "
                                           f"{reply.err.payload.to_string()}")
                try:
                    welcome = messages.decode_checked(reply.ok.payload.to_bytes(), "jettison.Welcome")
                except messages.MessageError as err:
                    raise ParticipantError(f"the coordinator's Welcome cannot be used: {err}") from None
                return RunContext(
                    run_id=self.run_id, name=self.name, scenario=welcome["scenario"],
                    t_start=welcome["t_start"], t_end=welcome["t_end"], dt=welcome["dt"],
                    stage=welcome["stage"], options=welcome["options"], publish=self.publish,
                    resume=welcome.get("resume"))
            time.sleep(JOIN_RETRY_S)
        raise ParticipantError(f"no coordinator answered on {selector} within {self.join_timeout_s} s")

    def _announce_ready(self) -> None:
        p = self.participant
        body = messages.make("jettison.ParticipantReady", name=self.name, stage=self.context.stage,
                             observer=p.observer, reads=list(p.reads), writes=list(p.writes),
                             pid=os.getpid(), software=p.software or type(p).__name__,
                             seen=sorted(self.seen))
        self.publish(topics.ready(self.name), body)

    def _leave(self, reason: str) -> None:
        self.publish(topics.leave(self.name), messages.make("jettison.ParticipantLeave", reason=reason))

    def _leave_with_error(self, err: Exception) -> None:
        # Say why before going: the coordinator then names the cause, not just a death.
        log.error("%s: %s", self.name, err)
        self._leave(f"error: {err}" if isinstance(err, ParticipantError)
                    else f"error: {type(err).__name__}: {err}")
        # The token's loss travels apart from the leave and may overtake it: give the
        # leave a head start, so the coordinator names the error, not a death.
        time.sleep(LEAVE_HEAD_START_S)

    # -- The three loops.
    def _until_final_status(self) -> str:
        # Ready is repeated on a clock, not when the queue falls quiet: a peer flooding the
        # bus (a forger, seen in tests/test_bus_tls.py) must not starve the handshake.
        next_ready_s = time.monotonic() + READY_REPEAT_S
        while self.final_state is None:
            if not self.started and time.monotonic() >= next_ready_s:
                self._announce_ready()
                next_ready_s = time.monotonic() + READY_REPEAT_S
            wait = None if self.started else max(next_ready_s - time.monotonic(), 0.0)
            try:
                sample = self.samples.get(timeout=wait)
            except queue.Empty:
                continue
            command = self._handle(sample)
            if command is not None:
                self._run_step(command)
        return self.final_state

    def _await_inputs(self, command: dict) -> dict[str, int]:
        """Wait until every input due for this step has arrived; returns {key: step due}.

        Zenoh orders samples per publisher only, so a step command can overtake the
        outputs it depends on; the command's `expect` says which step each is from.
        """
        step = command["step"]
        self.now = (step, command["t"])
        due = {k: s for k, s in command["expect"].items() if self._reads(k)}
        deadline = time.monotonic() + INPUT_GRACE_S
        while missing := self.inputs.missing(due):
            try:
                sample = self.samples.get(timeout=max(deadline - time.monotonic(), 0.001))
            except queue.Empty:
                raise ParticipantError(f"step {step}: inputs {missing} never arrived") from None
            if (other := self._handle(sample)) is not None:
                # The coordinator releases the next command only once this step is done.
                raise ParticipantError(f"step {other['step']} was commanded while step {step} "
                                       "waited for its inputs")
            if self.final_state is not None:
                raise ParticipantError(f"the run ended while step {step} waited for inputs")
        return due

    def _linger(self) -> None:
        deadline = time.monotonic() + self.participant.linger_s
        while not self.participant.settled() and (left := deadline - time.monotonic()) > 0:
            try:
                sample = self.samples.get(timeout=min(left, LINGER_POLL_S))
            except queue.Empty:
                continue
            self._handle(sample)  # the run is over: no step command is ours any more

    # -- One step.
    def _run_step(self, command: dict) -> None:
        due = self._await_inputs(command)
        n, t, dt = command["step"], command["t"], command["dt"]
        inputs = self.inputs.as_due(due)
        self.published_in_step = {}
        compute_s = compute_step(self.participant, n, t, dt, inputs, self.publish)
        saved = {"checkpoint": self._save(n)} if command.get("checkpoint") else {}
        done = messages.make("jettison.StepDone", published=dict(self.published_in_step),
                             compute_s=compute_s, **saved)
        self.publish(topics.done(self.name), done, step=n, t=t + dt)

    # -- Checkpoints (interface/checkpoint.py).
    def _save(self, step: int) -> str:
        """Write the checkpoint after `step` before the step is reported done, so that the
        coordinator's manifest never names a file that is not whole; '' if it cannot."""
        root = checkpoint.run_dir()
        state = self.participant.checkpoint() if root is not None else None
        if state is None:
            return ""
        return str(checkpoint.save_participant(root, step, self.name, state))

    def _restore(self, resume: dict) -> None:
        if not resume.get("checkpoint"):
            raise ParticipantError(f"{self.name}: the run is resumed from step {resume['step']}, "
                                   "but its checkpoint names no file of this participant")
        self.participant.restore(checkpoint.load_participant(resume["checkpoint"]))
        # The next step's inputs include later stages' outputs of the checkpoint's step,
        # published after this participant saved: the recording has them all.
        for message, suffix in checkpoint.inputs_through(resume["recording"], resume["step"],
                                                        self.participant.reads):
            self.inputs.keep(suffix, message)
        log.info("%s: resumed after step %d (t = %.6g s)", self.name, resume["step"], resume["t"])

    # -- One sample: checked, then an observer sees every message it reads, then its kind acts.
    def _handle(self, sample: Sample) -> dict | None:
        """Act on one sample; returns the step command this participant must run now, if
        the sample is one."""
        if sample.kind is Kind.COORDINATOR_LOST:
            return self._on_coordinator_lost(sample, {})
        message = self._vet(sample)
        if message is None:
            return None
        if self.participant.observer and self._reads(sample.suffix):
            self.participant.on_sample(sample.suffix, sample.payload)
        return self._handlers[sample.kind](sample, message)

    def _vet(self, sample: Sample) -> dict | None:
        """The sample's message if it may be used: None when refused (and reported) or held
        until a status names its sender."""
        try:
            message = messages.decode_checked(sample.payload, topics.schema_of(sample.suffix))
        except messages.MessageError as err:
            self._reject(sample, None, str(err))
            return None
        refusal = self.rights.refusal(message["sender"], sample.suffix)
        if refusal is writers.PENDING:
            self.held.append((sample, message))
            return None
        if refusal:
            self._reject(sample, message["sender"], refusal)
            return None
        return message

    def _reject(self, sample: Sample, sender: str | None, reason: str) -> None:
        """Not used; reported on events/bus; an observer that reads the key gets the bytes."""
        log.warning("%s: rejected a message on %s from %s: %s", self.name, sample.suffix,
                    sender or "an unknown sender", reason)
        if self.participant.observer and self._reads(sample.suffix):
            self.participant.on_rejected(sample.suffix, sample.payload, reason)
        step, t = self.now
        event = messages.make("jettison.Event", kind="rejected", name=sample.suffix, event_t=t,
                              bodies=[], detail={"key": sample.suffix, "sender": sender or "",
                                                 "reason": reason, "receiver": self.name})
        self.publish(writers.BUS_EVENTS, event, step=step, t=t)

    def _refuse_held(self, older_than_s: float) -> None:
        """Messages held for their sender longer than `older_than_s`: used if the roster now
        names it, else refused once that long has passed."""
        held, self.held = self.held, []
        now = time.monotonic()
        for sample, message in held:
            refusal = self.rights.refusal(message["sender"], sample.suffix)
            if refusal is writers.PENDING and now - sample.arrived_s < older_than_s:
                self.held.append((sample, message))
            elif refusal is writers.PENDING:
                self._reject(sample, message["sender"], self.rights.unknown(message["sender"]))
            elif refusal:
                self._reject(sample, message["sender"], refusal)
            else:
                if self.participant.observer and self._reads(sample.suffix):
                    self.participant.on_sample(sample.suffix, sample.payload)
                self._handlers[sample.kind](sample, message)

    def _on_step(self, sample: Sample, command: dict) -> dict | None:
        ours = command["stage"] == self.context.stage and not self.participant.observer
        return command if ours else None

    def _on_status(self, sample: Sample, status: dict) -> None:
        state = status["state"]
        self.started = self.started or state == "running"
        if state in FINAL_STATES:
            self.final_state = state
        self.rights.update(status["roster"])
        self._refuse_held(older_than_s=HOLD_S)

    def _on_ready(self, sample: Sample, ready: dict) -> None:
        if ready["name"] != self.name:
            self.seen.add(ready["name"])
        if self._reads(sample.suffix) and not self.participant.observer:
            self.inputs.keep(sample.suffix, ready)  # a participant may read them as inputs

    def _on_input(self, sample: Sample, message: dict) -> None:
        if not self.participant.observer:  # an observer keeps no inputs: on_sample had it
            self.inputs.keep(sample.suffix, message)

    def _on_coordinator_lost(self, sample: Sample, _message: dict) -> None:
        # Gone once the run is over, or back at once (a link was replaced): expected.
        if self.final_state is None and transport.confirm_gone(
                self.session, topics.key(self.run_id, topics.alive("coordinator"))):
            raise ParticipantError("the coordinator is gone")

    def _reads(self, suffix: str) -> bool:
        return any(topics.matches(p, suffix) for p in self.participant.reads)
