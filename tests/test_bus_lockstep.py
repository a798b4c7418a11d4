"""The bus end to end: real processes on Zenoh loopback, recorded to MCAP."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

from jettison.interface.mcap_reader import read_messages, read_metadata
from jettison.launcher import Launcher

DATA = Path(__file__).parent / "data"
G = 9.80665
STEPS = 1000


@pytest.fixture(scope="module")
def two_participant_run(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    support = str(Path(__file__).parent / "support")
    mp.setenv("PYTHONPATH", support)
    try:
        result = Launcher(DATA / "bus_two_participants.toml",
                          tmp_path_factory.mktemp("run") / "out", show_progress=False).run()
    finally:
        mp.undo()
    records = list(read_messages(result.run_dir / "run.mcap"))
    return result, records


def by_suffix(records):
    out = defaultdict(list)
    for rec in records:
        out[rec.suffix].append(rec)
    return out


def test_run_completes_with_every_step(two_participant_run):
    result, records = two_participant_run
    assert result.status == "completed", result.error
    assert result.summary["steps"] == STEPS
    channels = by_suffix(records)
    # Every step exactly once, recorded in order: nothing missing, nothing duplicated.
    # Step -1 is the initial stage (outputs at t_start); the follower has none.
    for suffix, first in (("state/point", -1), ("state/shadow", 0),
                          ("participants/point_mass/done", -1), ("participants/follower/done", -1)):
        steps = [r.message["step"] for r in channels[suffix]]
        assert steps == list(range(first, STEPS)), suffix
    commands = [(r.message["step"], r.message["stage"]) for r in channels["coord/step"]]
    assert commands == [(n, s) for n in range(-1, STEPS) for s in (0, 1)]


def test_recorder_completeness_check_agrees(two_participant_run):
    result, _ = two_participant_run
    completeness = read_metadata(result.run_dir / "run.mcap")["completeness"]
    assert completeness["status"] == "completed"
    assert completeness["missing"] == "{}"


def test_no_participant_ran_ahead(two_participant_run):
    """Sender clocks (one machine, CLOCK_REALTIME) order the lockstep: every output of
    step n was published after its stage's step-n command and before any step-n+1 command,
    and stage 1 was released only after stage 0 reported step n done."""
    _, records = two_participant_run
    channels = by_suffix(records)
    command_ns = {(r.message["step"], r.message["stage"]): r.publish_time_ns
                  for r in channels["coord/step"]}
    stage_of = {"point_mass": 0, "follower": 1}
    for name, stage in stage_of.items():
        for r in channels[f"participants/{name}/done"]:
            n = r.message["step"]
            assert r.publish_time_ns >= command_ns[(n, stage)]
            if n + 1 < STEPS:
                assert r.publish_time_ns <= command_ns[(n + 1, 0)]
            if n == -1:
                continue
            if stage == 0:
                assert r.publish_time_ns <= command_ns[(n, 1)]


def test_point_mass_matches_closed_form(two_participant_run):
    """x(t) = g t²/2, v = g t along +x from rest at the origin (exact up to round-off)."""
    _, records = two_participant_run
    for r in by_suffix(records)["state/point"]:
        t = r.message["t"]
        np.testing.assert_allclose(r.message["position_world"], [0.5 * G * t * t, 0, 0],
                                   rtol=1e-14, atol=1e-15)
        np.testing.assert_allclose(r.message["velocity_world"], [G * t, 0, 0], rtol=1e-14)
    final = two_participant_run[0].summary["bodies"]["point"]
    assert final["t"] == pytest.approx(1.0, abs=1e-12)
    assert final["position"][0] == pytest.approx(0.5 * G, rel=1e-12)


def test_follower_saw_the_same_step(two_participant_run):
    """Stage 1 of step n used stage 0's step-n output (Gauss-Seidel coupling)."""
    _, records = two_participant_run
    channels = by_suffix(records)
    for lead, follow in zip(channels["state/point"][1:], channels["state/shadow"], strict=True):
        assert follow.message["t"] == lead.message["t"]
        np.testing.assert_array_equal(follow.message["position_world"],
                                      lead.message["position_world"] + [0.0, 1.0, 0.0])
