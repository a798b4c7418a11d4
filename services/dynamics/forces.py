"""The force set on the bodies, and putting a weighted kick of it onto DART.

A push is (body, force_world N, point_world m, couple_world N m). The force set of
a moment is gravity at each free body's CM, the coupling loads (force at the CM and
moment about it, held over the coupling step), the active springs and the burning
thrusters. DART clears external forces after each step, so a kick is re-applied
before every DART step, as each body's resultant force at its CM and moment about it;
`apply_kick` returns those too, for the joint reactions.
"""

from __future__ import annotations

import numpy as np

from .kick import Push
from .world import Body, cross

#: The couple of a push that has none, and the start of a body's sum: one read-only
#: array instead of a new one for each of the ~5 pushes of each DART step.
ZERO = np.zeros(3)
ZERO.setflags(write=False)


def force_set(bodies: dict[str, Body], gravity_world: np.ndarray, loads: dict,
              springs: dict, thrusters: dict, t: float) -> list[Push]:
    """Gravity, the coupling loads, the springs and the thrusters at time t."""
    pushes = [(n, b.mass * gravity_world, b.position_world(), ZERO)
              for n, b in bodies.items() if not b.fixed]
    pushes += [(n, f, bodies[n].position_world(), m) for n, (f, m) in loads.items()]
    forces = [p for s in springs.values() for p in s.pushes(bodies)]
    forces += [p for th in thrusters.values() for p in th.pushes(bodies, t)]
    return pushes + [(n, f, p, ZERO) for n, f, p in forces]


def apply_kick(bodies: dict[str, Body], weighted) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Put the weighted pushes onto DART as one force at each body's CM and one couple;
    {body: (force_world, moment_world about the CM)}, what DART was given."""
    applied: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for pushes, weight in weighted:
        for name, force, point, couple in pushes:
            body = bodies[name]
            if body.fixed:
                continue  # DART does not move it; its reactions come from the other body
            # weight >= 0, so weight * ZERO is ZERO to the bit (+0.0): no new array.
            weighted_couple = ZERO if couple is ZERO and weight >= 0.0 else weight * couple
            _accumulate(body, applied, weight * force, point, weighted_couple)
    # One call pair per body, not per push: each dartpy call costs microseconds.
    for name, (force, moment) in applied.items():
        node = bodies[name].node
        node.addExtForce(force, bodies[name].position_world(), False, False)
        node.addExtTorque(moment, False)
    return applied


def _accumulate(body: Body, applied: dict, force: np.ndarray, point_world: np.ndarray,
                couple: np.ndarray) -> None:
    """Add a push to the body's resultant force and its moment about the CM."""
    f, m = applied.get(body.name) or (ZERO, ZERO)
    arm = point_world - body.position_world()
    applied[body.name] = (f + force, m + couple + cross(arm, force))


def reaction_pushes(joint) -> list[Push]:
    """A joint's last reaction as a push on both bodies: part of F_old at its release."""
    point = joint.body0.point_world(joint.point_body0)
    force, couple = joint.reaction_force_world, joint.reaction_moment_world
    return [(joint.body0.name, force, point, couple), (joint.body1.name, -force, point, -couple)]


def checked_loads(loads: dict, bodies: dict) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """{body: (force_world N, moment_world N m about the CM)} as float 3-vectors."""
    checked = {}
    for name, (force, moment) in loads.items():
        if name not in bodies:
            raise ValueError(f"loads[{name!r}]: no such body; bodies: {list(bodies)}")
        checked[name] = (np.asarray(force, float).reshape(3), np.asarray(moment, float).reshape(3))
    return checked
