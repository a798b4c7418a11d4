"""The spring ejector law, alone and on a free body, against closed forms.

Closed form (no gravity, push through the CM along y, from rest at x = 0 at the
activation time t_a, power alpha): m x'' = alpha (Fmax - K x), so
x = (Fmax / K)(1 - cos w tau), w = sqrt(alpha K / m), tau = t - t_a; the spring
detaches at the first of alpha (Fmax - K x) = alpha F_release, i.e.
x = (Fmax - F_release) / K, and x = stroke; then the body coasts at
v_d = (Fmax / K) w sin(w tau_d). Tolerances: the solver is second order with a
phase error ~ (w h)^2 / 24 ~ 2e-7 here, and locates the detachment by bisection
to 1e-6 s, so detachment times within 2e-6 s and velocities within 1e-5 relative.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jettison.scenario import load_scenario
from jettison.services.dynamics.solver import DynamicsSolver, run_to_end
from jettison.services.dynamics.springs import spring_force

DATA = Path(__file__).parent / "data"


def test_force_law_is_push_only_and_scaled_by_power():
    """F = alpha (Fmax - K x - C dx/dt), clipped at 0."""
    assert spring_force(0.0, 0.0, 5000.0, 27000.0, 0.0, 1.0) == 5000.0
    assert spring_force(0.1, 0.0, 5000.0, 27000.0, 0.0, 1.0) == pytest.approx(2300.0)
    assert spring_force(0.1, 2.0, 5000.0, 27000.0, 100.0, 1.5) == pytest.approx(1.5 * 2100.0)
    assert spring_force(0.3, 0.0, 5000.0, 27000.0, 0.0, 1.0) == 0.0  # would pull: no force
    assert spring_force(0.0, 0.0, 5000.0, 27000.0, 0.0, 0.0) == 0.0  # alpha = 0


def closed_form(mass, force_max, stiffness, release_force, stroke, power):
    """(tau_detach, x_detach, v_detach, which limit ended it)."""
    omega = np.sqrt(power * stiffness / mass)
    x_force = (force_max - release_force) / stiffness
    x_d, limit = (x_force, "force") if x_force < stroke else (stroke, "stroke")
    tau = np.arccos(1.0 - x_d * stiffness / force_max) / omega
    return tau, x_d, force_max / stiffness * omega * np.sin(omega * tau), limit


def test_single_springs_follow_harmonic_motion_and_detach():
    scenario = load_scenario(DATA / "dynamics_spring.toml")
    scenario["run"]["t_end"] = 0.2
    solver = DynamicsSolver(scenario)
    t_active = 0.01
    cases = {"forward": ("probe", 1.0), "aft": ("other", -1.0)}
    expected = {}
    for spring, (body, _) in cases.items():
        s = scenario["springs"][spring]
        expected[spring] = closed_form(scenario["bodies"][body]["mass"], s["force_max"],
                                       s["stiffness"], s["release_force"], s["stroke"],
                                       s["power"])
    assert expected["forward"][3] == "stroke" and expected["aft"][3] == "force"
    # Mid-stroke check of x(t) against the closed form, while both act.
    result = None
    for k in range(30):
        result = solver.advance(k * 1e-3, 1e-3, {})
    for spring, (body, sign) in cases.items():
        s = scenario["springs"][spring]
        omega = np.sqrt(s["power"] * s["stiffness"] / scenario["bodies"][body]["mass"])
        x = s["force_max"] / s["stiffness"] * (1.0 - np.cos(omega * (0.03 - t_active)))
        y0 = scenario["bodies"][body]["cm_world"][1]
        assert sign * (result.bodies[body].position_world[1] - y0) == pytest.approx(x, rel=1e-5)
        assert result.springs[spring].extension == pytest.approx(x, rel=1e-5)
        assert result.springs[spring].force == pytest.approx(
            s["power"] * (s["force_max"] - s["stiffness"] * x), rel=1e-4)
        assert result.springs[spring].state == "active"
    rest, events = run_to_end_from(solver, scenario, 0.03)
    detach = {e["name"]: e["t"] for e in events if e["kind"] == "spring_detach"}
    for spring, (body, sign) in cases.items():
        tau, x_d, v_d, _ = expected[spring]
        assert detach[spring] == pytest.approx(t_active + tau, abs=2e-6)
        assert sign * rest.bodies[body].velocity_world[1] == pytest.approx(v_d, rel=1e-5)
        assert rest.springs[spring].state == "detached"
        assert rest.springs[spring].force == 0.0


def run_to_end_from(solver, scenario, t0):
    result, events, t = None, [], t0
    while t < scenario["run"]["t_end"] - 1e-12:
        result = solver.advance(t, 1e-3, {})
        events += result.events
        t = result.t
    return result, events


def test_activation_events_and_power_zero():
    """Springs arm on their joint's release; at power 0 there is no force at all, so a
    spring detaches the moment it is armed (F = 0 <= 0) and the body never moves."""
    scenario = load_scenario(DATA / "dynamics_spring.toml")
    for s in scenario["springs"].values():
        s["power"] = 0.0
    scenario["run"]["t_end"] = 0.05
    solver = DynamicsSolver(scenario)
    result, events = run_to_end(solver, scenario)
    kinds = {(e["kind"], e["name"]): e["t"] for e in events}
    assert kinds[("spring_activate", "forward")] == pytest.approx(0.01, abs=1e-12)
    assert kinds[("spring_detach", "forward")] == pytest.approx(0.01, abs=1e-12)
    assert np.allclose(result.bodies["probe"].position_world, [0.0, 2.0, 0.0], atol=1e-12)
