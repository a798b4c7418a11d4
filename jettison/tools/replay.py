"""`jettison replay RUN.mcap`: republish a recorded run on Zenoh.

Each recorded message is put again, byte for byte as recorded (no re-encoding), on
its key with the run id swapped: `jettison/<old>/X` becomes `jettison/<new>/X`.
The run id inside each payload's header stays as recorded. Pacing follows the
recorder's log times: message k is sent at wall time
    T0 + (log_time_k - log_time_0) / speed,
or as fast as the transport takes them. Publishers are reliable and blocking
(jettison.interface.transport), so nothing is dropped under load; before the first
message the replay waits until subscribers match its publishers, so nothing is
lost at the start either.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from jettison.interface import join, topics, transport

from .progress import Progress
from .runfile import check_readable, iter_raw, message_counts, read_scenario, split_key

WAIT_MODES = ("all", "any", "none")


class ReplayError(ValueError):
    """A replay that cannot be done as asked; the message says which option to change."""


@dataclass
class ReplayOptions:
    run_id: str | None = None  # None: keep the recorded run id
    speed: float = 1.0
    as_fast_as_possible: bool = False
    topics: tuple[str, ...] = ("**",)  # suffix patterns
    connect: list[str] | None = None
    listen: list[str] | None = None
    wait: str = "any"  # all | any | none: which publishers must have a subscriber first
    wait_timeout_s: float = 30.0
    settle_s: float = 0.5  # after the wait: later subscribers' declarations arrive
    linger_s: float = 0.5  # after the last put, before the session closes
    serve_join: bool = False  # answer coord/join like the coordinator, from the recording
    show_progress: bool = True

    def check(self) -> None:
        if not self.as_fast_as_possible and not self.speed > 0.0:
            raise ReplayError(f"--speed must be > 0, got {self.speed!r}")
        if self.wait not in WAIT_MODES:
            raise ReplayError(f"--wait must be one of {WAIT_MODES}, got {self.wait!r}")
        if self.run_id is not None:
            topics.prefix(self.run_id)  # raises ValueError naming the bad run id


@dataclass
class ReplayResult:
    published: dict[str, int] = field(default_factory=dict)  # new key -> messages
    wall_s: float = 0.0
    waited_s: float = 0.0
    joined: list[str] = field(default_factory=list)  # names answered on coord/join

    @property
    def messages(self) -> int:
        return sum(self.published.values())


class JoinDesk:
    """Answers coord/join queries as the coordinator would, from the recorded scenario,
    so that a participant (an observer, a monitor) can join the replayed run. Polled
    from the replay's own thread: no Zenoh call happens inside a Zenoh callback."""

    def __init__(self, session, run_id: str, scenario: dict, result: ReplayResult):
        self.queryable = session.declare_queryable(topics.key(run_id, topics.JOIN))
        self.run_id, self.scenario, self.result = run_id, scenario, result

    def poll(self) -> None:
        while (query := self.queryable.try_recv()) is not None:
            name, _observer = join.read_request(query)  # anyone may join a replay
            query.reply(query.key_expr, join.welcome(self.scenario, name, self.run_id, "replay"))
            self.result.joined.append(name)

    def close(self) -> None:
        self.queryable.undeclare()


def new_key(key: str, run_id: str | None) -> str:
    """`jettison/<old>/X` -> `jettison/<run_id>/X` (unchanged when run_id is None)."""
    _old, suffix = split_key(key)
    return key if run_id is None else topics.key(run_id, suffix)


def recorded_topics(path: Path, patterns: tuple[str, ...]) -> list[str]:
    counts = message_counts(path)
    names = counts.keys() if counts is not None else {r.topic for r in iter_raw(path)}
    return sorted(t for t in names if any(topics.matches(p, split_key(t)[1]) for p in patterns))


def wait_for_subscribers(publishers: dict, mode: str, timeout_s: float,
                         idle=lambda: None) -> float:
    """Block until all (or any) publishers match a subscriber; returns seconds waited.
    `idle()` is called while waiting (the join desk answers there)."""
    started = time.monotonic()
    if mode == "none" or not publishers:
        return 0.0
    test = all if mode == "all" else any
    while not test(p.matching_status.matching for p in publishers.values()):
        idle()
        if time.monotonic() - started > timeout_s:
            unmatched = sorted(k for k, p in publishers.items() if not p.matching_status.matching)
            raise ReplayError(f"no subscriber for {len(unmatched)} of {len(publishers)} keys "
                              f"after {timeout_s} s (e.g. {unmatched[:3]}); start the "
                              "subscribers first, or use --wait any/none or --wait-timeout")
        time.sleep(0.01)
    return time.monotonic() - started


def replay(path: str | Path, options: ReplayOptions) -> ReplayResult:
    options.check()
    path = check_readable(path)
    keys = recorded_topics(path, options.topics)
    if not keys:
        raise ReplayError(f"no recorded topic of {str(path)!r} matches --topics {options.topics}")
    total = sum(n for k, n in (message_counts(path) or {}).items() if k in keys) or None
    result = ReplayResult()
    with transport.open_session(options.listen, options.connect) as session:
        desk = _join_desk(session, path, keys, options, result)
        idle = desk.poll if desk else (lambda: None)
        publishers = {k: transport.declare_publisher(session, new_key(k, options.run_id))
                      for k in keys}
        result.waited_s = wait_for_subscribers(publishers, options.wait, options.wait_timeout_s,
                                               idle)
        if options.wait != "none":
            _pause(options.settle_s, idle)
        started = time.monotonic()
        _publish_all(path, options, publishers, result, Progress("replay", total,
                                                                 options.show_progress), idle)
        result.wall_s = time.monotonic() - started
        _pause(options.linger_s, idle)
        for pub in publishers.values():
            pub.undeclare()
        if desk:
            desk.close()
    return result


def _join_desk(session, path: Path, keys: list[str], options: ReplayOptions,
               result: ReplayResult) -> JoinDesk | None:
    if not options.serve_join:
        return None
    run_id = options.run_id or split_key(keys[0])[0]
    return JoinDesk(session, run_id, read_scenario(path), result)


def _pause(seconds: float, idle) -> None:
    until = time.monotonic() + seconds
    while (left := until - time.monotonic()) > 0.0:
        idle()
        time.sleep(min(left, 0.01))


def _publish_all(path: Path, options: ReplayOptions, publishers: dict, result: ReplayResult,
                 progress: Progress, idle) -> None:
    started, first_log = time.monotonic(), None
    for n, rec in enumerate(iter_raw(path, options.topics), start=1):
        idle()
        if not options.as_fast_as_possible:
            first_log = rec.log_time_ns if first_log is None else first_log
            due = started + (rec.log_time_ns - first_log) / 1e9 / options.speed
            _pause(due - time.monotonic(), idle)
        publishers[rec.topic].put(rec.data)
        key = publishers[rec.topic].key_expr
        result.published[str(key)] = result.published.get(str(key), 0) + 1
        progress.update(n)
    progress.close()


def _endpoints(value: str) -> list[str]:
    return [e.strip() for e in value.split(",") if e.strip()]


def cmd_replay(args) -> int:
    options = ReplayOptions(
        run_id=args.run_id, speed=args.speed, as_fast_as_possible=args.as_fast_as_possible,
        topics=tuple(args.topics or ("**",)), connect=args.connect, listen=args.listen,
        wait=args.wait, wait_timeout_s=args.wait_timeout, settle_s=args.settle,
        serve_join=args.serve_join, show_progress=not args.quiet)
    try:
        result = replay(args.mcap, options)
    except KeyboardInterrupt:
        return 130
    print(f"replayed {result.messages} messages on {len(result.published)} keys in "
          f"{result.wall_s:.2f} s (waited {result.waited_s:.2f} s for subscribers)")
    return 0


def add_cli(subparsers) -> None:
    p = subparsers.add_parser("replay", help="republish a recorded run on Zenoh, with its "
                                             "original pacing or as fast as possible")
    p.add_argument("mcap", help="the run's MCAP file")
    pace = p.add_mutually_exclusive_group()
    pace.add_argument("--speed", type=float, default=1.0,
                      help="pacing factor on the recorded log-time deltas (2 = twice as fast)")
    pace.add_argument("--as-fast-as-possible", action="store_true", help="no pacing")
    p.add_argument("--topics", action="append", metavar="PATTERN",
                   help="key suffix pattern to replay, e.g. 'state/*' (repeatable; default **)")
    p.add_argument("--run-id", help="publish under jettison/RUN_ID/ (default: the recorded id)")
    p.add_argument("--connect", type=_endpoints, help="Zenoh endpoints to connect to")
    p.add_argument("--listen", type=_endpoints, help="Zenoh endpoints to listen on")
    p.add_argument("--wait", choices=WAIT_MODES, default="any",
                   help="start once all / any of the replayed keys have a subscriber, or at "
                        "once (default any)")
    p.add_argument("--wait-timeout", type=float, default=30.0, help="s, give up waiting after")
    p.add_argument("--settle", type=float, default=0.5,
                   help="s, pause after the wait so that other subscribers are routed too")
    p.add_argument("--serve-join", action="store_true",
                   help="answer coord/join from the recorded scenario, so that a participant "
                        "(an observer) can join the replayed run; leave out --topics coord/*")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=cmd_replay)

