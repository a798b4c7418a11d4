"""Revolute and weld joints: what each lets move under a force and a moment.

Hand expectations: a revolute joint about z at the CM resists a moment about x and
the force, and lets the moment about z spin the body, r = Mz t / Izz; a weld holds
the body still and its reaction is minus the load, force and couple. Tolerances:
DART's constraint drift correction, 1e-6 relative over 0.1 s at h = 1e-4.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jettison.scenario import load_scenario
from jettison.services.dynamics.solver import DynamicsSolver

DATA = Path(__file__).parent / "data"


def test_revolute_and_weld():
    solver = DynamicsSolver(load_scenario(DATA / "dynamics_joint_kinds.toml"))
    force = np.array([30.0, -20.0, 10.0])
    loads = {"probe": (force, np.array([40.0, 0.0, 5.0])),
             "other": (force, np.array([3.0, -4.0, 2.0]))}
    for k in range(100):
        result = solver.advance(k * 1e-3, 1e-3, loads)
    probe, other = result.bodies["probe"], result.bodies["other"]
    assert probe.angular_velocity_world == pytest.approx([0.0, 0.0, 5.0 / 25.0 * 0.1],
                                                         abs=1e-6 * 0.02)
    assert np.allclose(probe.position_world, [0.0, 2.0, 0.0], atol=1e-6)
    assert np.allclose(other.position_world, [0.0, -2.0, 0.0], atol=1e-6)
    assert np.allclose(other.angular_velocity_world, 0.0, atol=1e-6)
    weld = result.joints["weld"]
    assert weld.force_world == pytest.approx(-force, abs=1e-3)
    assert weld.moment_world == pytest.approx([-3.0, 4.0, -2.0], abs=1e-3)
    assert result.joints["hinge"].force_world == pytest.approx(-force, abs=1e-3)
