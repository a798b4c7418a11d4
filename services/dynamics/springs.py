"""Spring ejectors: the force law as a pure function, and each spring's state machine.

Law (shared/standard-case.md), along the unit vector u from the anchor A (on
bodies[0]) to the point P (on bodies[1]), r = |P - A|:

    F = alpha * (Fmax - K (r - L0) - C dr/dt),   F >= 0 (push only)

alpha is the spring `power`; it scales Fmax, K, C and the release force, not the
stroke (alpha = 0: no force at all). The spring is `inactive` until its `active_on`
event, `active` after it, and `detached` for good once F <= alpha * release_force or
r - L0 >= stroke, whichever comes first. The force on P is +F u, on A it is -F u.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from jettison.interface.products import dot3, mat_vec

from .world import cross

INACTIVE, ACTIVE, DETACHED = "inactive", "active", "detached"


def spring_force(extension: float, extension_rate: float, force_max: float,
                 stiffness: float, damping: float, power: float) -> float:
    """F = power (Fmax - K x - C dx/dt), clipped at 0 (push only); x = r - L0, N."""
    return max(0.0, power * (force_max - stiffness * extension - damping * extension_rate))


@dataclass
class Spring:
    """One ejector: its law, where it is attached, and its state."""

    name: str
    body_a: str
    body_p: str
    anchor_body: np.ndarray  # (3,) offset of A from bodies[0]'s CM, its body axes
    point_body: np.ndarray  # (3,) offset of P from bodies[1]'s CM, its body axes
    force_max: float
    stiffness: float
    damping: float
    free_length: float
    release_force: float
    stroke: float
    power: float
    active_on: str
    state: str = INACTIVE

    def geometry(self, bodies) -> tuple[np.ndarray, np.ndarray, float, float]:
        """(A_world, P_world, extension r - L0, extension rate dr/dt), cached per state."""
        return self._geometry_of(bodies)[:4]

    def _geometry_of(self, bodies) -> tuple:
        """geometry() and then P - A and r = |P - A|, cached per state of both bodies."""
        a, p = bodies[self.body_a], bodies[self.body_p]
        key = (a.version, p.version)
        cached = getattr(self, "_geometry", None)
        if cached is None or cached[0] != key:
            self._geometry = (key, self._geometry_now(a, p))
        return self._geometry[1]

    def _geometry_now(self, a, p) -> tuple:
        # Body.point_world and point_velocity_world, each lever arm R offset computed once.
        arm_a = mat_vec(a.rotation_world(), self.anchor_body)
        arm_p = mat_vec(p.rotation_world(), self.point_body)
        anchor, point = a.position_world() + arm_a, p.position_world() + arm_p
        gap = point - anchor
        r = math.sqrt(dot3(gap, gap))
        velocity_p = p.velocity_world() + cross(p.angular_velocity_world(), arm_p)
        velocity_a = a.velocity_world() + cross(a.angular_velocity_world(), arm_a)
        rate = dot3(gap, velocity_p - velocity_a) / r
        return anchor, point, r - self.free_length, rate, gap, r

    def force(self, extension: float, rate: float) -> float:
        return spring_force(extension, rate, self.force_max, self.stiffness,
                            self.damping, self.power)

    def detach_margin(self, bodies) -> float:
        """>= 0 once the spring must detach: max(F_release - F, x - stroke)."""
        _, _, extension, rate = self.geometry(bodies)
        return max(self.power * self.release_force - self.force(extension, rate),
                   extension - self.stroke)

    def pushes(self, bodies) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """(body, force_world, point_world) of this spring's push on both bodies."""
        if self.state != ACTIVE:
            return []
        anchor, point, extension, rate, gap, r = self._geometry_of(bodies)
        push = self.force(extension, rate) * gap / r
        return [(self.body_p, push, point), (self.body_a, -push, anchor)]

    def report(self, bodies) -> dict:
        _, _, extension, rate = self.geometry(bodies)
        force = self.force(extension, rate) if self.state == ACTIVE else 0.0
        return {"force": force, "extension": extension, "state": self.state}


def build_springs(scenario: dict, bodies) -> dict[str, Spring]:
    """Springs from the scenario, attached at their t = 0 world points."""
    springs = {}
    for name, t in scenario["springs"].items():
        body_a, body_p = t["bodies"]
        springs[name] = Spring(
            name, body_a, body_p,
            bodies[body_a].offset_body_of(t["anchor_world"]),
            bodies[body_p].offset_body_of(t["point_world"]),
            float(t["force_max"]), float(t["stiffness"]), float(t["damping"]),
            float(t["free_length"]), float(t["release_force"]), float(t["stroke"]),
            float(t["power"]), t["active_on"])
    return springs
