"""Each joint release condition on its own, in a small scenario with a hand-derived answer.

Files: tests/data/dynamics_release_*.toml (a fixed core and a free probe).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jettison.scenario import load_scenario
from jettison.services.dynamics.solver import DynamicsSolver, run_to_end

DATA = Path(__file__).parent / "data"
G = 9.80665


def run(name: str, t_end: float, loads=None):
    scenario = load_scenario(DATA / f"dynamics_{name}.toml")
    scenario["run"]["t_end"] = t_end
    solver = DynamicsSolver(scenario)
    result, events = run_to_end(solver, scenario, loads)
    return result, events


def release_time(events, joint: str) -> float:
    (t,) = [e["t"] for e in events if e["kind"] == "joint_release" and e["name"] == joint]
    return t


def test_time_release_then_free_fall():
    """Held at rest until t = 0.05 s, then x - x0 = g (t - 0.05)^2 / 2. The solver's
    kicks are leapfrog-weighted, exact for a constant force, so 1e-9 m (round-off
    and the joint's drift while held)."""
    result, events = run("release_time", 0.2)
    assert release_time(events, "hold") == pytest.approx(0.05, abs=1e-12)
    probe = result.bodies["probe"]
    assert probe.position_world[0] == pytest.approx(0.5 * G * 0.15**2, abs=1e-9)
    assert probe.velocity_world[0] == pytest.approx(G * 0.15, abs=1e-9)
    assert np.allclose(probe.position_world[1:], [2.0, 0.0], atol=1e-9)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_relative_angle_release_located_inside_the_step(sign):
    """Pinned at its CM under a moment M about z: psi = M t^2 / (2 Izz), so it
    reaches 2 deg at t* = sqrt(2 Izz theta / M), either sense (|psi| is used).
    Rotation at a constant rate change about a fixed axis is integrated exactly,
    so the error is the bisection's tolerance, 1e-6 s (far inside a 1e-4 s step)."""
    moment, izz, theta = 100.0, 25.0, np.radians(2.0)
    loads = {"probe": (np.zeros(3), np.array([0.0, 0.0, sign * moment]))}
    result, events = run("release_angle", 0.2, loads)
    t_star = np.sqrt(2.0 * izz * theta / moment)
    assert release_time(events, "pin") == pytest.approx(t_star, abs=1.5e-6)
    r = result.bodies["probe"].angular_velocity_body[2]
    assert r == pytest.approx(sign * moment / izz * 0.2, rel=1e-9)


def test_reaction_force_release_and_reported_reaction():
    """The bolt carries the ramp thrust T = 1e4 t N, so its reaction on the probe is
    -T along y and it breaks when T = 1000 N, at t = 0.1 s. The reaction is a step
    quantity (thrust held at the step's start), so the break is found at the end of
    the step in which it is reached: within one internal step, 1e-4 s."""
    result, events = run("release_reaction", 0.05)
    reaction = result.joints["bolt"].force_world
    # Over the last step the thrust was 1e4 (0.05 - 1e-4) N.
    assert reaction == pytest.approx([0.0, -1e4 * (0.05 - 1e-4), 0.0], abs=1e-3)
    result, events = run("release_reaction", 0.15)
    t_break = release_time(events, "bolt")
    assert 0.1 - 1e-9 <= t_break <= 0.1 + 1e-4 + 1e-9
    assert not result.joints["bolt"].engaged
    assert np.allclose(result.joints["bolt"].force_world, 0.0)
    assert result.bodies["probe"].velocity_world[1] > 0.0


def test_after_event_release_with_delay():
    """`second` goes 0.03 s after `first` (t = 0.02 s): at 0.05 s exactly; each body
    then falls freely from its release, x = g (t - t_r)^2 / 2, exact to round-off."""
    result, events = run("release_after_event", 0.1)
    assert release_time(events, "first") == pytest.approx(0.02, abs=1e-12)
    assert release_time(events, "second") == pytest.approx(0.05, abs=1e-12)
    assert result.bodies["other"].position_world[0] == pytest.approx(0.5 * G * 0.08**2, abs=1e-9)
    assert result.bodies["probe"].position_world[0] == pytest.approx(0.5 * G * 0.05**2, abs=1e-9)


def test_after_event_on_a_spring_waits_for_its_detachment():
    """A spring's name as an event means its detachment (not its activation): the
    probe's spring arms at 0.01 s and ends at its stroke at t_d (closed form of
    tests/test_dynamics_spring.py); `late` must release exactly 0.01 s after t_d."""
    scenario = load_scenario(DATA / "dynamics_spring.toml")
    scenario["joints"]["late"] = {
        "kind": "spherical", "bodies": ["other", "core"], "point_world": [0.0, -2.0, 0.0],
        "axis_world": None, "release": {"kind": "after_event", "event": "forward", "delay": 0.01}}
    scenario["joints"]["hold_other"]["release"] = {"kind": "never"}
    scenario["run"]["t_end"] = 0.15
    _, events = run_to_end(DynamicsSolver(scenario), scenario)
    (t_detach,) = [e["t"] for e in events if e["kind"] == "spring_detach"]
    assert release_time(events, "late") == pytest.approx(t_detach + 0.01, abs=1e-12)
