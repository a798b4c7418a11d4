"""Vertex stencils and weighted least squares: the pieces the solver's gradients
(gradients/stencil.py) and the remesh reconstruction (remesh/stencil.py) share.

For cell c with stencil points x_k, d_k = x_k - x_c and weights w_k = 1/|d_k|^2,
    grad u_c = A^{-1} sum_k w_k d_k (u_k - u_c),   A = sum_k w_k d_k d_k^T.
The weights make A dimensionless and O(1) whatever the cell size, so its inverse by
the adjugate over the determinant is accurate. The kernels here are scalar
(`inline="always"`, no arrays made), so the callers' parallel loops stay
allocation-free.

The vertex stencil of cell c is every cell sharing a node with c, built from the
cells around each node (`node_cells`); `vertex_stencil` lists each such cell once.
"""

from __future__ import annotations

import numpy as np
from numba import njit


def node_cells(tets: np.ndarray, n_nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """CSR (offsets (N+1,), cells) of the cells around each node."""
    flat = tets.ravel()
    order = np.argsort(flat, kind="stable")
    offsets = np.zeros(n_nodes + 1, np.int64)
    np.cumsum(np.bincount(flat, minlength=n_nodes), out=offsets[1:])
    return offsets, (order // 4).astype(np.int64)


def vertex_stencil(tets: np.ndarray, n_nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """CSR (offsets (M+1,), cells) of the distinct cells sharing a node with each cell,
    itself excluded."""
    node_offsets, cells_of_node = node_cells(tets, n_nodes)
    return _distinct_vertex_neighbours(tets, node_offsets, cells_of_node)


@njit(cache=True)
def _distinct_vertex_neighbours(tets, node_offsets, cells_of_node):
    """vertex_stencil in one pass (the sum of the node degrees bounds each cell's count)."""
    m = tets.shape[0]
    bound = 0
    for c in range(m):
        for k in range(4):
            bound += node_offsets[tets[c, k] + 1] - node_offsets[tets[c, k]]
    cells = np.empty(bound, np.int64)
    offsets = np.zeros(m + 1, np.int64)
    seen = np.full(m, -1, np.int64)
    n = 0
    for c in range(m):
        seen[c] = c
        for k in range(4):
            node = tets[c, k]
            for s in range(node_offsets[node], node_offsets[node + 1]):
                j = cells_of_node[s]
                if seen[j] != c:
                    seen[j] = c
                    cells[n] = j
                    n += 1
        offsets[c + 1] = n
    return offsets, cells[:n].copy()


@njit(cache=True, inline="always")
def lsq_weight(d0, d1, d2):
    """w = 1/|d|^2 of the offset d = x_k - x_c."""
    return 1.0 / (d0 * d0 + d1 * d1 + d2 * d2)


@njit(cache=True, inline="always")
def adjugate3(a00, a01, a02, a10, a11, a12, a20, a21, a22):
    """(adj(A) row by row, det A) of a 3x3 matrix: A^{-1} = adj(A) / det A.

    All nine entries are taken, so a normal matrix accumulated in full (A[x, y] and
    A[y, x] rounded apart) and one accumulated as its upper triangle both fit."""
    c00 = a11 * a22 - a12 * a21
    c01 = a02 * a21 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    c10 = a12 * a20 - a10 * a22
    c11 = a00 * a22 - a02 * a20
    c12 = a02 * a10 - a00 * a12
    c20 = a10 * a21 - a11 * a20
    c21 = a01 * a20 - a00 * a21
    c22 = a00 * a11 - a01 * a10
    det = a00 * c00 + a01 * c10 + a02 * c20
    return c00, c01, c02, c10, c11, c12, c20, c21, c22, det
