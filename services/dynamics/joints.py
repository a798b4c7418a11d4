"""Joints between bodies: DART joint constraints that can be released once.

A joint is a DART constraint (ball, weld or revolute) added to the world's
constraint solver while it is engaged; releasing it removes that very object (an
equal new one would remove nothing) and it never re-engages. A joint on a fixed
body is built as a one-body constraint to the world: same physics, and DART's
solver then sees only the moving body.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import dartpy as dart
import numpy as np

from jettison.interface.products import mat_t_mat, mat_t_vec, norm

from .release import Release, make_release
from .world import Body


def _constraint(kind: str, body0: Body, body1: Body, point: np.ndarray, axis_world):
    """The DART constraint for a joint; built at the bodies' current (initial) poses."""
    moving = [b for b in (body0, body1) if not b.fixed]
    if not moving:
        return None
    nodes = [b.node for b in moving]
    if kind == "spherical":
        return dart.constraint.BallJointConstraint(*nodes, point)
    if kind == "weld":
        return dart.constraint.WeldJointConstraint(*nodes)
    if kind == "revolute":
        axis = np.asarray(axis_world, dtype=float) / norm(axis_world)
        if len(moving) == 1:
            return dart.constraint.RevoluteJointConstraint(nodes[0], point, axis)
        axes = [mat_t_vec(b.rotation_world(), axis) for b in moving]
        return dart.constraint.RevoluteJointConstraint(*nodes, point, *axes)
    raise ValueError(f"joint kind = {kind!r}: unknown (known: spherical, weld, revolute)")


@dataclass
class Joint:
    name: str
    kind: str
    body0: Body
    body1: Body
    point_world: np.ndarray  # (3,) m, at t = 0
    release: Release
    constraint: object
    initial_relative_rotation: np.ndarray  # (3, 3) R1^T R0 at t = 0
    point_body0: np.ndarray  # (3,) the joint point as an offset on bodies[0], its axes
    engaged: bool = True
    reaction_force_world: np.ndarray = field(default_factory=lambda: np.zeros(3))
    #: Couple at the joint point on bodies[0] (zero for a spherical joint), world.
    reaction_moment_world: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def bodies(self) -> list[str]:
        return [self.body0.name, self.body1.name]

    def disengage(self, world: dart.simulation.World) -> None:
        if self.constraint is not None:
            world.getConstraintSolver().removeConstraint(self.constraint)
        self.engaged = False
        self.reaction_force_world = np.zeros(3)
        self.reaction_moment_world = np.zeros(3)


def build_joints(scenario: dict, bodies: dict[str, Body],
                 world: dart.simulation.World) -> dict[str, Joint]:
    """Engaged joints at the bodies' initial poses, their constraints in the world."""
    joints = {}
    for name, table in scenario["joints"].items():
        body0, body1 = (bodies[n] for n in table["bodies"])
        point = np.asarray(table["point_world"], dtype=float)
        constraint = _constraint(table["kind"], body0, body1, point, table["axis_world"])
        if constraint is not None:
            world.getConstraintSolver().addConstraint(constraint)
        relative = mat_t_mat(body1.rotation_world(), body0.rotation_world())
        joints[name] = Joint(name, table["kind"], body0, body1, point,
                             make_release(table["release"]), constraint, relative,
                             body0.offset_body_of(point))
    return joints
