"""`jettison replay`: the recorded bytes go out again, in order, on the new run's keys.

The subscriber is a second Zenoh session in the test process on loopback (multicast
scouting off, as jettison.interface.transport configures every session). Zenoh
orders samples per publisher; each key has its own publisher, so the order checked
is the order per key, and the set of keys and counts must match exactly.
"""

from __future__ import annotations

import queue
import threading
import time
from collections import defaultdict

import pytest
from tools_runs import falling_point_run

from jettison.interface import topics, transport
from jettison.interface.mcap_reader import read_messages
from jettison.interface.participant import Participant, RunContext
from jettison.interface.runner import ParticipantRunner
from jettison.services.recorder.recorder import Recorder
from jettison.tools.replay import ReplayError, ReplayOptions, replay
from jettison.tools.runfile import iter_raw, read_metadata, read_scenario

NEW_ID = "replayed-1"


def _recorded_by_key(path, run_id):
    """key under the new run id -> recorded payloads, in log-time order."""
    out = defaultdict(list)
    for rec in iter_raw(path):
        out[topics.key(run_id, rec.suffix)].append(rec.data)
    return dict(out)


def _replay_into_queue(path, **options) -> tuple[queue.SimpleQueue, float]:
    """Replay into a subscriber of jettison/NEW_ID/**; samples land in a queue (Zenoh
    callbacks must not block). Returns the queue and the replay's wall time."""
    endpoint = f"tcp/127.0.0.1:{transport.free_tcp_port()}"
    samples: queue.SimpleQueue = queue.SimpleQueue()
    with transport.open_session(listen=[endpoint], connect=[]) as session:
        sub = session.declare_subscriber(
            topics.all_keys(NEW_ID), lambda s: samples.put((str(s.key_expr), s.payload.to_bytes())))
        result = replay(path, ReplayOptions(run_id=NEW_ID, connect=[endpoint], wait="all",
                                            show_progress=False, **options))
        time.sleep(0.2)  # the replay lingered before closing; this is belt and braces
        sub.undeclare()
    return samples, result


def _drain(samples: queue.SimpleQueue) -> dict[str, list[bytes]]:
    out = defaultdict(list)
    while not samples.empty():
        key, payload = samples.get()
        out[key].append(payload)
    return dict(out)


def test_subscriber_receives_exactly_the_recorded_bytes_in_order():
    """Reference: the recorded file itself. Every key's payloads must be the recorded
    bytes, same count, same order (byte equality: no tolerance)."""
    path = falling_point_run()
    samples, result = _replay_into_queue(path, as_fast_as_possible=True)
    received = _drain(samples)
    expected = _recorded_by_key(path, NEW_ID)
    assert set(received) == set(expected)
    for key, payloads in expected.items():
        assert received[key] == payloads, key
    assert result.messages == sum(map(len, expected.values()))


def test_topic_filter_and_pacing():
    """--topics keeps only the matching keys; with --speed the replay cannot finish
    before (recorded log-time span) / speed: each message waits for its due time."""
    path = falling_point_run()
    logs = [r.log_time_ns for r in iter_raw(path, ["state/*"])]
    span_s, speed = (logs[-1] - logs[0]) / 1e9, 4.0
    samples, result = _replay_into_queue(path, topics=("state/*",), speed=speed)
    received = _drain(samples)
    assert list(received) == [topics.key(NEW_ID, "state/point")]
    assert received[topics.key(NEW_ID, "state/point")] == \
        _recorded_by_key(path, NEW_ID)[topics.key(NEW_ID, "state/point")]
    assert result.wall_s >= span_s / speed - 1e-3


def test_recording_the_replay_gives_the_original_run(tmp_path):
    """The replay recorded by the recorder's own code (Recorder.on_sample, fed from
    the test thread) must hold the same messages, payloads and per-topic order as
    the original; and the recorder's completeness check, which compares what it got
    with the coordinator's published counts carried in the replayed final status,
    must find nothing missing."""
    path = falling_point_run()
    samples, _result = _replay_into_queue(path, as_fast_as_possible=True)
    copy = tmp_path / "copy.mcap"
    recorder = Recorder(copy)
    recorder.setup(RunContext(run_id=NEW_ID, name="recorder", scenario=read_scenario(path),
                              t_start=0.0, t_end=1.0, dt=1e-3, stage=0, options={}))
    while not samples.empty():
        key, payload = samples.get()
        recorder.on_sample(topics.suffix(NEW_ID, key), payload)
    assert recorder.missing() == {} and recorder.expected is not None
    recorder.close("completed")

    def per_topic(p):
        out = defaultdict(list)
        for rec in read_messages(p):
            out[rec.suffix].append(rec.payload)
        return dict(out)

    assert per_topic(copy) == per_topic(path)
    assert read_metadata(copy)["completeness"]["missing"] == "{}"


def test_bad_options_are_refused_before_anything_is_sent():
    """Clear errors that name the option: speed 0, an unknown wait mode, a bad run id,
    a topic filter matching nothing, and no subscriber within the wait timeout."""
    path = falling_point_run()
    with pytest.raises(ReplayError, match="--speed"):
        replay(path, ReplayOptions(speed=0.0, show_progress=False))
    with pytest.raises(ReplayError, match="--wait"):
        replay(path, ReplayOptions(wait="some", show_progress=False))
    with pytest.raises(ValueError, match="run id"):
        replay(path, ReplayOptions(run_id="a/b", show_progress=False))
    with pytest.raises(ReplayError, match="--topics"):
        replay(path, ReplayOptions(topics=("loads/*",), show_progress=False))
    with pytest.raises(ReplayError, match="no subscriber"):
        replay(path, ReplayOptions(run_id="nobody-listens", wait="all", wait_timeout_s=0.3,
                                   show_progress=False))


class _StateWatcher(Participant):
    """An observer that keeps every state payload it is given. Like the recorder it
    lingers after the final status: Zenoh orders per publisher, so states may still
    be in flight when the status arrives."""

    reads = ("state/*",)
    observer = True
    software = "test-state-watcher"
    linger_s = 1.0

    def settled(self) -> bool:
        return False  # linger the full second

    def __init__(self):
        self.payloads: list[bytes] = []

    def on_sample(self, suffix, payload):
        self.payloads.append(payload)


def test_a_participant_joins_and_is_driven_by_the_replay():
    """--serve-join answers coord/join from the recorded scenario: an observer built on
    the participant base joins the replayed run, receives every recorded state
    payload (bytes equal, in order) and ends 'completed' when the replayed final
    status arrives. Reference: the recorded file."""
    path = falling_point_run()
    endpoint = f"tcp/127.0.0.1:{transport.free_tcp_port()}"
    watcher = _StateWatcher()
    runner = ParticipantRunner(watcher, "watcher", NEW_ID, connect=[endpoint], listen=None,
                               join_timeout_s=30.0)
    exit_code = []
    thread = threading.Thread(target=lambda: exit_code.append(runner.run()), daemon=True)
    thread.start()
    result = replay(path, ReplayOptions(run_id=NEW_ID, listen=[endpoint], connect=[],
                                        wait="any", serve_join=True, as_fast_as_possible=True,
                                        show_progress=False))
    thread.join(timeout=20.0)
    assert exit_code == [0] and result.joined == ["watcher"]
    assert watcher.payloads == [r.data for r in iter_raw(path, ["state/*"])]
