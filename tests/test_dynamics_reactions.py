"""Joint reactions on bodies[0] against the planar reference in the hinge phase.

Reference: tests/dynamics_reference.hinge_reaction, R = m a_cm - (m g + springs) of
the booster pinned at the aft joint, from the scipy solution. The solver's reaction
is the Newton–Euler balance over its last internal step, i.e. the constraint force
of the kick at that step's start (t - h); compared there. Tolerance 1e-3 relative:
DART's impulse also carries its drift correction, and the step quantity is first
order, ~h / T = 1e-4 / 0.15 s.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from dynamics_reference import booster_from_scenario, hinge_reaction

from jettison.scenario import load_scenario
from jettison.services.dynamics.solver import DynamicsSolver

ROOT = Path(__file__).resolve().parents[1]


def test_aft_joint_reaction_in_hinge_phase():
    scenario = load_scenario(ROOT / "config" / "standard.toml")
    solver = DynamicsSolver(scenario)
    for k in range(100):
        result = solver.advance(k * 1e-3, 1e-3, {})
    h = scenario["dynamics"]["internal_dt"]
    for booster, joint in (("booster_right", "J2"), ("booster_left", "J4")):
        expected = hinge_reaction(booster_from_scenario(scenario, booster), result.t - h)
        got = result.joints[joint].force_world
        assert result.joints[joint].engaged
        assert np.linalg.norm(got - expected) < 1e-3 * np.linalg.norm(expected), (got, expected)
        assert np.allclose(result.joints[joint].moment_world, 0.0)  # a ball joint: no couple
        assert not result.joints["J1"].engaged
        assert np.allclose(result.joints["J1"].force_world, 0.0)
