"""Vertex-neighbour stencils, least-squares gradients and Barth-Jespersen limiting on the old mesh.

The stencil of cell c is every cell sharing a node with it, walked through the cells
around each node (least_squares.node_cells): a cell sharing m nodes is counted m
times, which only weights it more (the solver's gradients/stencil.py lists each once and adds
ghost states). Weighted least squares with w = 1/|d|^2 (gradients/least_squares.py),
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

from ..gradients.least_squares import adjugate3, lsq_weight


@njit(cache=True, parallel=True)
def vertex_lsq_gradients(U, xc, tets, offsets, cells):
    """grad (M, nv, 3) of every variable by vertex-stencil weighted least squares; zero
    where A is singular (|det A| <= 1e-12 trace(A)^3).

    A is accumulated in full (A[x, y] += w d_x d_y for all nine entries) and the right
    side sum_j w_j (u_j - u_c) d_j in grad[c] itself, so the parallel loop makes no
    arrays."""
    m, nv = U.shape
    grad = np.zeros((m, nv, 3))
    for c in prange(m):
        a00 = a01 = a02 = a10 = a11 = a12 = a20 = a21 = a22 = 0.0
        for k in range(4):
            node = tets[c, k]
            for s in range(offsets[node], offsets[node + 1]):
                j = cells[s]
                if j == c:
                    continue
                d0, d1, d2 = xc[j, 0] - xc[c, 0], xc[j, 1] - xc[c, 1], xc[j, 2] - xc[c, 2]
                w = lsq_weight(d0, d1, d2)
                a00 += w * d0 * d0
                a01 += w * d0 * d1
                a02 += w * d0 * d2
                a10 += w * d1 * d0
                a11 += w * d1 * d1
                a12 += w * d1 * d2
                a20 += w * d2 * d0
                a21 += w * d2 * d1
                a22 += w * d2 * d2
                for v in range(nv):
                    du = w * (U[j, v] - U[c, v])
                    grad[c, v, 0] += du * d0
                    grad[c, v, 1] += du * d1
                    grad[c, v, 2] += du * d2
        c00, c01, c02, c10, c11, c12, c20, c21, c22, det = adjugate3(a00, a01, a02, a10, a11, a12,
                                                                      a20, a21, a22)
        trace = a00 + a11 + a22
        if not abs(det) > 1e-12 * trace * trace * trace:
            grad[c, :, :] = 0.0
            continue
        i00, i01, i02 = c00 / det, c01 / det, c02 / det
        i10, i11, i12 = c10 / det, c11 / det, c12 / det
        i20, i21, i22 = c20 / det, c21 / det, c22 / det
        for v in range(nv):
            b0, b1, b2 = grad[c, v, 0], grad[c, v, 1], grad[c, v, 2]
            grad[c, v, 0] = i00 * b0 + i01 * b1 + i02 * b2
            grad[c, v, 1] = i10 * b0 + i11 * b1 + i12 * b2
            grad[c, v, 2] = i20 * b0 + i21 * b1 + i22 * b2
    return grad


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
