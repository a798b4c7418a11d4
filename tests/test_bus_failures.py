"""Failures: a participant killed mid-run, and bad scenario files."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from processes import pids_of, wait_for

from jettison.interface.mcap_reader import read_messages, read_metadata

DATA = Path(__file__).parent / "data"
SUPPORT = Path(__file__).parent / "support"


def jettison(*args: str, **kw) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(SUPPORT)}
    return subprocess.Popen([sys.executable, "-m", "jettison", *args], env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, **kw)






def test_killed_participant_ends_the_run(tmp_path):
    scenario = tmp_path / "slow.toml"
    scenario.write_text((DATA / "bus_slow.toml").read_text().replace(
        "../../config", str(Path(__file__).parents[1] / "config")))
    out = tmp_path / "run"
    launcher = jettison("run", str(scenario), "--out", str(out))
    slow = lambda: pids_of("jettison", "service slow", str(scenario))  # noqa: E731
    assert wait_for(slow, 60), "the slow participant never started"
    # Let it step for a while, then kill it without a chance to say goodbye.
    assert wait_for(lambda: (out / "run.mcap").exists() and (out / "run.mcap").stat().st_size
                    > 300_000, 60)
    victim = slow()[0]
    os.kill(victim, signal.SIGKILL)
    killed_at = time.monotonic()
    output, _ = launcher.communicate(timeout=60)
    ended_after = time.monotonic() - killed_at
    assert launcher.returncode != 0
    assert "'slow'" in output, output
    # The coordinator notices within the link lease (1 s); the teardown adds little.
    assert ended_after < 4.0, output
    assert not pids_of("jettison", "service", str(scenario)), "processes left behind"

    records = list(read_messages(out / "run.mcap"))
    steps = [r.message["step"] for r in records if r.suffix == "participants/point_mass/done"]
    assert steps == list(range(-1, len(steps) - 1)) and len(steps) > 10  # -1: initial stage
    completeness = read_metadata(out / "run.mcap")["completeness"]
    assert completeness["status"] == "failed"
    # Only what the victim had in flight when it was killed may be missing: a SIGKILL can
    # land between its writes to the coordinator's link and to the recorder's, so its last
    # `done` can reach one and not the other. Every other participant's record is whole.
    missing = json.loads(completeness["missing"])
    assert set(missing) <= {"participants/slow/done", "events/slow"}
    assert sum(missing.values()) <= 1, missing


def test_a_participant_that_raises_is_named_with_its_error(tmp_path):
    """The run's error says which participant failed and why (its exception), not just
    that it died: the participant says why before its liveliness token goes."""
    scenario = tmp_path / "failing.toml"
    scenario.write_text((DATA / "bus_failing.toml").read_text().replace(
        "../../config", str(Path(__file__).parents[1] / "config")))
    out = tmp_path / "run"
    launcher = jettison("run", str(scenario), "--out", str(out))
    output, _ = launcher.communicate(timeout=120)
    assert launcher.returncode != 0
    assert "'failing'" in output and "ValueError: solver blew up at t = 0.003 s" in output, output
    assert read_metadata(out / "run.mcap")["completeness"]["status"] == "failed"


BAD_CASES = [
    ("unknown key", "[run]\nname = 'x'\nt_end = 1.0\ncoupling_dt = 0.001\ncolour = 'red'\n",
     "run.colour", "'red'"),
    ("wrong type", "[run]\nname = 'x'\nt_end = 'soon'\ncoupling_dt = 0.001\n",
     "run.t_end", "'soon'"),
    ("negative dt", "[run]\nname = 'x'\nt_end = 1.0\ncoupling_dt = -0.001\n",
     "run.coupling_dt", "-0.001"),
    ("unknown body", "extends = 'BASE'\n[joints.J9]\nbodies = ['booster_right', 'nobody']\n"
     "point_world = [0.0, 0.0, 0.0]\nrelease = { kind = 'time', t = 0.1 }\n",
     "joints.J9.bodies", "'nobody'"),
    ("negative stroke", "extends = 'BASE'\n[springs.S1]\nstroke = -0.1\n",
     "springs.S1.stroke", "-0.1"),
    ("coincident spring points", "extends = 'BASE'\n[springs.S2]\nanchor_world = [9.0, 0.8, -0.25]\n",
     "springs.S2.anchor_world", "no direction"),
    ("release angle of 180", "extends = 'BASE'\n[joints.J2.release]\nangle_deg = 180.0\n",
     "joints.J2.release.angle_deg", "180"),
    ("singular inertia", "extends = 'BASE'\n[bodies.booster_left]\n"
     "inertia_body = [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n",
     "bodies.booster_left.inertia_body", "positive definite"),
]


@pytest.mark.parametrize("case,text,key,value", BAD_CASES, ids=[c[0] for c in BAD_CASES])
def test_bad_scenario_fails_before_anything_starts(tmp_path, case, text, key, value):
    base = Path(__file__).parents[1] / "config" / "standard.toml"
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("BASE", str(base)))
    out = tmp_path / "run"
    proc = jettison("run", str(bad), "--out", str(out))
    output, _ = proc.communicate(timeout=60)
    assert proc.returncode == 2
    assert str(bad) in output and key in output and value in output, output
    assert not out.exists(), "a run directory was made: something started"
