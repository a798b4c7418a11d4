"""Aerodynamic loads: wall pressure integrated into force and moment per body.

Wall pressure is the solver's own: the normal momentum flux of the wall's Riemann
problem, p_f = F_mom,f · n_f / A_f, so loads are consistent with the discrete momentum
balance. With n_f out of the fluid (into the body) and gauge pressure p_f - p_ref,
  F = sum_f (p_f - p_ref) A_f n_f,   M = sum_f (x_f - x_cm) × (p_f - p_ref) A_f n_f,
world frame. A closed body in uniform pressure gets zero either way; the gauge form
avoids cancellation and makes an open cut on a symmetry plane contribute nothing.
On a half (or quarter) domain a body cut by a symmetry plane gets its mirrored faces
added: a mirror S about the plane maps x -> S x and dF -> S dF, so the whole body's
load follows from the face sums. Only the planes that cut the body count
(mesh.cut_planes): a body wholly on one side of a plane is meshed whole. A body the
domain leaves out (mesh.images) is the mirror image of a meshed one: its faces are
that body's whole faces, mirrored (replaced, not added), and its moment is taken about
its own CM.
"""

from __future__ import annotations

import numpy as np

from ..errors import CfdInputError
from ..mesh.finite_volume import WALL, FVMesh

_AXES = {"x": 0, "y": 1, "z": 2}


def wall_pressure(mesh: FVMesh, face_flux: np.ndarray) -> np.ndarray:
    """Pressure on every face (Pa), from the momentum flux; meaningful on wall faces."""
    return np.einsum("fx,fx->f", face_flux[:, 1:4], mesh.face_normal) / mesh.face_area


def _flip(plane: str) -> np.ndarray:
    if plane not in _AXES:
        raise CfdInputError(f"symmetry plane {plane!r} is unknown; use 'x', 'y' or 'z'")
    flip = np.ones(3)
    flip[_AXES[plane]] = -1.0
    return flip


def _mirrored(points: np.ndarray, forces: np.ndarray, parts: np.ndarray, planes: tuple[str, ...]):
    """The faces and their mirror images about each plane (a half cut by it is restored);
    a mirrored face keeps its part."""
    for plane in planes:
        flip = _flip(plane)
        points = np.vstack([points, points * flip])
        forces = np.vstack([forces, forces * flip])
        parts = np.concatenate([parts, parts])
    return points, forces, parts


def whole_body_faces(mesh: FVMesh, pressure: np.ndarray, p_ref: float, body: str):
    """(x, dF, part): face centroids (m), gauge pressure forces (N) and the part index of
    each face (into mesh.part_names, -1 where the mesh has none) of the whole body, world."""
    image = mesh.images.get(body)
    meshed = image.meshed if image is not None else body
    faces = _body_wall_faces(mesh, meshed)
    dF = ((pressure[faces] - p_ref) * mesh.face_area[faces])[:, None] * mesh.face_normal[faces]
    part = mesh.face_part[faces] if mesh.face_part is not None else np.full(len(faces), -1)
    planes = mesh.cut_planes.get(meshed, mesh.symmetry_planes)
    x, dF, part = _mirrored(mesh.face_centroid[faces], dF, part, planes)
    for plane in image.planes if image is not None else ():
        x, dF = x * _flip(plane), dF * _flip(plane)
    return x, dF, part


def loaded_bodies(mesh: FVMesh) -> set[str]:
    """The bodies whose loads the mesh gives: those with walls and their mirror images."""
    return {p.body for p in mesh.patches if p.kind == "wall"} | set(mesh.images)


def integrate_loads(mesh: FVMesh, pressure: np.ndarray, p_ref: float,
                    moment_points_world: dict[str, np.ndarray], parts: bool = True) -> dict[str, dict]:
    """{body: {"force": [N], "moment": [N m], "parts": {part: {"force", "moment"}}}} of
    the whole body (mirrors included), world frame.

    pressure: (F,) Pa per face (only wall faces are read); moment_points_world: body ->
    the point the moment is taken about (its CM), m, world; a body may be a wall's or a
    mirror image's (loaded_bodies). "parts" splits the same faces by the mesh's wall
    parts (mesh/parts.py: nose, afterbody, base, ...; empty where the mesh has none),
    each part's moment about the same point; the parts sum to the totals to round-off.
    parts=False leaves "parts" empty (the steady solve's loads stop samples the totals often).
    """
    loads = {}
    for body, point in moment_points_world.items():
        x, dF, part = whole_body_faces(mesh, pressure, p_ref, body)
        dM = np.cross(x - np.asarray(point, float), dF)
        split = {mesh.part_names[k]: {"force": dF[part == k].sum(axis=0).tolist(),
                                      "moment": dM[part == k].sum(axis=0).tolist()}
                 for k in np.unique(part[part >= 0])} if parts else {}
        loads[body] = {"force": dF.sum(axis=0).tolist(), "moment": dM.sum(axis=0).tolist(),
                       "parts": split}
    return loads


def _body_wall_faces(mesh: FVMesh, body: str) -> np.ndarray:
    ids = [i for i, p in enumerate(mesh.patches) if p.kind == "wall" and p.body == body]
    if not ids:
        walls = sorted({p.body for p in mesh.patches if p.kind == "wall"})
        raise CfdInputError(f"body {body!r} has no wall patch in the mesh; walls belong to {walls}")
    return np.nonzero(np.isin(mesh.face_patch, ids) & (mesh.face_kind == WALL))[0]
