"""Structured tetrahedral meshes of a (mapped) box, for verification cases.

Each hexahedron of an nx × ny × nz grid is split into six tets along its main
diagonal (the Kuhn split, conforming between neighbours). Interior nodes can be
jittered for irregularity, and a mapping (x, y, z) -> (x', y', z') bends the box
into channels, ramps or wedges. Boundary faces are grouped by box side:
"xmin", "xmax", "ymin", "ymax", "zmin", "zmax".
"""

from __future__ import annotations

from collections.abc import Callable
from itertools import permutations

import numpy as np

from .raw import Patch, RawMesh
from .topology import OUTWARD_FACES, face_keys

SIDES = ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")


def _kuhn_tets(nx: int, ny: int, nz: int) -> np.ndarray:
    def node(i, j, k):
        return (i * (ny + 1) + j) * (nz + 1) + k

    i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    i, j, k = i.ravel(), j.ravel(), k.ravel()
    tets = []
    for perm in permutations(range(3)):
        corner = np.zeros((3, i.size), np.int64)
        verts = [node(i, j, k)]
        for axis in perm:
            corner[axis] += 1
            verts.append(node(i + corner[0], j + corner[1], k + corner[2]))
        tet = np.stack(verts, axis=1)
        # Odd axis permutations give negative orientation in this node order.
        if _parity(perm) == 1:
            tet = tet[:, [1, 0, 2, 3]]
        tets.append(tet)
    return np.concatenate(tets)


def _parity(perm: tuple[int, ...]) -> int:
    inversions = sum(1 for a in range(3) for b in range(a + 1, 3) if perm[a] > perm[b])
    return inversions % 2


def box_mesh(
    shape: tuple[int, int, int],
    lengths: tuple[float, float, float] = (1.0, 1.0, 1.0),
    patches: dict[str, Patch] | None = None,
    jitter: float = 0.0,
    mapping: Callable[[np.ndarray], np.ndarray] | None = None,
    seed: int = 0,
) -> RawMesh:
    """A tet mesh of [0, Lx] × [0, Ly] × [0, Lz] (then mapped), patches named by side.

    patches: side name -> Patch; sides not given become symmetry patches named by side.
    jitter: interior nodes move by up to jitter × cell size in each direction (keep it
    <= 0.2: larger values can invert tets, which preprocessing rejects).
    mapping must preserve orientation.
    """
    nx, ny, nz = shape
    axes = [np.linspace(0.0, L, n + 1) for L, n in zip(lengths, shape, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    counts = [np.arange(n + 1) for n in shape]
    logical = np.stack(np.meshgrid(*counts, indexing="ij"), axis=-1).reshape(-1, 3)
    if jitter > 0.0:
        rng = np.random.default_rng(seed)
        h = np.array(lengths) / np.array(shape)
        interior = np.all((logical > 0) & (logical < np.array(shape)), axis=1)
        grid[interior] += jitter * h * rng.uniform(-1.0, 1.0, (int(interior.sum()), 3))
    nodes = mapping(grid) if mapping is not None else grid
    tets = _kuhn_tets(nx, ny, nz)
    faces = tets[:, OUTWARD_FACES].reshape(-1, 3)
    keys = face_keys(faces, nodes.shape[0])
    _, index, counts = np.unique(keys, return_index=True, return_counts=True)
    boundary = faces[index[counts == 1]]
    patches = dict(patches or {})
    patch_list = [patches.get(side, Patch(side, "symmetry")) for side in SIDES]
    lg = logical[boundary]  # (F, 3 nodes, 3 axes)
    side_index = np.full(len(boundary), -1, np.int32)
    for axis in range(3):
        for end, value in enumerate((0, shape[axis])):
            on = np.all(lg[:, :, axis] == value, axis=1)
            side_index[on & (side_index < 0)] = 2 * axis + end
    return RawMesh(nodes=nodes, tets=tets, boundary_faces=boundary, boundary_patch=side_index,
                   patches=patch_list)


def carve(raw: RawMesh, remove: np.ndarray, patch: Patch) -> RawMesh:
    """The mesh without the tets flagged in `remove`; the new inner boundary is `patch`.

    Faces on the old boundary keep their patches; faces newly exposed (the surface of
    the removed region) form the added patch, e.g. a wall around a body-shaped hole.
    """
    tets = raw.tets[~remove]
    faces = tets[:, OUTWARD_FACES].reshape(-1, 3)
    keys = face_keys(faces, raw.nodes.shape[0])
    _, index, counts = np.unique(keys, return_index=True, return_counts=True)
    boundary = faces[index[counts == 1]]
    old_keys = face_keys(raw.boundary_faces, raw.nodes.shape[0])
    order = np.argsort(old_keys)
    new_keys = face_keys(boundary, raw.nodes.shape[0])
    pos = np.minimum(np.searchsorted(old_keys[order], new_keys), len(order) - 1)
    on_old = old_keys[order][pos] == new_keys
    patch_id = np.where(on_old, raw.boundary_patch[order][pos], len(raw.patches)).astype(np.int32)
    used = np.unique(tets)
    renumber = np.full(raw.nodes.shape[0], -1, np.int64)
    renumber[used] = np.arange(used.size)
    return RawMesh(nodes=raw.nodes[used], tets=renumber[tets], boundary_faces=renumber[boundary],
                   boundary_patch=patch_id, patches=[*raw.patches, patch],
                   symmetry_planes=raw.symmetry_planes, cut_planes=raw.cut_planes, images=raw.images)
