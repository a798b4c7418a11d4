"""Build the DART world from a resolved scenario, and read and write body states.

Each scenario body is its own DART skeleton with one body node whose origin is the
CM (the inertia is given about the CM, so the node's local COM offset is zero). A
free body hangs on a FreeJoint; a `fixed` body on a WeldJoint to the world, which
DART never moves. Body-frame axes are those of the scenario: parallel to world at
t = 0 unless `orientation_wxyz` (w, x, y, z, scalar first) says otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import dartpy as dart
import numpy as np

from jettison.interface.frames import quat_to_matrix
from jettison.interface.products import mat_t_vec, mat_vec

from .settings import DynamicsSettings


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for 3-vectors; np.cross costs ~50 us a call, which dominated a step. In
    Python floats (the same IEEE doubles as numpy's scalars, at a third of the cost)."""
    (a0, a1, a2), (b0, b1, b2) = a.tolist(), b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


@dataclass(eq=False)  # a body is equal only to itself
class Body:
    """One scenario body and its DART handles."""

    name: str
    mass: float
    inertia_body: np.ndarray  # (3, 3) kg m², about the CM, body axes
    fixed: bool
    skeleton: dart.dynamics.Skeleton
    node: dart.dynamics.BodyNode
    _cache: tuple | None = field(default=None, init=False, repr=False)
    version: int = field(default=0, init=False)  # counts the states: lets others cache on one

    def invalidate(self) -> None:
        """Forget the cached pose and twist; call after every DART step or state reset."""
        if self.fixed:
            return  # DART never moves a body welded to the world: its state stands
        self._cache = None
        self.version += 1

    def _state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        # Reading DART costs microseconds a call and a step reads each body ~100 times.
        cache = self._cache
        if cache is None:
            pose = self.node.getWorldTransform()
            self._cache = cache = (np.asarray(pose.translation(), dtype=float),
                                   np.asarray(pose.rotation(), dtype=float),
                                   np.asarray(self.node.getLinearVelocity(), dtype=float),
                                   np.asarray(self.node.getAngularVelocity(), dtype=float))
        return cache

    # `self._cache or self._state()`: a read of the cached state without a call.
    def position_world(self) -> np.ndarray:
        return (self._cache or self._state())[0]

    def rotation_world(self) -> np.ndarray:
        """Rotation matrix taking body-frame vectors to world."""
        return (self._cache or self._state())[1]

    def velocity_world(self) -> np.ndarray:
        return (self._cache or self._state())[2]

    def angular_velocity_world(self) -> np.ndarray:
        return (self._cache or self._state())[3]

    def twist_world(self) -> tuple[np.ndarray, np.ndarray]:
        """(CM velocity, angular velocity), world."""
        state = self._cache or self._state()
        return state[2], state[3]

    def point_world(self, offset_body: np.ndarray) -> np.ndarray:
        """World position of a point fixed on the body (offset from the CM, body axes)."""
        return self.position_world() + mat_vec(self.rotation_world(), offset_body)

    def point_velocity_world(self, offset_body: np.ndarray) -> np.ndarray:
        """v_P = v_cm + omega x (R offset)."""
        arm = mat_vec(self.rotation_world(), offset_body)
        return self.velocity_world() + cross(self.angular_velocity_world(), arm)

    def offset_body_of(self, point_world: np.ndarray) -> np.ndarray:
        """Body-frame offset from the CM of a world point at the current pose."""
        return mat_t_vec(self.rotation_world(), np.asarray(point_world, float) - self.position_world())


def _isometry(position: np.ndarray, rotation: np.ndarray) -> dart.math.Isometry3:
    pose = dart.math.Isometry3()
    pose.set_rotation(rotation)
    pose.set_translation(position)
    return pose


def _build_body(name: str, table: dict) -> Body:
    mass = float(table["mass"])
    inertia = np.asarray(table["inertia_body"], dtype=float)
    position = np.asarray(table["cm_world"], dtype=float)
    rotation = quat_to_matrix(table["orientation_wxyz"])
    skeleton = dart.dynamics.Skeleton(name)
    if table["fixed"]:
        joint, node = skeleton.createWeldJointAndBodyNodePair()
        joint.setTransformFromParentBodyNode(_isometry(position, rotation))
    else:
        joint, node = skeleton.createFreeJointAndBodyNodePair()
        joint.setTransform(_isometry(position, rotation))
        # FreeJoint velocities: the world-frame twist of the CM, given here in world.
        joint.setLinearVelocity(np.asarray(table["velocity_world"], dtype=float))
        joint.setAngularVelocity(mat_vec(rotation, table["angular_velocity_body"]))
    node.setName(name)
    node.setInertia(dart.dynamics.Inertia(mass, np.zeros(3), inertia))
    return Body(name, mass, inertia, bool(table["fixed"]), skeleton, node)


def build_world(scenario: dict) -> tuple[dart.simulation.World, dict[str, Body]]:
    """A DART world holding every scenario body at its initial pose and velocity."""
    world = dart.simulation.World()
    world.setGravity(np.asarray(scenario["environment"]["gravity_world"], dtype=float))
    world.setTimeStep(DynamicsSettings.from_scenario(scenario).internal_dt)
    world.setTime(float(scenario["run"]["t_start"]))
    bodies = {}
    for name, table in scenario["bodies"].items():
        body = _build_body(name, table)
        world.addSkeleton(body.skeleton)
        bodies[name] = body
    return world, bodies


@dataclass
class WorldState:
    """Everything needed to put the DART world back where it was."""

    t: float
    positions: dict[str, np.ndarray]
    velocities: dict[str, np.ndarray]


def save_state(world: dart.simulation.World, bodies: dict[str, Body]) -> WorldState:
    moving = [b for b in bodies.values() if not b.fixed]
    return WorldState(
        world.getTime(),
        {b.name: np.array(b.skeleton.getPositions()) for b in moving},
        {b.name: np.array(b.skeleton.getVelocities()) for b in moving},
    )


def restore_state(world: dart.simulation.World, bodies: dict[str, Body], state: WorldState) -> None:
    for name, q in state.positions.items():
        bodies[name].skeleton.setPositions(q)
        bodies[name].skeleton.setVelocities(state.velocities[name])
        bodies[name].invalidate()
    world.setTime(state.t)


def step_world(world: dart.simulation.World, bodies: dict[str, Body], h: float) -> None:
    """One DART step of length h; the bodies' cached states are dropped."""
    world.setTimeStep(h)
    world.step()
    for body in bodies.values():
        body.invalidate()
