"""Thrusters: a thrust table fixed on a body, lit by an event.

Thrust T(tau) is linearly interpolated in the table, tau being the time since
ignition; zero before ignition and after the table's last row (burn-out). It acts
at a point fixed on the body along `direction_body` (body axes), so it turns with
the body: F_world = T(tau) R d_body / |d_body|.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jettison.interface.products import mat_vec, norm


@dataclass
class Thruster:
    name: str
    body: str
    point_body: np.ndarray  # (3,) offset from the CM, body axes
    direction_body: np.ndarray  # (3,) unit, body axes
    table_t: np.ndarray  # (n,) s since ignition
    table_thrust: np.ndarray  # (n,) N
    ignite_on: str
    t_ignition: float | None = None

    def thrust(self, t: float) -> float:
        if self.t_ignition is None:
            return 0.0
        tau = t - self.t_ignition
        if tau < self.table_t[0] or tau > self.table_t[-1]:
            return 0.0
        return float(np.interp(tau, self.table_t, self.table_thrust))

    def pushes(self, bodies, t: float) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """(body, force_world, point_world) held over the next step (evaluated at its start t)."""
        thrust = self.thrust(t)
        if thrust == 0.0:
            return []
        body = bodies[self.body]
        force = thrust * mat_vec(body.rotation_world(), self.direction_body)
        return [(self.body, force, body.point_world(self.point_body))]


def build_thrusters(scenario: dict, bodies) -> dict[str, Thruster]:
    thrusters = {}
    for name, t in scenario["thrusters"].items():
        table = np.asarray(t["thrust_table"], dtype=float)
        direction = np.asarray(t["direction_body"], dtype=float)
        thrusters[name] = Thruster(
            name, t["body"], bodies[t["body"]].offset_body_of(t["point_world"]),
            direction / norm(direction), table[:, 0], table[:, 1], t["ignite_on"])
    return thrusters
