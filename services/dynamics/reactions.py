"""Joint reactions from each body's Newton–Euler balance over the last step.

For a moving body B (mass m, world inertia I_w = R I_body R^T) the constraint
wrench is what the applied forces do not explain:

    F_c = m a - m g - F_applied
    M_c = I_w alpha + omega x (I_w omega) - M_applied      (about the CM)

with a and alpha the finite-difference accelerations of the step. F_c, M_c are
shared among the engaged joints touching B: a spherical joint carries a force f_j
at its point p_j, a weld or revolute joint also a couple c_j, so that
sum f_j = F_c and sum (p_j - x_cm) x f_j + c_j = M_c; the minimum-norm solution
(least squares) picks one split when several joints hold the body (the split of a
statically indeterminate pair is not unique, as in any rigid model).
"""

from __future__ import annotations

import numpy as np

from jettison.interface.products import mat_mat, mat_vec

from .min_norm import min_norm_lstsq
from .world import cross

_EYE, _ZEROS = np.eye(3), np.zeros((3, 3))


def _cross_matrix(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def constraint_wrench(body, gravity: np.ndarray, applied: tuple[np.ndarray, np.ndarray],
                      before: tuple[np.ndarray, np.ndarray], h: float):
    """(F_c, M_c about the CM), world, on `body` over the step that ended now."""
    v0, w0 = before
    v1, w1 = body.velocity_world(), body.angular_velocity_world()
    rotation = body.rotation_world()
    inertia_world = mat_mat(mat_mat(rotation, body.inertia_body), rotation.T)
    force = body.mass * (v1 - v0) / h - body.mass * gravity - applied[0]
    moment = (mat_vec(inertia_world, (w1 - w0) / h) + cross(w1, mat_vec(inertia_world, w1))
              - applied[1])
    return force, moment


def split_among_joints(body, joints: list, wrench: tuple[np.ndarray, np.ndarray]) -> dict:
    """{joint name: (force_world, couple_world) on the joint's bodies[0]}."""
    layout = [(joint, joint.kind != "spherical") for joint in joints]
    # Columns per joint: sign [I; [arm]x] for its force, sign [0; I] for its couple; the
    # entries are filled in place, to the same values (and signed zeros) as stacking them.
    matrix = np.empty((6, sum(6 if has_couple else 3 for _, has_couple in layout)))
    cm, k = body.position_world(), 0
    for joint, has_couple in layout:
        sign = 1.0 if joint.body0 is body else -1.0
        arm = joint.body0.point_world(joint.point_body0) - cm
        matrix[:3, k:k + 3] = sign * _EYE
        matrix[3:, k:k + 3] = sign * _cross_matrix(arm)
        if has_couple:
            matrix[:3, k + 3:k + 6] = sign * _ZEROS
            matrix[3:, k + 3:k + 6] = sign * _EYE
        k += 6 if has_couple else 3
    solution = min_norm_lstsq(matrix, np.concatenate(wrench))  # the same bits on any CPU
    split, k = {}, 0
    for joint, has_couple in layout:
        force = solution[k:k + 3]
        couple = solution[k + 3:k + 6] if has_couple else np.zeros(3)
        k += 6 if has_couple else 3
        split[joint.name] = (force, couple)
    return split


def update_joint_reactions(bodies: dict, joints: dict, applied: dict, before: dict, h: float) -> None:
    """Set the reaction of every engaged joint from the step of length h that ended now.

    A joint's reaction is found from the body it is owned by: its bodies[0], or its
    bodies[1] when bodies[0] is fixed (DART does not move a fixed body, so its balance
    says nothing). `applied` is {body: (force, moment about the CM)} that the kick put
    on each body, `before` {body: (v, omega)} the velocities at the step's start."""
    for name, body in bodies.items():
        if body.fixed:
            continue
        touching = [j for j in joints.values() if j.engaged and body in (j.body0, j.body1)]
        owned = [j for j in touching if j.body0 is body or j.body0.fixed]
        if not owned:
            continue
        wrench = constraint_wrench(body, np.zeros(3), applied.get(name, (np.zeros(3), np.zeros(3))),
                                   before[name], h)
        split = split_among_joints(body, touching, wrench)
        for joint in owned:
            joint.reaction_force_world, joint.reaction_moment_world = split[joint.name]
