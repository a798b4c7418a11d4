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

from ..mesh.finite_volume import FVMesh
from ..mesh.quality import tet_volumes
from ..mesh.topology import OUTWARD_FACES


def oriented_face_nodes(mesh: FVMesh) -> np.ndarray:
    """(F, 3) node indices per face, ordered along the FVMesh normal."""
    owner = mesh.face_owner
    slot = np.argmax(mesh.cell_faces[owner] == np.arange(mesh.n_faces)[:, None], axis=1)
    tri = mesh.tets[owner[:, None], OUTWARD_FACES[slot]]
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
        i, j, k = face_nodes[f, 0], face_nodes[f, 1], face_nodes[f, 2]
        u0, u1, u2 = nodes[j, 0] - nodes[i, 0], nodes[j, 1] - nodes[i, 1], nodes[j, 2] - nodes[i, 2]
        v0, v1, v2 = nodes[k, 0] - nodes[i, 0], nodes[k, 1] - nodes[i, 1], nodes[k, 2] - nodes[i, 2]
        out[f, 0] = 0.5 * (u1 * v2 - u2 * v1)
        out[f, 1] = 0.5 * (u2 * v0 - u0 * v2)
        out[f, 2] = 0.5 * (u0 * v1 - u1 * v0)
    return out


@njit(cache=True, parallel=True)
def mean_points(nodes, elements):
    """Mean of each element's nodes (E, 3): tet or face centroids."""
    out = np.zeros((elements.shape[0], 3))
    inv = 1.0 / elements.shape[1]
    for e in prange(elements.shape[0]):
        for k in range(elements.shape[1]):
            for x in range(3):
                out[e, x] += nodes[elements[e, k], x] * inv
    return out


def moved_fv_mesh(mesh: FVMesh, nodes: np.ndarray, face_nodes: np.ndarray) -> FVMesh:
    """A copy of `mesh` whose geometry (volumes, centroids, normals, areas) is at `nodes`."""
    nodes = np.ascontiguousarray(nodes, dtype=np.float64)
    area_vec = face_area_vectors(nodes, face_nodes)
    area = np.sqrt(np.einsum("fx,fx->f", area_vec, area_vec))
    return dataclasses.replace(
        mesh, nodes=nodes, cell_volume=tet_volumes(nodes, mesh.tets),
        cell_centroid=mean_points(nodes, mesh.tets), face_normal=area_vec / area[:, None],
        face_area=area, face_centroid=mean_points(nodes, face_nodes))
