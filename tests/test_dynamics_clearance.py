"""Minimum clearance between bodies of revolution, and the re-contact event.

References: a dense brute-force search (B's exact signed distance at 360 000
points of A's surface, whose spacing of 1 cm along and 9 mm around bounds its own
error to about 0.1 mm since the distance is smooth at its minimum); the standard
case's 0.05 m gap, exact at t = 0; and a booster driven into the core at 1 m/s,
which must touch at t = 0.05 s (reported at the coupling step that first sees it).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from jettison.interface.clearance import ClearancePair
from jettison.interface.shapes import revolution_from_scenario
from jettison.scenario import load_scenario
from jettison.services.dynamics.solver import DynamicsSolver, run_to_end

ROOT = Path(__file__).resolve().parents[1]


def standard_shapes():
    bodies = load_scenario(ROOT / "config" / "standard.toml")["bodies"]
    return [revolution_from_scenario(bodies[n]["shape"], bodies[n]["cm_world"])
            for n in ("booster_right", "core")]


def test_clearance_matches_brute_force_within_a_millimetre():
    booster, core = standard_shapes()
    pair = ClearancePair(booster, core)
    dense = booster.surface_samples(1000, 360)
    rng = np.random.default_rng(7)
    x_core, identity = np.array([10.0, 0.0, 0.0]), np.eye(3)
    for _ in range(6):
        rotation = Rotation.from_euler("zyx", rng.normal(0.0, [0.05, 0.02, 0.3])).as_matrix()
        x_booster = np.array([12.5 + rng.normal(0, 0.5), 1.3 + abs(rng.normal(0, 0.3)),
                              rng.normal(0, 0.1)])
        got = pair((x_booster, rotation), (x_core, identity))
        brute = core.signed_distance(dense @ rotation.T + x_booster - x_core).min()
        assert got == pytest.approx(brute, abs=1e-3)


def test_initial_gap_is_exact():
    booster, core = standard_shapes()
    value = ClearancePair(booster, core)((np.array([12.5, 1.3, 0.0]), np.eye(3)),
                                         (np.array([10.0, 0.0, 0.0]), np.eye(3)))
    assert value == pytest.approx(0.05, abs=1e-9)


def test_contact_event_once_when_surfaces_meet():
    scenario = load_scenario(ROOT / "tests" / "data" / "dynamics_contact.toml")
    solver = DynamicsSolver(scenario)
    result, events = run_to_end(solver, scenario)
    contacts = [e for e in events if e["kind"] == "contact"]
    assert len(contacts) == 1
    assert contacts[0]["name"] == "booster_right-core"
    assert 0.05 - 1e-9 <= contacts[0]["t"] <= 0.051 + 1e-9
    assert result.clearance["booster_right-core"] == pytest.approx(0.05 - 0.2, abs=1e-3)
    minimum = solver.summary_extra()["min_clearance"]["booster_right-core"]
    assert minimum["t"] == pytest.approx(0.2) and minimum["value"] < 0.0


@pytest.mark.parametrize("yaw_deg", [1.0, 3.0, 4.0, 5.0])
def test_a_booster_pivoting_about_its_aft_joint_meets_the_core_with_its_base_rim(yaw_deg):
    """The standard case's booster yawed nose out about J2 (16.8, 0.775, 0), as while the
    aft joints hold: J2 sits 0.7 m forward of the booster's base and 0.025 m inside its
    skin, so the base rim's inner point (17.5, 0.80) swings in to
      clearance(psi) = 0.025 (1 + cos psi) - 0.7 sin psi,
    zero at psi = 4.09 deg: an aft release angle above that cannot happen without contact
    (the paper study's 5 deg case, docs/studies.md)."""
    booster, core = standard_shapes()
    psi = np.radians(yaw_deg)
    rotation = Rotation.from_euler("z", -psi).as_matrix()  # nose out: toward +y
    joint = np.array([16.8, 0.775, 0.0])
    x_booster = joint + rotation @ (np.array([12.5, 1.30, 0.0]) - joint)
    got = ClearancePair(booster, core)((x_booster, rotation), (np.array([10.0, 0.0, 0.0]), np.eye(3)))
    assert got == pytest.approx(0.025 * (1.0 + np.cos(psi)) - 0.7 * np.sin(psi), abs=1e-6)
