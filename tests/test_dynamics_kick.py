"""The leapfrog-weighted kick (kick.py) and the mid-step velocities (midstep.py), alone.

References: semi-implicit Euler (v += h a; x += h v) with the kick
(h_prev F_old + h F_new) / 2 is leapfrog, which is exact for a force that is
constant between step boundaries: x(t) is then piecewise quadratic, here with uneven
steps, a start from rest and a force jump at a boundary. Tolerance: round-off,
1e-12 relative. Finite differences of a velocity quadratic in time: the slope
between t0 and t1 is c (t0 + t1), exact to round-off.
"""

from __future__ import annotations

import numpy as np
import pytest

from jettison.services.dynamics.kick import NO_JUMP, Jump, LeapfrogKick
from jettison.services.dynamics.midstep import KEEP, MidStepVelocities


def push(force_x: float):
    return ("b", np.array([force_x, 0.0, 0.0]), np.zeros(3), np.zeros(3))


def exact_position(t: float, t_jump: float, f_before: float, f_after: float, mass: float) -> float:
    if t <= t_jump:
        return 0.5 * f_before / mass * t**2
    v_jump = f_before / mass * t_jump
    return 0.5 * f_before / mass * t_jump**2 + v_jump * (t - t_jump) + 0.5 * f_after / mass * (t - t_jump)**2


def test_kicks_integrate_a_piecewise_constant_force_exactly():
    mass, f_before, f_after = 2.0, 6.0, -10.0
    steps = [1e-3, 7e-4, 1.3e-3, 1e-3, 4e-4, 1e-3, 2e-3, 6e-4]
    jump_after = 3  # the force jumps at the boundary after the third step
    kick, x, v, t = LeapfrogKick(), 0.0, 0.0, 0.0
    force = f_before
    for n, h in enumerate(steps):
        if n == jump_after:
            t_jump = t
            kick.before_change(lambda: [push(f_before)])
            force = f_after
        impulse = sum(weight * p[1][0] for pushes, weight in kick.weighted([push(force)], h)
                      for p in pushes)
        v += h * impulse / mass
        x += h * v
        t += h
        kick.step_stands(h)
        assert x == pytest.approx(exact_position(t, t_jump if n >= jump_after else np.inf,
                                                 f_before, f_after, mass), rel=1e-12)


def test_f_old_is_the_set_before_the_first_change_at_a_boundary():
    kick = LeapfrogKick()
    assert kick.boundary is NO_JUMP
    kick.before_change(lambda: [push(1.0)], [push(5.0)])

    def must_not_be_read():
        raise AssertionError("F_old was already taken at this boundary")

    kick.before_change(must_not_be_read, [push(7.0)])
    assert isinstance(kick.boundary, Jump)
    assert [p[1][0] for p in kick.boundary.old] == [1.0, 5.0, 7.0]
    kick.step_stands(2e-3)
    assert kick.boundary is NO_JUMP and kick.h_prev == 2e-3


def test_accelerations_span_at_least_the_asked_time():
    c = 3.0
    samples = MidStepVelocities(0.0, {"b": (np.zeros(3), np.zeros(3))})
    for t in (0.6, 0.9, 1.0):
        samples.add(t, {"b": (np.array([c * t * t, 0.0, 0.0]), np.array([0.0, 0.0, 2.0 * t]))})
    acc, alpha = samples.accelerations(0.3)["b"]
    assert acc[0] == pytest.approx(c * (0.6 + 1.0), rel=1e-14)  # from 0.6: the newest >= 0.3 back
    assert alpha[2] == pytest.approx(2.0, rel=1e-14)
    acc, _ = samples.accelerations(5.0)["b"]  # nothing that far back: the oldest kept
    assert acc[0] == pytest.approx(c * (0.0 + 1.0), rel=1e-14)
    for t in (1.1, 1.2, 1.3):
        samples.add(t, {"b": (np.zeros(3), np.zeros(3))})
    assert len(samples.samples) == KEEP and samples.latest_t == 1.3
