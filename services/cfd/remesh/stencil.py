"""Vertex-neighbour stencils, least-squares gradients and Barth-Jespersen limiting on the old mesh.

The stencil of cell c is every cell sharing a node with it (a cell sharing m nodes is
counted m times, which only weights it more). Weighted least squares with w = 1/|d|^2,
    grad u_c = A^{-1} sum_j w_j d_j (u_j - u_c),  A = sum_j w_j d_j d_j^T,  d_j = x_j - x_c,
is exact for linear u in every cell, at the boundary too (unlike the four face
neighbours, which at a boundary cell are too few without ghost states).
The limiter (Barth & Jespersen 1989) makes the reconstruction u_c + phi grad u_c . (x - x_c)
stay within [min, max] of u over the stencil at the cell's four vertices, hence (being
linear) everywhere inside the cell.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange


def node_cells(tets: np.ndarray, n_nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """CSR (offsets (N+1,), cells) of the cells around each node."""
    flat = tets.ravel()
    order = np.argsort(flat, kind="stable")
    offsets = np.zeros(n_nodes + 1, np.int64)
    np.cumsum(np.bincount(flat, minlength=n_nodes), out=offsets[1:])
    return offsets, (order // 4).astype(np.int64)


@njit(cache=True, parallel=True)
def vertex_lsq_gradients(U, xc, tets, offsets, cells):
    """grad (M, nv, 3) of every variable by vertex-stencil weighted least squares."""
    m, nv = U.shape
    grad = np.zeros((m, nv, 3))
    for c in prange(m):
        a = np.zeros((3, 3))
        b = np.zeros((nv, 3))
        for k in range(4):
            node = tets[c, k]
            for s in range(offsets[node], offsets[node + 1]):
                j = cells[s]
                if j == c:
                    continue
                d0, d1, d2 = xc[j, 0] - xc[c, 0], xc[j, 1] - xc[c, 1], xc[j, 2] - xc[c, 2]
                w = 1.0 / (d0 * d0 + d1 * d1 + d2 * d2)
                d = (d0, d1, d2)
                for x in range(3):
                    for y in range(3):
                        a[x, y] += w * d[x] * d[y]
                for v in range(nv):
                    du = w * (U[j, v] - U[c, v])
                    for x in range(3):
                        b[v, x] += du * d[x]
        inv, ok = _inverse3(a)
        if not ok:
            continue
        for v in range(nv):
            for x in range(3):
                grad[c, v, x] = inv[x, 0] * b[v, 0] + inv[x, 1] * b[v, 1] + inv[x, 2] * b[v, 2]
    return grad


@njit(cache=True)
def _inverse3(a):
    """Inverse of a symmetric positive 3x3 matrix by cofactors; ok False when singular."""
    inv = np.empty((3, 3))
    inv[0, 0] = a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
    inv[0, 1] = a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]
    inv[0, 2] = a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]
    inv[1, 0] = a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]
    inv[1, 1] = a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0]
    inv[1, 2] = a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]
    inv[2, 0] = a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]
    inv[2, 1] = a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]
    inv[2, 2] = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
    det = a[0, 0] * inv[0, 0] + a[0, 1] * inv[1, 0] + a[0, 2] * inv[2, 0]
    trace = a[0, 0] + a[1, 1] + a[2, 2]
    if not abs(det) > 1e-12 * trace * trace * trace:
        return inv, False
    return inv / det, True


@njit(cache=True, parallel=True)
def stencil_bounds(U, tets, offsets, cells):
    """(lo, hi) (M, nv): min and max of U over each cell's vertex stencil, itself included."""
    m, nv = U.shape
    lo = U.copy()
    hi = U.copy()
    for c in prange(m):
        for k in range(4):
            node = tets[c, k]
            for s in range(offsets[node], offsets[node + 1]):
                j = cells[s]
                for v in range(nv):
                    lo[c, v] = min(lo[c, v], U[j, v])
                    hi[c, v] = max(hi[c, v], U[j, v])
    return lo, hi


@njit(cache=True, parallel=True)
def barth_jespersen_vertices(U, grad, lo, hi, xc, nodes, tets):
    """phi (M, nv) in [0, 1]: the largest factor keeping the vertex values in [lo, hi]."""
    m, nv = U.shape
    phi = np.ones((m, nv))
    for c in prange(m):
        for k in range(4):
            p = nodes[tets[c, k]]
            d0, d1, d2 = p[0] - xc[c, 0], p[1] - xc[c, 1], p[2] - xc[c, 2]
            for v in range(nv):
                delta = grad[c, v, 0] * d0 + grad[c, v, 1] * d1 + grad[c, v, 2] * d2
                if delta > 0.0:
                    phi[c, v] = min(phi[c, v], (hi[c, v] - U[c, v]) / delta)
                elif delta < 0.0:
                    phi[c, v] = min(phi[c, v], (lo[c, v] - U[c, v]) / delta)
    return phi
