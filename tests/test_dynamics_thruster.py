"""A thruster with a constant thrust table on a free body: x = F t^2 / (2 m).

Reference: the closed form for a constant force from rest. The solver's kicks are
leapfrog-weighted (half a kick on the first step, variable steps weighted by
(h_prev + h) / 2), which is exact for a constant force even with uneven steps, so
the tolerance is round-off: 1e-10 relative.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jettison.scenario import load_scenario
from jettison.services.dynamics.solver import DynamicsSolver

DATA = Path(__file__).parent / "data"


@pytest.mark.parametrize("coupling_dt", [1e-3, 2.5e-4 + 1e-4])  # second: a remainder step
def test_constant_thrust_from_rest(coupling_dt):
    scenario = load_scenario(DATA / "dynamics_thruster.toml")
    solver = DynamicsSolver(scenario)
    thrust, mass = 500.0, 100.0
    t, events = 0.0, []
    while t < 0.2 - 1e-12:
        result = solver.advance(t, min(coupling_dt, 0.2 - t), {})
        events += result.events
        t = result.t
    assert [e["kind"] for e in events] == ["joint_release", "thruster_ignition"]
    assert events[1]["t"] == 0.0
    probe = result.bodies["probe"]
    assert probe.position_world[0] == pytest.approx(thrust * t**2 / (2 * mass), rel=1e-10)
    assert probe.velocity_world[0] == pytest.approx(thrust * t / mass, rel=1e-10)
    assert probe.acceleration_world == pytest.approx([thrust / mass, 0.0, 0.0], abs=1e-9)
    assert np.allclose(probe.position_world[1:], [2.0, 0.0], atol=1e-12)


def test_loads_are_reapplied_every_internal_step():
    """An external load held over a coupling step of ten internal steps acts on all
    of them (DART clears external forces after each step): x = F t^2 / (2 m)."""
    scenario = load_scenario(DATA / "dynamics_probe.toml")
    solver = DynamicsSolver(scenario)
    force = np.array([0.0, 0.0, 300.0])
    for k in range(50):
        result = solver.advance(k * 1e-3, 1e-3, {"probe": (force, np.zeros(3))})
    assert result.bodies["probe"].position_world[2] == pytest.approx(300.0 * 0.05**2 / 200.0,
                                                                     rel=1e-10)
    with pytest.raises(ValueError, match="nope"):
        solver.advance(0.05, 1e-3, {"nope": (force, np.zeros(3))})
    with pytest.raises(ValueError, match="solver is at"):
        solver.advance(0.5, 1e-3, {})
