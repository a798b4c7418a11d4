"""What one `DynamicsSolver.advance` returns, at the end of the step."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class BodyState:
    position_world: np.ndarray  # (3,) m, CM
    orientation_wxyz: np.ndarray  # (4,) body-to-world quaternion, scalar first
    velocity_world: np.ndarray  # (3,) m/s, CM
    angular_velocity_world: np.ndarray  # (3,) rad/s
    angular_velocity_body: np.ndarray  # (3,) rad/s, body axes (p, q, r)
    acceleration_world: np.ndarray  # (3,) m/s², CM, finite difference over the last step
    angular_acceleration_world: np.ndarray  # (3,) rad/s²


@dataclass
class SpringState:
    force: float  # N, 0 unless active
    extension: float  # m, r - L0
    state: str  # inactive | active | detached


@dataclass
class JointState:
    """A joint's reaction on its bodies[0], from the Newton–Euler balance of the last
    internal step (its value at that step's start, t - internal_dt); zero once released."""

    engaged: bool
    force_world: np.ndarray  # (3,) N, reaction on bodies[0]
    moment_world: np.ndarray  # (3,) N m, couple on bodies[0] at the joint point


@dataclass
class StepResult:
    t: float
    bodies: dict[str, BodyState]
    springs: dict[str, SpringState]
    joints: dict[str, JointState]
    events: list[dict] = field(default_factory=list)
    clearance: dict[str, float] = field(default_factory=dict)  # m, per joined pair "A-B"
