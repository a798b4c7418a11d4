"""Mesh deformation by distance-weighted blending of the bodies' rigid motions.

Every node keeps its reference position x (the mesh as generated, bodies at their
reference poses) and moves to
    x' = x + sum_b lambda_b(x) (T_b(x) - x),
T_b the rigid motion of body b (rigid.py). The weights are fixed per mesh:
    f_b = f(d_b),  f(d) = 1 for d <= r0,  1 - 3 s^2 + 2 s^3 with s = (d - r0)/(r1 - r0)
          for r0 < d < r1,  0 for d >= r1   (cubic: C1, f' = 0 at both ends),
    lambda_b = f_b * sigma_b,  sigma_b = (f_b / d_b) / sum_c (f_c / d_c),
d_b the distance from the node to body b's wall nodes (scipy cKDTree), r0 the rigid
radius and r1 the outer radius. sigma shares the motion between bodies that are close
to the node: between two parallel walls sigma_b = d_c / (d_b + d_c), a linear ramp
across the gap; near one body only, sigma_b = 1, so within r0 of it the node moves
rigidly with it. sum_b lambda_b <= 1, so no node moves further than its bodies.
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

PLANE_TOLERANCE = 1e-9  # m: a symmetry patch's nodes lie on a plane to this spread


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


def blending_weights(distance: np.ndarray, radii: BlendingRadii) -> np.ndarray:
    """lambda (N, B) from the node-to-body distances (N, B), see the module docstring."""
    f = falloff(distance, radii)
    scale = max(radii.outer_radius_m, 1.0)
    share = f / np.maximum(distance, 1e-12 * scale)
    total = share.sum(axis=1, keepdims=True)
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


class RigidBlendDeformation:
    """Node positions of one mesh for any body poses, by blended rigid motions.

    Built once per mesh (the cKDTree distances and weights); `node_positions` is then
    a few vectorised products per body.
    """

    def __init__(self, raw: RawMesh, radii: BlendingRadii | None = None):
        self.radii = radii or BlendingRadii()
        self.reference_nodes = np.ascontiguousarray(raw.nodes, dtype=np.float64)
        self.body_names = sorted({p.body for p in raw.patches if p.kind == "wall" and p.body})
        if not self.body_names:
            raise CfdInputError("mesh motion needs at least one wall patch with a body name")
        self.wall_nodes = {b: _patch_nodes(raw, lambda p, b=b: p.kind == "wall" and p.body == b)
                           for b in self.body_names}
        self.farfield_nodes = _patch_nodes(raw, lambda p: p.kind == "farfield")
        self.symmetry = _symmetry_nodes(raw)
        self.distance = self._distances()
        self.weights = blending_weights(self.distance, self.radii)
        self._pin_boundaries()

    def _distances(self) -> np.ndarray:
        columns = []
        for name in self.body_names:
            tree = cKDTree(self.reference_nodes[self.wall_nodes[name]])
            columns.append(tree.query(self.reference_nodes, k=1)[0])
        return np.stack(columns, axis=1)

    def _pin_boundaries(self) -> None:
        if self.farfield_nodes.size:
            reach = self.distance[self.farfield_nodes].min(axis=0)
            for name, r in zip(self.body_names, reach, strict=True):
                if r < self.radii.outer_radius_m:
                    raise CfdInputError(
                        f"mesh motion outer_radius_m = {self.radii.outer_radius_m} m reaches the far "
                        f"field ({r:.3g} m from body {name!r}); reduce it or enlarge the far field")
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
        x = self.reference_nodes
        scale = max(1.0, float(np.abs(x).max()))
        for axis, nodes in self.symmetry:
            for name, motion in motions.items():
                on_wall = np.intersect1d(nodes, self.wall_nodes[name], assume_unique=True)
                if on_wall.size == 0:
                    continue
                off = np.abs(motion.apply(x[on_wall])[:, axis] - x[on_wall, axis]).max()
                if off > 1e-9 * scale:
                    raise CfdInputError(f"body {name!r} moves {off:.3g} m off the symmetry plane "
                                        f"{'xyz'[axis]} = {x[on_wall[0], axis]:.6g} m; "
                                        f"this motion needs the full domain (cfd.symmetry = [])")
            moved[nodes, axis] = x[nodes, axis]
