"""A body's rigid motion from its reference pose (where the mesh was made) to now.

    x_now_world = cm_now_world + R (x_ref_world - cm_ref_world),
R = R_now R_ref^T the rotation (world frame) about the CM that takes the body from its
reference orientation to its current one. Poses are (CM position in world (3,),
orientation quaternion (w, x, y, z), scalar first), the same as `generate_mesh(poses=)`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jettison.interface.products import mat_mat

from ..errors import CfdInputError
from ..mesh.bodies import quaternion_to_matrix


@dataclass(frozen=True)
class RigidMotion:
    rotation: np.ndarray  # (3, 3) world, reference orientation -> current orientation
    cm_reference_world: np.ndarray  # (3,) m
    cm_world: np.ndarray  # (3,) m, now

    def __post_init__(self):
        r = np.asarray(self.rotation, float)
        if r.shape != (3, 3) or not np.allclose(r @ r.T, np.eye(3), atol=1e-9) or np.linalg.det(r) < 0:
            raise CfdInputError(f"RigidMotion.rotation must be a proper 3x3 rotation, got {self.rotation!r}")
        for key in ("cm_reference_world", "cm_world"):
            v = np.asarray(getattr(self, key), float)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise CfdInputError(f"RigidMotion.{key} must be 3 finite numbers (m), got {v!r}")
        object.__setattr__(self, "rotation", r)
        object.__setattr__(self, "cm_reference_world", np.asarray(self.cm_reference_world, float))
        object.__setattr__(self, "cm_world", np.asarray(self.cm_world, float))

    @classmethod
    def identity(cls, cm_world) -> RigidMotion:
        return cls(np.eye(3), np.asarray(cm_world, float), np.asarray(cm_world, float))

    @classmethod
    def from_poses(cls, reference_pose, current_pose) -> RigidMotion:
        """From two (cm_world (3,), quaternion (w, x, y, z)) poses of the same body."""
        (c0, q0), (c1, q1) = reference_pose, current_pose
        r0, r1 = quaternion_to_matrix(q0), quaternion_to_matrix(q1)
        # An unchanged orientation gives exactly no rotation (r1 r0^T is I only to round-off).
        rotation = np.eye(3) if np.array_equal(np.asarray(q0), np.asarray(q1)) else mat_mat(r1, r0.T)
        return cls(rotation, np.asarray(c0, float), np.asarray(c1, float))

    def apply(self, points_world: np.ndarray) -> np.ndarray:
        """Reference positions (P, 3) m -> current positions (P, 3) m, world."""
        return points_world + self.displacement(points_world)

    def displacement(self, points_world: np.ndarray) -> np.ndarray:
        """T(x) - x = (R - I)(x - c_ref) + (c_now - c_ref): exactly 0 for an unchanged pose."""
        r = points_world - self.cm_reference_world
        # R r row by row in elementwise products, not `r @ R.T`: BLAS's kernel, and so the
        # last bits of every node's position, would vary with the CPU (interface/products.py).
        R = self.rotation
        rotated = np.stack([r[:, 0] * R[x, 0] + r[:, 1] * R[x, 1] + r[:, 2] * R[x, 2]
                            for x in range(3)], axis=1)
        return (rotated - r) + (self.cm_world - self.cm_reference_world)

