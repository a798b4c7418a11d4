"""Frames and rotations. Quaternions are (w, x, y, z), scalar first, rotating body -> world."""

from __future__ import annotations

import numpy as np


def quat_to_matrix(q_wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrix R (body -> world) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = np.asarray(q_wxyz, dtype=float) / np.linalg.norm(q_wxyz)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def yaw_deg(rotation: np.ndarray) -> float:
    """Yaw ψ (rotation about z, z-y-x Euler sequence) of a rotation matrix, degrees."""
    return float(np.degrees(np.arctan2(rotation[1, 0], rotation[0, 0])))


def relative_motion(ref: dict, body: dict) -> dict:
    """A body's CM position and velocity relative to a reference body, in the reference
    body's frame, and its yaw relative to it. `ref`/`body` are BodyState messages."""
    r_ref = quat_to_matrix(ref["orientation_wxyz"])
    r_body = quat_to_matrix(body["orientation_wxyz"])
    offset = body["position_world"] - ref["position_world"]
    # Velocity seen from the (possibly rotating) reference frame.
    v_rel = body["velocity_world"] - ref["velocity_world"] - np.cross(
        ref["angular_velocity_world"], offset)
    return {"position": r_ref.T @ offset, "velocity": r_ref.T @ v_rel,
            "yaw_deg": yaw_deg(r_ref.T @ r_body)}
