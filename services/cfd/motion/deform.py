"""Mesh deformation by distance-weighted blending of the bodies' rigid motions.

Every node keeps its reference position x (the mesh as generated, bodies at their
reference poses) and moves to
    x' = x + sum_b lambda_b(x) (T_b(x) - x),
T_b the rigid motion of body b (rigid.py). The weights are fixed per mesh:
    f_b = f(d_b),  f(d) = 1 for d <= r0,  1 - 3 s^2 + 2 s^3 with s = (d - r0)/(r1 - r0)
          for r0 < d < r1,  0 for d >= r1   (cubic: C1, f' = 0 at both ends),
    lambda_b = f_b * sigma_b,  sigma_b = (f_b / d_b) / (sum_c (f_c / d_c) + g / d_ff),
d_b the distance from the node to body b's wall nodes (scipy cKDTree), r0 the rigid
radius and r1 the outer radius; d_ff the distance to the far-field boundary (exact for
the axis-aligned box) and g = f(d_ff) with r0 = 0 and r1 = the far-field radius. sigma
shares the motion between what is close to the node: between two parallel walls
sigma_b = d_c / (d_b + d_c), a linear ramp across the gap; the far field takes part
as a body that never moves, so the motion ramps down to zero at it (the box is only
~2 m ahead of the core's nose); near one body only, sigma_b = 1, so within r0 of it
the node moves rigidly with it. sum_b lambda_b <= 1: no node moves further than its
bodies. The far-field radius defaults to min(r1, d_min - r0), d_min the smallest
body-to-far-field distance, so that no body's rigid zone reaches the far-field ramp.
Wall nodes take their body's motion exactly, far-field nodes stay put, and nodes on a
symmetry plane keep their coordinate normal to it (a rigid motion in the plane, such
as the planar separation of the standard case, leaves them there anyway; a wall node
on the plane that its body's motion would move off the plane is refused: the
symmetry would be broken, the case needs the full domain).

Why this method: it is cheap (a weighted sum of B rigid motions per node, no linear
solve, weights precomputed once per mesh), it is a closed form of the node positions
in terms of the poses (no drift from step to step, the same poses give the same
mesh), and it keeps the cells near each body rigid, which is what the paper's spring
smoothing aims at: the fine, high-aspect wall cells are not distorted, the stretching
is spread over the coarse cells between r0 and r1.
Limits: it knows distances, not the mesh, so it cannot guarantee valid cells. A large
sliding motion through a narrow gap (the boosters slide 4.5 m along the core past a
5 cm gap) or a rotation large compared with r1 / body length shears the cells between
the bodies, and then only a remesh helps (watch.py decides when). Blended rigid
motions are not rigid (the blend of two rotations shrinks slightly); the weights use
the reference distances, not the current ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ..errors import CfdInputError
from ..mesh.raw import RawMesh
from .rigid import RigidMotion

PLANE_TOLERANCE = 1e-9  # relative: a symmetry patch's nodes lie on a plane to this spread
# m: how far a body's motion may move its wall nodes off a symmetry plane (numerical
# noise of the dynamics, far below any cell size) before the half domain is refused.
SYMMETRY_TOLERANCE = 1e-6


@dataclass(frozen=True)
class BlendingRadii:
    """rigid_radius_m (r0): nodes this close to a body move rigidly with it.
    outer_radius_m (r1): nodes this far from every body stay put."""

    rigid_radius_m: float = 0.3
    outer_radius_m: float = 4.0

    def __post_init__(self):
        r0, r1 = self.rigid_radius_m, self.outer_radius_m
        if not (np.isfinite(r0) and np.isfinite(r1) and 0.0 <= r0 < r1):
            raise CfdInputError(f"mesh motion radii need 0 <= rigid_radius_m < outer_radius_m, "
                                f"got rigid_radius_m = {r0!r}, outer_radius_m = {r1!r}")


def falloff(distance: np.ndarray, radii: BlendingRadii) -> np.ndarray:
    """f(d): 1 inside r0, cubic (C1) down to 0 at r1, 0 beyond."""
    s = np.clip((distance - radii.rigid_radius_m) / (radii.outer_radius_m - radii.rigid_radius_m), 0.0, 1.0)
    return 1.0 - s * s * (3.0 - 2.0 * s)


def blending_weights(distance: np.ndarray, radii: BlendingRadii, farfield_distance: np.ndarray | None = None,
                     farfield_radius_m: float | None = None) -> np.ndarray:
    """lambda (N, B) from the node-to-body distances (N, B), see the module docstring."""
    f = falloff(distance, radii)
    tiny = 1e-12 * max(radii.outer_radius_m, 1.0)
    share = f / np.maximum(distance, tiny)
    total = share.sum(axis=1, keepdims=True)
    if farfield_distance is not None and farfield_radius_m:
        g = falloff(farfield_distance, BlendingRadii(0.0, farfield_radius_m))
        total = total + (g / np.maximum(farfield_distance, tiny))[:, None]
    sigma = np.divide(share, total, out=np.zeros_like(share), where=total > 0.0)
    return f * sigma


def _patch_nodes(raw: RawMesh, predicate) -> np.ndarray:
    chosen = [i for i, p in enumerate(raw.patches) if predicate(p)]
    faces = raw.boundary_faces[np.isin(raw.boundary_patch, chosen)]
    return np.unique(faces)


def _symmetry_nodes(raw: RawMesh) -> list[tuple[int, np.ndarray]]:
    """(axis, node indices) of each symmetry patch; the axis is the one of zero spread."""
    out = []
    for i, patch in enumerate(raw.patches):
        if patch.kind != "symmetry":
            continue
        nodes = np.unique(raw.boundary_faces[raw.boundary_patch == i])
        if nodes.size == 0:
            continue
        spread = np.ptp(raw.nodes[nodes], axis=0)
        axis = int(np.argmin(spread))
        if spread[axis] > PLANE_TOLERANCE * max(1.0, float(np.abs(raw.nodes).max())):
            raise CfdInputError(f"symmetry patch {patch.name!r} is not planar "
                                f"(coordinate spreads {spread.tolist()} m)")
        out.append((axis, nodes))
    return out


def _farfield_distance(raw: RawMesh, farfield_nodes: np.ndarray) -> np.ndarray | None:
    """Distance (N,) m of every node to the far-field boundary; None without one.

    Far-field faces on a plane x_a = const (the box's faces) give the exact distance
    |x_a - const|; any other far-field face counts by its nodes (cKDTree).
    """
    if farfield_nodes.size == 0:
        return None
    x = raw.nodes
    chosen = [i for i, p in enumerate(raw.patches) if p.kind == "farfield"]
    faces = raw.boundary_faces[np.isin(raw.boundary_patch, chosen)]
    tol = PLANE_TOLERANCE * max(1.0, float(np.abs(x).max()))
    corners = x[faces]  # (F, 3 nodes, 3)
    planar = np.ptp(corners, axis=1) <= tol  # (F, 3 axes)
    distance = np.full(len(x), np.inf)
    for axis in range(3):
        for value in np.unique(np.round(corners[planar[:, axis], 0, axis] / tol) * tol):
            distance = np.minimum(distance, np.abs(x[:, axis] - value))
    other = faces[~planar.any(axis=1)]
    if other.size:
        distance = np.minimum(distance, cKDTree(x[np.unique(other)]).query(x, k=1)[0])
    return distance


class RigidBlendDeformation:
    """Node positions of one mesh for any body poses, by blended rigid motions.

    Built once per mesh (the cKDTree distances and weights); `node_positions` is then
    a few vectorised products per body.
    """

    def __init__(self, raw: RawMesh, radii: BlendingRadii | None = None,
                 farfield_radius_m: float | None = None):
        self.radii = radii or BlendingRadii()
        self.reference_nodes = np.ascontiguousarray(raw.nodes, dtype=np.float64)
        self.body_names = sorted({p.body for p in raw.patches if p.kind == "wall" and p.body})
        if not self.body_names:
            raise CfdInputError("mesh motion needs at least one wall patch with a body name")
        self.wall_nodes = {b: _patch_nodes(raw, lambda p, b=b: p.kind == "wall" and p.body == b)
                           for b in self.body_names}
        self.farfield_nodes = _patch_nodes(raw, lambda p: p.kind == "farfield")
        self.symmetry = _symmetry_nodes(raw)
        self.walls_on_planes = {(axis, name): np.intersect1d(nodes, self.wall_nodes[name])
                                for axis, nodes in self.symmetry for name in self.body_names}
        self.distance = self._distances()
        self.farfield_distance = _farfield_distance(raw, self.farfield_nodes)
        self.farfield_radius_m = self._farfield_radius(farfield_radius_m)
        self.weights = blending_weights(self.distance, self.radii, self.farfield_distance,
                                        self.farfield_radius_m)
        self._pin_boundaries()

    def _distances(self) -> np.ndarray:
        columns = []
        for name in self.body_names:
            tree = cKDTree(self.reference_nodes[self.wall_nodes[name]])
            columns.append(tree.query(self.reference_nodes, k=1)[0])
        return np.stack(columns, axis=1)

    def _farfield_radius(self, requested: float | None) -> float | None:
        if self.farfield_distance is None:
            return None
        gap = min(float(self.farfield_distance[n].min()) for n in self.wall_nodes.values())
        room = gap - self.radii.rigid_radius_m
        if room <= 0.0:
            raise CfdInputError(f"a body lies {gap:.3g} m from the far field, within the mesh motion "
                                f"rigid_radius_m = {self.radii.rigid_radius_m} m; reduce it")
        radius = min(self.radii.outer_radius_m, room) if requested is None else float(requested)
        if not 0.0 < radius <= room:
            raise CfdInputError(f"mesh motion farfield_radius_m = {requested!r} must be in (0, {room:.3g}] m "
                                f"(body-to-far-field distance minus the rigid radius)")
        return radius

    def _pin_boundaries(self) -> None:
        if self.farfield_nodes.size:
            self.weights[self.farfield_nodes] = 0.0
        for b, name in enumerate(self.body_names):
            nodes = self.wall_nodes[name]
            self.weights[nodes] = 0.0
            self.weights[nodes, b] = 1.0

    def node_positions(self, motions: dict[str, RigidMotion]) -> np.ndarray:
        """Current node positions (N, 3) m, world; bodies not in `motions` stay put."""
        unknown = set(motions) - set(self.body_names)
        if unknown:
            raise CfdInputError(f"mesh motion for unknown bodies {sorted(unknown)}; "
                                f"the mesh has walls of {self.body_names}")
        x = self.reference_nodes
        moved = x.copy()
        for b, name in enumerate(self.body_names):
            if name in motions:
                moved += self.weights[:, b, None] * motions[name].displacement(x)
        self._keep_symmetry(moved, motions)
        return moved

    def _keep_symmetry(self, moved: np.ndarray, motions: dict[str, RigidMotion]) -> None:
        """Symmetry nodes keep their plane coordinate; refuse bodies that leave the plane."""
        x = self.reference_nodes
        for axis, nodes in self.symmetry:
            for name, motion in motions.items():
                on_wall = self.walls_on_planes[(axis, name)]
                if on_wall.size == 0:
                    continue
                off = np.abs(motion.apply(x[on_wall])[:, axis] - x[on_wall, axis]).max()
                if off > SYMMETRY_TOLERANCE:
                    raise CfdInputError(f"body {name!r} moves {off:.3g} m off the symmetry plane "
                                        f"{'xyz'[axis]} = {x[on_wall[0], axis]:.6g} m; "
                                        f"this motion needs the full domain (cfd.symmetry = [])")
            moved[nodes, axis] = x[nodes, axis]
