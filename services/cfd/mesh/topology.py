"""Orientation from node coordinates, not from gmsh's conventions.

A tetrahedron (a, b, c, d) is positively oriented when
    V = (b - a) . ((c - a) x (d - a)) / 6 > 0,
i.e. the normal of (a, b, c) by the right-hand rule points toward d. Its four faces
with normals pointing out of the tetrahedron are then
    (b, c, d), (a, d, c), (a, b, d), (a, c, b).
A boundary triangle has exactly one fluid tetrahedron behind it, so taking that
tetrahedron's outward ordering of the face makes the triangle's normal point out of
the fluid.
"""

from __future__ import annotations

import numpy as np

from .errors import MeshInputError
from .quality import tet_volumes

OUTWARD_FACES = np.array([[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]])
MAX_NODES_FOR_KEYS = 2**21  # three node indices packed into one int64


def orient_tets(nodes: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """Tets with the last two nodes swapped wherever the signed volume is negative."""
    tets = tets.copy()
    negative = tet_volumes(nodes, tets) < 0.0
    tets[negative, 2], tets[negative, 3] = tets[negative, 3], tets[negative, 2].copy()
    return tets


def face_keys(faces: np.ndarray, n_nodes: int) -> np.ndarray:
    """One int64 per triangle, independent of the order of its nodes.

    The key of the sorted node triple (a, b, c) is (a n + b) n + c: equal keys are the
    same triangle, and keys sort as the triples do, so the keys of two face lists
    (tet faces, boundary triangles) can be matched by a sorted search."""
    if n_nodes >= MAX_NODES_FOR_KEYS:
        raise MeshInputError(f"mesh has {n_nodes} nodes; face keys support < {MAX_NODES_FOR_KEYS}")
    s = np.sort(faces, axis=1).astype(np.int64)
    return (s[:, 0] * n_nodes + s[:, 1]) * n_nodes + s[:, 2]


def orient_boundary(tets: np.ndarray, boundary: np.ndarray, n_nodes: int) -> np.ndarray:
    """Boundary triangles reordered so that their normals point out of the fluid.

    Also checks conformity: every tet face is shared by two tets or is exactly one
    boundary triangle, so the boundary is closed and matches the volume mesh.
    """
    tet_faces = tets[:, OUTWARD_FACES].reshape(-1, 3)
    keys = face_keys(tet_faces, n_nodes)
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]
    unique, counts = np.unique(sorted_keys, return_counts=True)
    if np.any(counts > 2):
        raise MeshInputError("non-manifold volume mesh: a face is shared by more than two tets")
    single = unique[counts == 1]
    boundary_keys = face_keys(boundary, n_nodes)
    if len(single) != len(boundary_keys) or not np.array_equal(np.sort(boundary_keys), single):
        raise MeshInputError(f"boundary triangles ({len(boundary_keys)}) do not match the "
                             f"volume mesh's unshared faces ({len(single)})")
    position = np.searchsorted(sorted_keys, boundary_keys)
    return tet_faces[order[position]]
