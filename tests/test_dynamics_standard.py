"""The no-air standard case and its variants on DART against the planar scipy reference.

Reference: tests/dynamics_reference.py, the same physics written as planar ODEs
(hinge about the aft joint, then free flight) and integrated by DOP853 at rtol 1e-11
with events located by solve_ivp, so it is independent of DART and of our event
bisection. Tolerances: the brief's acceptance (event times within 1e-4 s, the
booster's dY, dVy and yaw rate at 1.1 s within 0.5 %), and, since the solver is
second order in time (leapfrog-weighted kicks) with h = 1e-4 s and locates events
by bisection to 1e-6 s, event times also within 1e-5 s (the location requirement).
"""

from __future__ import annotations

from dataclasses import asdict
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from dynamics_reference import booster_from_scenario, simulate

from jettison.interface.frames import relative_motion
from jettison.scenario import load_scenario
from jettison.services.dynamics.solver import DynamicsSolver, run_to_end

CONFIG = Path(__file__).resolve().parents[1] / "config"
CASES = ["standard", "standard-alpha0", "standard-alpha1.5", "standard-alpha3",
         "standard-angle3", "standard-angle5", "standard-mass650"]
BOOSTERS = ["booster_right", "booster_left"]


@cache
def dart_run(case: str):
    scenario = load_scenario(CONFIG / f"{case}.toml")
    solver = DynamicsSolver(scenario)
    result, events = run_to_end(solver, scenario)
    return scenario, result, events, solver


def booster_motion(result, booster: str) -> dict:
    """dY, dVy (m, m/s) and yaw rate r (rad/s) of the booster CM, core frame, core CM origin."""
    core, b = result.bodies["core"], result.bodies[booster]
    rel = relative_motion(asdict(core), asdict(b))
    return {"dY": rel["position"][1], "dVy": rel["velocity"][1], "r": b.angular_velocity_body[2]}


def reference_motion(scenario: dict, booster: str) -> tuple[dict, dict]:
    ref = simulate(booster_from_scenario(scenario, booster), scenario["run"]["t_end"])
    x, y, psi, vx, vy, omega = ref["state"]
    return ref["events"], {"dY": y, "dVy": vy, "r": omega}


@pytest.mark.parametrize("case", CASES)
def test_event_times_match_reference(case):
    scenario, _, events, _ = dart_run(case)
    dart_times = {}
    for e in events:
        if e["kind"] in ("joint_release", "spring_detach"):
            dart_times.setdefault(e["name"], e["t"])
    expected = {}
    for booster in BOOSTERS:
        expected.update(reference_motion(scenario, booster)[0])
    assert set(dart_times) == set(expected)
    for name, t_ref in expected.items():
        assert abs(dart_times[name] - t_ref) < 1e-5, (name, dart_times[name], t_ref)


@pytest.mark.parametrize("case", CASES)
def test_motion_at_end_matches_reference(case):
    scenario, result, _, _ = dart_run(case)
    for booster in BOOSTERS:
        got = booster_motion(result, booster)
        _, expected = reference_motion(scenario, booster)
        for key in ("dY", "dVy", "r"):
            assert got[key] == pytest.approx(expected[key], rel=5e-3), (booster, key)


def test_boosters_mirror_each_other_and_stay_in_plane():
    """Mirror symmetry in y is exact in the model; DART's arithmetic keeps it to
    round-off (1e-9 relative), and with no air nothing has a z component."""
    _, result, events, _ = dart_run("standard")
    right, left = result.bodies["booster_right"], result.bodies["booster_left"]
    mirror = np.array([1.0, -1.0, 1.0])
    scale = np.linalg.norm(right.position_world)
    assert np.allclose(left.position_world, mirror * right.position_world, rtol=0, atol=1e-9 * scale)
    assert np.allclose(left.velocity_world, mirror * right.velocity_world,
                       rtol=0, atol=1e-9 * np.linalg.norm(right.velocity_world))
    assert left.angular_velocity_body[2] == pytest.approx(-right.angular_velocity_body[2], rel=1e-9)
    for b in (right, left):
        assert abs(b.position_world[2]) < 1e-12 and abs(b.velocity_world[2]) < 1e-12
        assert np.all(np.abs(b.angular_velocity_world[:2]) < 1e-12)
    pairs = {("J1", "J3"), ("J2", "J4"), ("S1", "S5"), ("S3", "S7")}
    times = {e["name"]: e["t"] for e in events}
    for a, b in pairs:
        assert times[a] == times[b]


def test_reported_state_is_consistent():
    """Clearance never negative in the nominal case, all springs detached and joints
    released at the end, and the reported acceleration is gravity alone once ballistic."""
    _, result, _, solver = dart_run("standard")
    assert all(s.state == "detached" for s in result.springs.values())
    assert not any(j.engaged for j in result.joints.values())
    for booster in BOOSTERS:
        assert np.allclose(result.bodies[booster].acceleration_world, [9.80665, 0, 0], atol=1e-9)
    summary = solver.summary_extra()["min_clearance"]
    assert set(summary) == {"booster_right-core", "booster_left-core"}
    assert all(0.0 < v["value"] <= 0.05 + 1e-6 for v in summary.values())


def reference_clearance(scenario: dict, booster: str, t: float) -> float:
    """Clearance of the reference booster pose at t from the fixed core."""
    from scipy.spatial.transform import Rotation

    from jettison.interface.clearance import ClearancePair
    from jettison.interface.shapes import revolution_from_scenario
    bodies = scenario["bodies"]
    pair = ClearancePair(*(revolution_from_scenario(bodies[n]["shape"], bodies[n]["cm_world"])
                           for n in (booster, "core")))
    x, y, psi, *_ = simulate(booster_from_scenario(scenario, booster), t)["state"]
    pose = (np.array([x, y, 0.0]), Rotation.from_euler("z", psi).as_matrix())
    return pair(pose, (np.asarray(bodies["core"]["cm_world"], float), np.eye(3)))


def test_release_at_5_degrees_recontacts_in_the_hinge_phase():
    """At a 5 deg release angle the booster tail, 0.7 m aft of the aft joint, swings
    into the core before the joint lets go (the rigid shapes overlap: the model has no
    contact forces). The contact event must come at the first coupling step whose
    reference pose has clearance <= 0, and the run's minimum must match the reference
    pose's clearance at the same time (poses agree to ~1e-5 m; clearance ~0.1 mm)."""
    scenario, _, events, solver = dart_run("standard-angle5")
    contacts = {e["name"]: e["t"] for e in events if e["kind"] == "contact"}
    assert set(contacts) == {"booster_right-core", "booster_left-core"}
    t_contact = contacts["booster_right-core"]
    assert reference_clearance(scenario, "booster_right", t_contact) <= 0.0
    assert reference_clearance(scenario, "booster_right", t_contact - 1e-3) > 0.0
    minimum = solver.summary_extra()["min_clearance"]["booster_right-core"]
    assert minimum["value"] == pytest.approx(
        reference_clearance(scenario, "booster_right", minimum["t"]), abs=2e-4)
    assert minimum["value"] < 0.0
