"""Frames and rotations. Quaternions are (w, x, y, z), scalar first, rotating body -> world.

Relative motion is that of a body's CM seen from a reference body's frame (origin
at the reference CM, axes the reference body's, moving and rotating with it). With
r = x_b - x_ref (world), R the reference body's rotation (body -> world) and ω, α its
angular velocity and acceleration (world):

    r_rel = Rᵀ r
    v_rel = Rᵀ (v_b - v_ref - ω × r)                                    = d r_rel / dt
    a_rel = Rᵀ (a_b - a_ref - α × r - 2 ω × (v_b - v_ref - ω × r) - ω × (ω × r))
                                                                        = d v_rel / dt

each in the reference body's axes: v_rel is the time derivative of r_rel, a_rel that
of v_rel. A body fixed to the reference body has r_rel constant and v_rel = a_rel = 0.
"""

from __future__ import annotations

import math

import numpy as np

from .products import mat_t_mat, mat_t_vec, norm


def quat_to_matrix(q_wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrix R (body -> world) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = np.asarray(q_wxyz, dtype=float) / norm(q_wxyz)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def matrix_to_quat(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z), scalar first with w >= 0, of a rotation matrix R.

    Markley's form of Shepperd's method, operation for operation as scipy's
    Rotation.from_matrix does it (so the two agree bit for bit), at a few µs instead of
    ~70: the largest of R00, R11, R22 and tr R says which component comes from the
    diagonal (4 q_i^2 = 1 - tr R + 2 R_ii, or 4 w^2 = 1 + tr R) and which from the
    sums and differences of the off-diagonal pairs; then all four are normalised. A
    matrix that is not orthogonal to 1e-12 is replaced by its nearest rotation
    U Vᵀ (its SVD R = U S Vᵀ) first, as scipy does."""
    m = np.asarray(rotation, dtype=float)
    rows = m.tolist()
    if _determinant(rows) <= 0.0:
        raise ValueError(f"not a rotation matrix (determinant <= 0): {m.tolist()}")
    if not _orthogonal(rows):
        u, _, vt = np.linalg.svd(m)
        rows = (u @ vt).tolist()  # as scipy does (LAPACK's SVD is machine-dependent anyway)
    q = _markley(rows)  # (x, y, z, w)
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    x, y, z, w = (c / norm for c in q)
    return np.array([-w, -x, -y, -z] if w < 0.0 else [w, x, y, z])


def _markley(m: list[list[float]]) -> list[float]:
    """The unnormalised (x, y, z, w) of a rotation matrix, as scipy computes it."""
    trace = m[0][0] + m[1][1] + m[2][2]
    decision = [m[0][0], m[1][1], m[2][2], trace]
    choice = max(range(4), key=lambda n: (decision[n], -n))  # the first of equal largest
    q = [0.0, 0.0, 0.0, 0.0]
    if choice == 3:
        q[0], q[1], q[2] = m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1]
        q[3] = 1 + trace
        return q
    i = choice
    j, k = (i + 1) % 3, (i + 2) % 3
    q[i] = 1 - trace + 2 * m[i][i]
    q[j] = m[j][i] + m[i][j]
    q[k] = m[k][i] + m[i][k]
    q[3] = m[k][j] - m[j][k]
    return q


def _determinant(m: list[list[float]]) -> float:
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


def _orthogonal(m: list[list[float]]) -> bool:
    """R Rᵀ = I to scipy's test: numpy.isclose with atol 1e-12 (and its rtol 1e-5)."""
    for i in range(3):
        for j in range(i, 3):
            gram = m[i][0] * m[j][0] + m[i][1] * m[j][1] + m[i][2] * m[j][2]
            target = 1.0 if i == j else 0.0
            if abs(gram - target) > 1e-12 + 1e-5 * target:
                return False
    return True


def yaw_deg(rotation: np.ndarray) -> float:
    """Yaw ψ (rotation about z, z-y-x Euler sequence) of a rotation matrix, degrees."""
    return float(np.degrees(np.arctan2(rotation[1, 0], rotation[0, 0])))


def _velocity_seen_world(ref: dict, body: dict, offset: np.ndarray) -> np.ndarray:
    """v_b - v_ref - ω × r in world axes: the CM velocity as the reference frame sees it."""
    return body["velocity_world"] - ref["velocity_world"] - np.cross(
        ref["angular_velocity_world"], offset)


def relative_motion(ref: dict, body: dict) -> dict:
    """r_rel, v_rel (module docstring; m, m/s, reference body's axes) of a body's CM and its
    yaw relative to the reference body (degrees). `ref`/`body` are BodyState messages."""
    r_ref = quat_to_matrix(ref["orientation_wxyz"])
    r_body = quat_to_matrix(body["orientation_wxyz"])
    offset = body["position_world"] - ref["position_world"]
    v_rel = _velocity_seen_world(ref, body, offset)
    return {"position": mat_t_vec(r_ref, offset), "velocity": mat_t_vec(r_ref, v_rel),
            "yaw_deg": yaw_deg(mat_t_mat(r_ref, r_body))}


def relative_acceleration(ref: dict, body: dict) -> np.ndarray:
    """a_rel (module docstring; m/s², reference body's axes): the body's CM acceleration
    seen from the reference body's rotating, accelerating frame. `ref` also needs
    angular_acceleration_world, both need acceleration_world."""
    rotation = quat_to_matrix(ref["orientation_wxyz"])
    omega, alpha = ref["angular_velocity_world"], ref["angular_acceleration_world"]
    r = body["position_world"] - ref["position_world"]
    v_seen = _velocity_seen_world(ref, body, r)
    a = (body["acceleration_world"] - ref["acceleration_world"] - np.cross(alpha, r)
         - 2.0 * np.cross(omega, v_seen) - np.cross(omega, np.cross(omega, r)))
    return mat_t_vec(rotation, a)
