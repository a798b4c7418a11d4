"""Read the meshed fluid volume out of gmsh into numpy arrays (0-based, compact)."""

from __future__ import annotations

import gmsh
import numpy as np

TET4, TRI3 = 4, 2  # gmsh element type codes


def mesh_arrays(fluid: int, surfaces: list[int]):
    """Nodes (N, 3), tets (M, 4), triangles (F, 3) and the index of each
    triangle's surface in `surfaces`, all node indices 0-based into `nodes`."""
    tags, coords, _ = gmsh.model.mesh.getNodes()
    coords = coords.reshape(-1, 3)
    _, tet_nodes = gmsh.model.mesh.getElementsByType(TET4, fluid)
    triangles, owner = [], []
    for i, surface in enumerate(surfaces):
        _, tri_nodes = gmsh.model.mesh.getElementsByType(TRI3, surface)
        triangles.append(tri_nodes.reshape(-1, 3))
        owner.append(np.full(len(triangles[-1]), i, dtype=np.int32))
    tet_tags = tet_nodes.reshape(-1, 4)
    # gmsh node tags -> compact 0-based indices over the nodes the tets use.
    used = np.unique(tet_tags)
    lookup = np.full(int(max(tags.max(), used.max())) + 1, -1, dtype=np.int64)
    lookup[used] = np.arange(len(used))
    position = np.full(len(lookup), -1, dtype=np.int64)
    position[tags.astype(np.int64)] = np.arange(len(tags))
    nodes = coords[position[used]]
    tri_tags = np.vstack(triangles) if triangles else np.zeros((0, 3), dtype=np.uint64)
    return (nodes, lookup[tet_tags.astype(np.int64)], lookup[tri_tags.astype(np.int64)],
            np.concatenate(owner) if owner else np.zeros(0, dtype=np.int32))
