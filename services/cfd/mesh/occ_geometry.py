"""gmsh OpenCASCADE geometry: body solids at their poses, cut from the far-field box.

A body of revolution is the revolution through 2 pi of its closed meridian polygon
(nose -> profile -> base rim -> axis), so its faces are exactly the cones and
cylinders of the piecewise-linear profile, with a flat base. It is built in the body
frame and moved rigidly (x_world = p + R x_body, rotation about the CM) before the
boolean cut. Imported bodies, coordinates in world at t = 0 times `shape.scale`:
STEP through OCC `importShapes`; STL (read by `stl.py`) rebuilt as an OCC solid with
one planar face per triangle sharing points and edges, so it stays exactly the
STL's polyhedron. That costs OCC work per triangle: fine for a few thousand
triangles, slow beyond ~20k (decimate such a file first, or convert it to STEP).
"""

from __future__ import annotations

import contextlib

import gmsh
import numpy as np

from .bodies import PlacedBody
from .errors import MeshInputError
from .farfield import FarField
from .raw import SYMMETRY_AXES
from .stl import read_stl

occ = gmsh.model.occ


@contextlib.contextmanager
def gmsh_model(name: str, options: dict[str, float]):
    """A fresh gmsh model with `options` set; gmsh is initialised and finalised here
    unless the caller runs it, whose current model and option values are then restored."""
    owner = not gmsh.isInitialized()
    if owner:
        gmsh.initialize(readConfigFiles=False)
    callers_model = None if owner else gmsh.model.getCurrent()
    callers_options = {} if owner else {k: gmsh.option.getNumber(k) for k in options}
    for key, value in options.items():
        gmsh.option.setNumber(key, value)
    gmsh.model.add(name)
    try:
        yield
    finally:
        gmsh.model.mesh.removeSizeCallback()
        gmsh.model.remove()
        if owner:
            gmsh.finalize()
        else:
            for key, value in callers_options.items():
                gmsh.option.setNumber(key, value)
            if callers_model:
                gmsh.model.setCurrent(callers_model)


def body_solid(body: PlacedBody) -> int:
    """Volume tag of one body's solid, placed at its current pose."""
    tag = _revolution_solid(body) if body.revolution is not None else _imported_solid(body)
    _move_rigidly(tag, body)
    return tag


def _move_rigidly(tag: int, body: PlacedBody) -> None:
    """Body frame -> world: rotate about the CM (body origin), then translate.

    Rotation and translation keep the exact OCC surfaces (cones stay cones);
    `affineTransform` would go through a general transform that approximates them.
    """
    axis, angle = rotation_axis_angle(body.rotation)
    if angle > 0.0:
        occ.rotate([(3, tag)], 0.0, 0.0, 0.0, *axis, angle)
    occ.translate([(3, tag)], *body.position_world)


def rotation_axis_angle(rotation: np.ndarray) -> tuple[np.ndarray, float]:
    """Unit axis and angle (rad) of a rotation matrix (angle 0 -> axis x)."""
    angle = float(np.arccos(np.clip((np.trace(rotation) - 1.0) / 2.0, -1.0, 1.0)))
    if angle < 1e-15:
        return np.array([1.0, 0.0, 0.0]), 0.0
    if np.pi - angle < 1e-6:
        # Near 180 deg the skew part vanishes: axis from the symmetric part, R = 2 a a^T - I.
        column = np.argmax(np.diag(rotation))
        axis = (rotation[:, column] + np.eye(3)[column]) / 2.0
        return axis / np.linalg.norm(axis), angle
    skew = np.array([rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0],
                     rotation[1, 0] - rotation[0, 1]])
    return skew / np.linalg.norm(skew), angle


def _revolution_solid(body: PlacedBody) -> int:
    shape = body.revolution
    outline = shape.meridian_polyline()
    radial = _perpendicular(shape.axis_body)
    corners = shape.nose_body + outline[:, :1] * shape.axis_body + outline[:, 1:] * radial
    corners = _drop_repeats(corners)
    points = [occ.addPoint(*c) for c in corners]
    lines = [occ.addLine(points[i], points[(i + 1) % len(points)]) for i in range(len(points))]
    face = occ.addPlaneSurface([occ.addCurveLoop(lines)])
    made = occ.revolve([(2, face)], *shape.nose_body, *shape.axis_body, 2.0 * np.pi)
    occ.remove([(2, face)], recursive=True)
    volumes = [tag for dim, tag in made if dim == 3]
    if len(volumes) != 1:
        raise MeshInputError(f"body {body.name!r}: revolving its profile gave {len(volumes)} "
                             "solids, expected 1")
    return volumes[0]


def _imported_solid(body: PlacedBody) -> int:
    if body.kind == "stl":
        volumes = [(3, _stl_solid(body))]
    else:
        made = occ.importShapes(str(body.file), highestDimOnly=True)
        volumes = [(dim, tag) for dim, tag in made if dim == 3]
    if len(volumes) == 0:
        raise MeshInputError(f"bodies.{body.name}.shape.file = {str(body.file)!r} holds no solid")
    if len(volumes) > 1:
        volumes, _ = occ.fuse(volumes[:1], volumes[1:])
    if body.scale != 1.0:
        occ.dilate(volumes, 0.0, 0.0, 0.0, body.scale, body.scale, body.scale)
    # The file is in world at t = 0: body frame = R0^T (x - cm).
    occ.translate(volumes, *(-body.cm_reference_world))
    axis, angle = rotation_axis_angle(body.rotation_reference.T)
    if angle > 0.0:
        occ.rotate(volumes, 0.0, 0.0, 0.0, *axis, angle)
    return volumes[0][1]


def _stl_solid(body: PlacedBody) -> int:
    """An OCC solid bounded by the STL's triangles (shared points and edges)."""
    vertices, triangles = read_stl(body.file)
    points = [occ.addPoint(*v) for v in vertices]
    edges: dict[tuple[int, int], int] = {}
    faces = []
    for triangle in triangles:
        loop = []
        for a, b in ((triangle[0], triangle[1]), (triangle[1], triangle[2]),
                     (triangle[2], triangle[0])):
            key = (min(a, b), max(a, b))
            if key not in edges:
                edges[key] = occ.addLine(points[key[0]], points[key[1]])
            loop.append(edges[key])
        faces.append(occ.addPlaneSurface([occ.addCurveLoop(loop)]))
    return occ.addVolume([occ.addSurfaceLoop(faces)])


def imported_reference_bounds(body: PlacedBody) -> np.ndarray:
    """(2, 3) world bounds at t = 0 of an imported body (the file's own frame, scaled)."""
    if body.kind == "stl":
        vertices = read_stl(body.file)[0] * body.scale
        return np.vstack([vertices.min(axis=0), vertices.max(axis=0)])
    made = [(d, t) for d, t in occ.importShapes(str(body.file), highestDimOnly=True) if d == 3]
    if not made:
        raise MeshInputError(f"bodies.{body.name}.shape.file = {str(body.file)!r} holds no solid")
    occ.synchronize()
    boxes = np.array([occ.getBoundingBox(d, t) for d, t in made]).reshape(-1, 2, 3)
    occ.remove(made, recursive=True)
    return np.vstack([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)]) * body.scale


def fluid_volume(box: FarField, solids: list[int]) -> int:
    """The far-field box minus every body solid: the fluid's volume tag."""
    size = box.upper - box.lower
    domain = occ.addBox(*box.lower, *size)
    if not solids:
        occ.synchronize()
        return domain
    made, _ = occ.cut([(3, domain)], [(3, tag) for tag in solids])
    occ.synchronize()
    volumes = [tag for dim, tag in made if dim == 3]
    if len(volumes) != 1:
        raise MeshInputError(f"the fluid domain split into {len(volumes)} pieces: a body "
                             "encloses fluid or touches another")
    return volumes[0]


def boundary_surface_kinds(fluid: int, box: FarField, symmetry: tuple[str, ...],
                           tolerance: float) -> dict[int, str]:
    """{surface tag: "farfield" | "symmetry_<axis>" | "wall"} for the fluid's boundary."""
    kinds = {}
    planes = [(axis, box.lower[axis], "lower") for axis in range(3)] + \
        [(axis, box.upper[axis], "upper") for axis in range(3)]
    for _, tag in gmsh.model.getBoundary([(3, fluid)], oriented=False):
        bounds = np.array(gmsh.model.getBoundingBox(2, tag)).reshape(2, 3)
        kinds[tag] = "wall"
        for axis, value, side in planes:
            if np.all(np.abs(bounds[:, axis] - value) < tolerance):
                is_symmetry = side == "lower" and any(SYMMETRY_AXES[p] == axis for p in symmetry)
                kinds[tag] = f"symmetry_{'xyz'[axis]}" if is_symmetry else "farfield"
    return kinds


def _perpendicular(axis: np.ndarray) -> np.ndarray:
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    radial = np.cross(axis, helper)
    return radial / np.linalg.norm(radial)


def _drop_repeats(points: np.ndarray) -> np.ndarray:
    """Remove consecutive duplicate corners (a zero-length segment repeats a point)."""
    keep = [points[0]]
    for point in points[1:]:
        if np.linalg.norm(point - keep[-1]) > 1e-12:
            keep.append(point)
    if len(keep) > 1 and np.linalg.norm(keep[0] - keep[-1]) <= 1e-12:
        keep.pop()
    return np.array(keep)
