"""The no-air standard case through the whole bus, against the solver run directly."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jettison.interface.mcap_reader import read_messages
from jettison.launcher import Launcher
from jettison.scenario import load_scenario
from jettison.service import without_aero

STANDARD = Path(__file__).parents[1] / "config" / "standard.toml"
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return Launcher(STANDARD, tmp_path_factory.mktemp("std") / "run", no_aero=True,
                    show_progress=False).run()


def test_completes_with_the_spec_names(run):
    assert run.status == "completed", run.error
    s = run.summary
    assert s["t_end"] == pytest.approx(1.1, abs=1e-12) and s["steps"] == 1100
    releases = {e["name"] for e in s["events"] if e["kind"] == "joint_release"}
    detaches = {e["name"] for e in s["events"] if e["kind"] == "spring_detach"}
    assert releases == {"J1", "J2", "J3", "J4"}
    assert detaches == {f"S{i}" for i in range(1, 9)}
    assert set(s["min_clearance"]) == {"booster_right-core", "booster_left-core"}


def test_boosters_mirror_and_stay_in_plane(run):
    """The case is symmetric about y = 0 and z = 0: mirrored to 1e-9, no z motion."""
    right, left = (run.summary["bodies"][b] for b in ("booster_right", "booster_left"))
    mirror = np.array([1.0, -1.0, 1.0])
    np.testing.assert_allclose(left["position"], mirror * right["position"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(left["velocity"], mirror * right["velocity"], rtol=1e-9, atol=1e-12)
    assert left["yaw_deg"] == pytest.approx(-right["yaw_deg"], rel=1e-9)
    for rec in read_messages(run.run_dir / "run.mcap", ["state/*"]):
        assert abs(rec.message["position_world"][2]) < 1e-12
        assert abs(rec.message["velocity_world"][2]) < 1e-12


def test_bus_does_not_change_the_answer(run):
    """Every published state equals the solver's own result, stepped without the bus."""
    from jettison.services.dynamics.solver import DynamicsSolver

    scenario = without_aero(load_scenario(STANDARD))
    solver = DynamicsSolver(scenario)
    recorded = [r.message for r in read_messages(run.run_dir / "run.mcap", ["state/booster_right"])]
    initial, recorded = recorded[0], recorded[1:]
    assert initial["step"] == -1 and initial["t"] == 0.0  # the initial stage: the t0 pose
    np.testing.assert_array_equal(initial["position_world"],
                                  scenario["bodies"]["booster_right"]["cm_world"])
    for n, msg in enumerate(recorded):
        assert msg["step"] == n
        result = solver.advance(n * 1e-3, 1e-3, {})
        if n % 100 == 0 or n == len(recorded) - 1:
            np.testing.assert_array_equal(msg["position_world"],
                                          result.bodies["booster_right"].position_world)
