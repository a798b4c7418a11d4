"""Point location in a tetrahedral mesh: nearest-centroid start (cKDTree), then a walk.

Barycentric coordinates of p in cell c (vertices x_0..x_3):
    (l_1, l_2, l_3) = J_c^{-1} (p - x_0),  l_0 = 1 - l_1 - l_2 - l_3,  J_c = [x_1-x_0, x_2-x_0, x_3-x_0].
p is inside when all l_k >= -tol. Otherwise the walk steps to the neighbour across
the face opposite the most negative l_k (cell_neighbours[c, k] is the cell across the
face opposite vertex k, mesh/finite_volume.py). A walk that leaves the mesh (a non-convex
domain, or p outside it: a new wall faceted differently from the old) is retried from
the next nearest centroids; a point found in no cell takes the cell where it is least
outside, with its barycentric coordinates clamped to >= 0 and renormalised, i.e. the
value is taken at a point of that cell (bounded, never extrapolated).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from scipy.spatial import cKDTree

from ..gradients.least_squares import adjugate3

INSIDE_TOLERANCE = 1e-10  # on barycentric coordinates
MAX_WALK = 400


@njit(cache=True, parallel=True)
def inverse_jacobians(nodes: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """J_c^{-1} (M, 3, 3), J_c = [x_1 - x_0, x_2 - x_0, x_3 - x_0], by the adjugate over
    the determinant (6 V of a valid cell: never near zero relative to the cell's size);
    in scalars, not by LAPACK, whose kernel and so whose last bits vary with the CPU
    (remesh/sums.py says why that matters)."""
    out = np.empty((tets.shape[0], 3, 3))
    for c in prange(tets.shape[0]):
        a, b, d, e = tets[c, 0], tets[c, 1], tets[c, 2], tets[c, 3]
        c00, c01, c02, c10, c11, c12, c20, c21, c22, det = adjugate3(
            nodes[b, 0] - nodes[a, 0], nodes[d, 0] - nodes[a, 0], nodes[e, 0] - nodes[a, 0],
            nodes[b, 1] - nodes[a, 1], nodes[d, 1] - nodes[a, 1], nodes[e, 1] - nodes[a, 1],
            nodes[b, 2] - nodes[a, 2], nodes[d, 2] - nodes[a, 2], nodes[e, 2] - nodes[a, 2])
        r = 1.0 / det
        out[c, 0, 0], out[c, 0, 1], out[c, 0, 2] = c00 * r, c01 * r, c02 * r
        out[c, 1, 0], out[c, 1, 1], out[c, 1, 2] = c10 * r, c11 * r, c12 * r
        out[c, 2, 0], out[c, 2, 1], out[c, 2, 2] = c20 * r, c21 * r, c22 * r
    return out


@njit(cache=True)
def _barycentric(p, c, origin, inv, lam):
    """Fill lam (4,) with p's barycentric coordinates in cell c; return the smallest's index."""
    q0, q1, q2 = p[0] - origin[c, 0], p[1] - origin[c, 1], p[2] - origin[c, 2]
    lam[1] = inv[c, 0, 0] * q0 + inv[c, 0, 1] * q1 + inv[c, 0, 2] * q2
    lam[2] = inv[c, 1, 0] * q0 + inv[c, 1, 1] * q1 + inv[c, 1, 2] * q2
    lam[3] = inv[c, 2, 0] * q0 + inv[c, 2, 1] * q1 + inv[c, 2, 2] * q2
    lam[0] = 1.0 - lam[1] - lam[2] - lam[3]
    k = 0
    for j in range(1, 4):
        if lam[j] < lam[k]:
            k = j
    return k


@njit(cache=True)
def _walk(p, start, origin, inv, neighbours, lam):
    """Walk from `start` toward p; lam holds the end cell's coordinates. Returns (cell, inside)."""
    c = start
    for _ in range(MAX_WALK):
        k = _barycentric(p, c, origin, inv, lam)
        if lam[k] >= -INSIDE_TOLERANCE:
            return c, True
        nb = neighbours[c, k]
        if nb < 0:
            return c, False
        c = nb
    return c, False


@njit(cache=True, parallel=True)
def locate_kernel(points, candidates, origin, inv, neighbours, host, bary, found):
    """Host cell, clamped barycentric coordinates and inside flag of every point."""
    for i in prange(points.shape[0]):
        lam = np.empty(4)
        best = np.zeros(4)
        best_c, best_min = -1, -np.inf
        for s in range(candidates.shape[1]):
            c, inside = _walk(points[i], candidates[i, s], origin, inv, neighbours, lam)
            if inside or lam.min() > best_min:
                best_c, best_min = c, lam.min()
                best[:] = lam
            if inside:
                found[i] = True
                break
        total = 0.0
        for k in range(4):
            best[k] = max(best[k], 0.0)
            total += best[k]
        host[i] = best_c
        for k in range(4):
            bary[i, k] = best[k] / total


class PointLocator:
    """Finds the cell of an old mesh holding each of many points."""

    def __init__(self, nodes: np.ndarray, tets: np.ndarray, cell_centroid: np.ndarray,
                 cell_neighbours: np.ndarray, n_candidates: int = 4):
        self.origin = np.ascontiguousarray(nodes[tets[:, 0]])
        self.inv = inverse_jacobians(nodes, tets)
        self.neighbours = np.ascontiguousarray(cell_neighbours, dtype=np.int64)
        self.tree = cKDTree(cell_centroid)
        self.n_candidates = min(n_candidates, tets.shape[0])

    def locate(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """host (P,), clamped barycentric coordinates (P, 4), found inside (P,) bool."""
        points = np.ascontiguousarray(points, dtype=np.float64)
        _, cand = self.tree.query(points, k=self.n_candidates, workers=-1)
        cand = np.ascontiguousarray(cand.reshape(len(points), -1), dtype=np.int64)  # (P,) when k = 1
        host = np.empty(len(points), np.int64)
        bary = np.empty((len(points), 4))
        found = np.zeros(len(points), np.bool_)
        locate_kernel(points, cand, self.origin, self.inv, self.neighbours, host, bary, found)
        return host, bary, found
