"""The dynamics command-line report states the same relative motion as summary.json.

Reference: a booster fixed to a core that spins at ω about z (and drifts) does not
move relative to it: dVx = dVy = 0, and dX, dY are its offset in the core's axes.
Leaving out the ω × r term would report dVx = -ω dY instead.
"""

from __future__ import annotations

import re

import numpy as np

from jettison.services.dynamics.report import relative_lines
from jettison.services.dynamics.results import BodyState, StepResult


def state(position, orientation, velocity, omega_world) -> BodyState:
    zero = np.zeros(3)
    return BodyState(np.asarray(position, float), np.asarray(orientation, float),
                     np.asarray(velocity, float), np.asarray(omega_world, float),
                     np.asarray(omega_world, float), zero, zero)


def test_a_booster_fixed_to_a_spinning_core_does_not_move_relative_to_it():
    rate, angle = 0.5, 0.3
    q = [np.cos(0.5 * angle), 0.0, 0.0, np.sin(0.5 * angle)]
    c, s = np.cos(angle), np.sin(angle)
    offset_core = np.array([1.5, 2.0, 0.0])  # core axes
    r = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ offset_core
    core_velocity = np.array([3.0, 0.2, 0.0])
    omega = np.array([0.0, 0.0, rate])
    result = StepResult(1.0, {
        "core": state([10.0, 1.0, 0.0], q, core_velocity, omega),
        "booster": state(np.array([10.0, 1.0, 0.0]) + r, q, core_velocity + np.cross(omega, r), omega)},
        {}, {})
    scenario = {"run": {"reference_body": "core"},
                "bodies": {"core": {"fixed": False}, "booster": {"fixed": False}}}
    line = next(x for x in relative_lines(scenario, result) if x.strip().startswith("booster"))
    values = dict(re.findall(r"(dX|dY|dVx|dVy) ([+-][0-9.]+)", line))
    assert float(values["dX"]) == 1.5 and float(values["dY"]) == 2.0
    assert abs(float(values["dVx"])) == 0.0 and abs(float(values["dVy"])) == 0.0
