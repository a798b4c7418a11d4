"""Aerodynamic loads: wall pressure integrated into force and moment per body.

Wall pressure is the solver's own: the normal momentum flux of the wall's Riemann
problem, p_f = F_mom,f · n_f / A_f, so loads are consistent with the discrete momentum
balance. With n_f out of the fluid (into the body) and gauge pressure p_f - p_ref,
  F = sum_f (p_f - p_ref) A_f n_f,   M = sum_f (x_f - x_cm) × (p_f - p_ref) A_f n_f,
world frame. A closed body in uniform pressure gets zero either way; the gauge form
avoids cancellation and makes an open cut on a symmetry plane contribute nothing.
On a half (or quarter) domain the mirrored faces are added: a mirror S about the plane
maps x -> S x and dF -> S dF, so the whole body's load follows from the face sums.
"""

from __future__ import annotations

import numpy as np

from ..errors import CfdInputError
from ..mesh.finite_volume import WALL, FVMesh

_AXES = {"x": 0, "y": 1, "z": 2}


def wall_pressure(mesh: FVMesh, face_flux: np.ndarray) -> np.ndarray:
    """Pressure on every face (Pa), from the momentum flux; meaningful on wall faces."""
    return np.einsum("fx,fx->f", face_flux[:, 1:4], mesh.face_normal) / mesh.face_area


def _mirrored(points: np.ndarray, forces: np.ndarray, planes: tuple[str, ...]):
    for plane in planes:
        if plane not in _AXES:
            raise CfdInputError(f"symmetry plane {plane!r} is unknown; use 'x', 'y' or 'z'")
        flip = np.ones(3)
        flip[_AXES[plane]] = -1.0
        points = np.vstack([points, points * flip])
        forces = np.vstack([forces, forces * flip])
    return points, forces


def integrate_loads(mesh: FVMesh, pressure: np.ndarray, p_ref: float,
                    moment_points_world: dict[str, np.ndarray]) -> dict[str, dict[str, list[float]]]:
    """{body: {"force": [N], "moment": [N m]}} of the whole body (mirrors included).

    pressure: (F,) Pa per face (only wall faces are read); moment_points_world: body ->
    the point the moment is taken about (its CM), m, world.
    """
    loads = {}
    for body, point in moment_points_world.items():
        faces = _body_wall_faces(mesh, body)
        dF = ((pressure[faces] - p_ref) * mesh.face_area[faces])[:, None] * mesh.face_normal[faces]
        x, dF = _mirrored(mesh.face_centroid[faces], dF, mesh.symmetry_planes)
        force = dF.sum(axis=0)
        moment = np.cross(x - np.asarray(point, float), dF).sum(axis=0)
        loads[body] = {"force": force.tolist(), "moment": moment.tolist()}
    return loads


def _body_wall_faces(mesh: FVMesh, body: str) -> np.ndarray:
    ids = [i for i, p in enumerate(mesh.patches) if p.kind == "wall" and p.body == body]
    if not ids:
        walls = sorted({p.body for p in mesh.patches if p.kind == "wall"})
        raise CfdInputError(f"body {body!r} has no wall patch in the mesh; walls belong to {walls}")
    return np.nonzero(np.isin(mesh.face_patch, ids) & (mesh.face_kind == WALL))[0]
