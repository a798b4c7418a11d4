"""The FVMesh geometry at moved node positions (same cells, faces and patches).

Each face is given as three node indices ordered so that 0.5 (b - a) x (c - a) is
A n with n the FVMesh face normal (owner -> neighbour, out of the fluid at the
boundary). That order is found once, on the mesh as built, and stays valid while
no cell inverts; then area vectors, swept volumes and normals at any node positions
have the orientation the solver expects.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numba import njit, prange

from ..preprocess import _TET_FACES, FVMesh


def oriented_face_nodes(mesh: FVMesh) -> np.ndarray:
    """(F, 3) node indices per face, ordered along the FVMesh normal."""
    owner = mesh.face_owner
    slot = np.argmax(mesh.cell_faces[owner] == np.arange(mesh.n_faces)[:, None], axis=1)
    tri = mesh.tets[owner[:, None], _TET_FACES[slot]]
    p = mesh.nodes[tri]
    area_vec = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    flip = np.einsum("fx,fx->f", area_vec, mesh.face_normal) < 0.0
    tri[flip] = tri[flip][:, [0, 2, 1]]
    return np.ascontiguousarray(tri)


@njit(cache=True, parallel=True)
def face_area_vectors(nodes, face_nodes):
    """A n per face (F, 3), m², from the ordered nodes: 0.5 (b - a) x (c - a)."""
    out = np.empty((face_nodes.shape[0], 3))
    for f in prange(face_nodes.shape[0]):
        a, b, c = nodes[face_nodes[f, 0]], nodes[face_nodes[f, 1]], nodes[face_nodes[f, 2]]
        u, v = b - a, c - a
        out[f, 0] = 0.5 * (u[1] * v[2] - u[2] * v[1])
        out[f, 1] = 0.5 * (u[2] * v[0] - u[0] * v[2])
        out[f, 2] = 0.5 * (u[0] * v[1] - u[1] * v[0])
    return out


def moved_fv_mesh(mesh: FVMesh, nodes: np.ndarray, face_nodes: np.ndarray) -> FVMesh:
    """A copy of `mesh` whose geometry (volumes, centroids, normals, areas) is at `nodes`."""
    from ..mesh.quality import tet_volumes

    nodes = np.ascontiguousarray(nodes, dtype=np.float64)
    area_vec = face_area_vectors(nodes, face_nodes)
    area = np.linalg.norm(area_vec, axis=1)
    return dataclasses.replace(
        mesh, nodes=nodes, cell_volume=tet_volumes(nodes, mesh.tets),
        cell_centroid=nodes[mesh.tets].mean(axis=1), face_normal=area_vec / area[:, None],
        face_area=area, face_centroid=nodes[face_nodes].mean(axis=1))
