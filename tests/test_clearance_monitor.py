"""A clearance monitor attached by topics alone to a run that is already going."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from jettison.interface.mcap_reader import read_messages
from jettison.launcher import Launcher

CONFIG = Path(__file__).parents[1] / "config"
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def monitored_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("monitor")
    scenario = tmp / "watched.toml"
    # A threshold above every clearance of the case: the first check must warn.
    scenario.write_text(f"extends = '{CONFIG / 'standard.toml'}'\n[safety]\nmin_clearance = 1.0\n")
    launcher = Launcher(scenario, tmp / "run", no_aero=True, show_progress=False)
    result: dict = {}
    thread = threading.Thread(target=lambda: result.setdefault("run", launcher.run()))
    thread.start()
    bus = tmp / "run" / "bus.json"
    mcap = tmp / "run" / "run.mcap"
    deadline = time.monotonic() + 60
    while not (mcap.exists() and mcap.stat().st_size > 200_000) and time.monotonic() < deadline:
        time.sleep(0.1)  # the run is well under way
    info = json.loads(bus.read_text())
    monitor = subprocess.run(
        [sys.executable, "-m", "jettison", "service", "clearance_monitor",
         "--run-id", info["run_id"], "--connect", info["connect"]],
        capture_output=True, text=True, timeout=120, env=dict(os.environ))
    thread.join(timeout=120)
    return result["run"], monitor


def test_monitor_attached_mid_run_and_ended_cleanly(monitored_run):
    run, monitor = monitored_run
    assert run.status == "completed", run.error
    assert monitor.returncode == 0, monitor.stdout + monitor.stderr
    steps = [r.message["step"] for r in read_messages(run.run_dir / "run.mcap",
                                                       ["monitor/clearance/booster_right-core"])]
    assert steps and steps[0] > 0, "the monitor should have joined after the start"
    assert steps == list(range(steps[0], 1100)), "a step was missed after attaching"


def test_monitor_agrees_with_the_dynamics_service(monitored_run):
    """Same shapes, same states: the monitor's clearance equals the dynamics' at every step."""
    run, _ = monitored_run
    mcap = run.run_dir / "run.mcap"
    for pair in ("booster_right-core", "booster_left-core"):
        ours = {r.message["step"]: r.message["distance"]
                for r in read_messages(mcap, [f"monitor/clearance/{pair}"])}
        theirs = {r.message["step"]: r.message["distance"]
                  for r in read_messages(mcap, [f"clearance/{pair}"])}
        common = sorted(ours)
        np.testing.assert_allclose([ours[n] for n in common], [theirs[n] for n in common],
                                   rtol=0, atol=1e-12)
        assert min(ours.values()) == pytest.approx(min(theirs[n] for n in common), abs=1e-12)


def test_monitor_warns_once_per_pair(monitored_run):
    run, _ = monitored_run
    mcap = run.run_dir / "run.mcap"
    warnings = [r.message for r in read_messages(mcap, ["events/clearance_monitor"])]
    assert sorted(w["name"] for w in warnings) == ["booster_left-core", "booster_right-core"]
    for w in warnings:
        first = next(read_messages(mcap, [f"monitor/clearance/{w['name']}"]))
        assert w["event_t"] == first.message["t"]
        assert w["detail"]["distance"] == first.message["distance"] < 1.0
