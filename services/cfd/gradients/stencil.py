"""Weighted least-squares cell gradients on two stencils, chosen by name.

For cell c with stencil points x_k, d_k = x_k - x_c and weights w_k = 1/|d_k|^2,
  grad phi_c = A^{-1} sum_k w_k d_k (phi_k - phi_c),  A = sum_k w_k d_k d_k^T.
Across each of the cell's own boundary faces the stencil also holds the ghost state:
the mirror ghost at 2 x_f - x_c (wall, symmetry) or the boundary state at x_f (far field).

- "face": the four face neighbours. Cheapest, but on tetrahedra only just determined
  (4 points for 3 unknowns), so that on skewed cells its gradient errors are O(1) and
  the unlimited scheme is unstable: the limiter must then hold the scheme together and
  its chatter stalls steady convergence (Diskin & Thomas 2011 see the same for
  face-neighbour stencils on tetrahedral grids).
- "vertex" (default): every cell sharing a node with c (about 50 on gmsh's
  tetrahedra), exact for linear fields and well conditioned on any cell.
The same stencil gives the min/max bounds the limiter keeps the reconstruction in.
The vertex stencil, the weight and the 3x3 inverse are least_squares.py's, shared with
the remesh reconstruction.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..mesh.finite_volume import FARFIELD, FVMesh
from . import STENCILS
from .least_squares import adjugate3, lsq_weight, vertex_stencil


def cell_stencil(mesh: FVMesh, stencil: str) -> tuple[np.ndarray, np.ndarray]:
    """CSR (offsets (M+1,), cells) of each cell's interior stencil neighbours."""
    if stencil == "face":
        nb = mesh.cell_neighbours
        counts = (nb >= 0).sum(axis=1)
        offsets = np.zeros(mesh.n_cells + 1, np.int64)
        np.cumsum(counts, out=offsets[1:])
        return offsets, nb[nb >= 0].astype(np.int64)
    if stencil != "vertex":
        raise ValueError(f"[cfd] gradient_stencil = {stencil!r}; choose one of {list(STENCILS)}")
    return vertex_stencil(mesh.tets, mesh.nodes.shape[0])


def ghost_points(mesh: FVMesh) -> np.ndarray:
    """(F_b, 3) where each boundary face's ghost state sits, m."""
    b = np.arange(mesh.n_interior, mesh.n_faces)
    xf = mesh.face_centroid[b]
    mirror = 2.0 * xf - mesh.cell_centroid[mesh.face_owner[b]]
    return np.where((mesh.face_kind[b] == FARFIELD)[:, None], xf, mirror)


@njit(cache=True, inline="always")
def _stencil_point(s, c, xc, xg, offsets, cells, cell_faces, cell_neighbours, n_interior):
    """Entry s of cell c's stencil: (index, x, y, z); index >= 0 a cell, -1 - g ghost g,
    -1 - n_boundary for a slot to skip (an own face that is interior)."""
    if s < offsets[c + 1]:
        j = cells[s]
        return j, xc[j, 0], xc[j, 1], xc[j, 2]
    k = s - offsets[c + 1]
    if cell_neighbours[c, k] >= 0:
        return -1 - xg.shape[0], 0.0, 0.0, 0.0
    g = cell_faces[c, k] - n_interior
    return -1 - g, xg[g, 0], xg[g, 1], xg[g, 2]


@njit(cache=True, inline="always")
def _store_inverse(inv, c, a00, a01, a02, a11, a12, a22):
    """inv[c] = A^{-1} of the symmetric A given by its upper triangle."""
    c00, c01, c02, _, c11, c12, _, _, c22, det = adjugate3(a00, a01, a02, a01, a11, a12,
                                                            a02, a12, a22)
    r = 1.0 / det
    inv[c, 0, 0], inv[c, 0, 1], inv[c, 0, 2] = c00 * r, c01 * r, c02 * r
    inv[c, 1, 0], inv[c, 1, 1], inv[c, 1, 2] = c01 * r, c11 * r, c12 * r
    inv[c, 2, 0], inv[c, 2, 1], inv[c, 2, 2] = c02 * r, c12 * r, c22 * r


@njit(cache=True, inline="always")
def _add_normal_terms(a00, a01, a02, a11, a12, a22, wd0, wd1, wd2, d0, d1, d2):
    """A + w d d^T as its upper triangle, given wd = w d (the one place both stencil
    passes accumulate A, so that they give the same bits)."""
    return (a00 + wd0 * d0, a01 + wd0 * d1, a02 + wd0 * d2, a11 + wd1 * d1, a12 + wd1 * d2,
            a22 + wd2 * d2)


@njit(cache=True, parallel=True)
def _inverse_normal_matrices(xc, offsets, cells, cell_faces, cell_neighbours, n_interior, xg, inv):
    """inv (M, 3, 3) = A^{-1} of every cell's stencil (neighbours and own ghosts).

    A is symmetric positive definite and O(1) (weights 1/|d|^2), so the adjugate over
    the determinant is accurate; A is accumulated as its upper triangle, in scalars,
    so the parallel loop makes no arrays. (A moving mesh's coupled step gets A^{-1}
    from its first fresh gradients instead: stencil_gradients with new_geometry.)"""
    skip = -1 - xg.shape[0]
    for c in prange(xc.shape[0]):
        a00 = a01 = a02 = a11 = a12 = a22 = 0.0
        for s in range(offsets[c], offsets[c + 1] + 4):
            j, px, py, pz = _stencil_point(s, c, xc, xg, offsets, cells, cell_faces,
                                           cell_neighbours, n_interior)
            if j == skip:
                continue
            d0, d1, d2 = px - xc[c, 0], py - xc[c, 1], pz - xc[c, 2]
            w = lsq_weight(d0, d1, d2)
            a00, a01, a02, a11, a12, a22 = _add_normal_terms(a00, a01, a02, a11, a12, a22,
                                                             w * d0, w * d1, w * d2, d0, d1, d2)
        _store_inverse(inv, c, a00, a01, a02, a11, a12, a22)


@njit(cache=True, parallel=True)
def stencil_gradients(W, ghost, xc, xg, offsets, cells, cell_faces, cell_neighbours, n_interior,
                      inv, new_geometry, grad, with_bounds, lo, hi):
    """grad[c, v, :] = A_c^{-1} sum_k w_k d_k (W_k[v] - W_c[v]) for the five primitives
    and, if with_bounds, lo/hi = min/max of W over the stencil and c itself, in the same
    pass over the neighbours (gather, race-free; scalar accumulators: no allocation in
    the parallel loop). With new_geometry, A_c is accumulated in that pass too and
    A_c^{-1} stored in inv (the same sums, in the same order, as
    _inverse_normal_matrices: the same bits); otherwise inv is read."""
    skip = -1 - xg.shape[0]
    for c in prange(W.shape[0]):
        b00 = b01 = b02 = b10 = b11 = b12 = b20 = b21 = b22 = 0.0
        b30 = b31 = b32 = b40 = b41 = b42 = 0.0
        a00 = a01 = a02 = a11 = a12 = a22 = 0.0
        w0, w1, w2, w3, w4 = W[c, 0], W[c, 1], W[c, 2], W[c, 3], W[c, 4]
        lo0, lo1, lo2, lo3, lo4 = w0, w1, w2, w3, w4
        hi0, hi1, hi2, hi3, hi4 = w0, w1, w2, w3, w4
        for s in range(offsets[c], offsets[c + 1] + 4):
            j, px, py, pz = _stencil_point(s, c, xc, xg, offsets, cells, cell_faces,
                                           cell_neighbours, n_interior)
            if j == skip:
                continue
            d0, d1, d2 = px - xc[c, 0], py - xc[c, 1], pz - xc[c, 2]
            if j >= 0:
                v0, v1, v2, v3, v4 = W[j, 0], W[j, 1], W[j, 2], W[j, 3], W[j, 4]
            else:
                g = -1 - j
                v0, v1, v2, v3, v4 = ghost[g, 0], ghost[g, 1], ghost[g, 2], ghost[g, 3], ghost[g, 4]
            w = lsq_weight(d0, d1, d2)
            if with_bounds:
                lo0, lo1, lo2, lo3, lo4 = min(lo0, v0), min(lo1, v1), min(lo2, v2), min(lo3, v3), min(lo4, v4)
                hi0, hi1, hi2, hi3, hi4 = max(hi0, v0), max(hi1, v1), max(hi2, v2), max(hi3, v3), max(hi4, v4)
            e0, e1, e2, e3, e4 = v0 - w0, v1 - w1, v2 - w2, v3 - w3, v4 - w4
            wd0, wd1, wd2 = w * d0, w * d1, w * d2
            if new_geometry:
                a00, a01, a02, a11, a12, a22 = _add_normal_terms(a00, a01, a02, a11, a12, a22,
                                                                 wd0, wd1, wd2, d0, d1, d2)
            b00 += e0 * wd0
            b01 += e0 * wd1
            b02 += e0 * wd2
            b10 += e1 * wd0
            b11 += e1 * wd1
            b12 += e1 * wd2
            b20 += e2 * wd0
            b21 += e2 * wd1
            b22 += e2 * wd2
            b30 += e3 * wd0
            b31 += e3 * wd1
            b32 += e3 * wd2
            b40 += e4 * wd0
            b41 += e4 * wd1
            b42 += e4 * wd2
        if new_geometry:
            _store_inverse(inv, c, a00, a01, a02, a11, a12, a22)
        for x in range(3):
            i0, i1, i2 = inv[c, x, 0], inv[c, x, 1], inv[c, x, 2]
            grad[c, 0, x] = i0 * b00 + i1 * b01 + i2 * b02
            grad[c, 1, x] = i0 * b10 + i1 * b11 + i2 * b12
            grad[c, 2, x] = i0 * b20 + i1 * b21 + i2 * b22
            grad[c, 3, x] = i0 * b30 + i1 * b31 + i2 * b32
            grad[c, 4, x] = i0 * b40 + i1 * b41 + i2 * b42
        if with_bounds:
            lo[c, 0], lo[c, 1], lo[c, 2], lo[c, 3], lo[c, 4] = lo0, lo1, lo2, lo3, lo4
            hi[c, 0], hi[c, 1], hi[c, 2], hi[c, 3], hi[c, 4] = hi0, hi1, hi2, hi3, hi4


class GradientStencil:
    """The least-squares stencil of a mesh: gradients and limiter bounds of primitive W."""

    def __init__(self, mesh: FVMesh, stencil: str = "vertex"):
        self.name = stencil
        self.offsets, self.cells = cell_stencil(mesh, stencil)
        self._no_bounds = np.zeros((0, 5))
        self._inverse = np.empty((mesh.n_cells, 3, 3))
        self.update_geometry(mesh)

    def __getstate__(self) -> dict:
        # A pickle (a run's checkpoint) carries the mesh; the stencil and its weights are
        # functions of it, half of a coupled CFD checkpoint, so they are rebuilt on loading
        # (the same code on the same mesh: the same bits).
        return {"name": self.name, "mesh": self.mesh}

    def __setstate__(self, state: dict) -> None:
        self.__init__(state["mesh"], state["name"])

    def update_geometry(self, mesh: FVMesh) -> None:
        """Take the geometry of `mesh` (the nodes moved; same cells and connectivity).
        A^{-1} is made by the next gradients (in their pass over the stencil: on a moving
        mesh every coupling step does this once) or when `inverse` is read."""
        self.mesh = mesh
        self.ghost_points = ghost_points(mesh)
        self._inverse_current = False

    @property
    def inverse(self) -> np.ndarray:
        """A^{-1} (M, 3, 3) of every cell's stencil on the current geometry."""
        if not self._inverse_current:
            m = self.mesh
            _inverse_normal_matrices(m.cell_centroid, self.offsets, self.cells, m.cell_faces,
                                     m.cell_neighbours, m.n_interior, self.ghost_points, self._inverse)
            self._inverse_current = True
        return self._inverse

    def gradients(self, W: np.ndarray, ghost: np.ndarray, grad: np.ndarray,
                  lo: np.ndarray | None = None, hi: np.ndarray | None = None) -> None:
        """grad of W (ghost: the boundary faces' ghost states); also the limiter bounds
        lo, hi (min, max over the stencil) when given."""
        m = self.mesh
        with_bounds = lo is not None
        if not with_bounds:
            lo = hi = self._no_bounds
        stencil_gradients(W, ghost, m.cell_centroid, self.ghost_points, self.offsets, self.cells,
                          m.cell_faces, m.cell_neighbours, m.n_interior, self._inverse,
                          not self._inverse_current, grad, with_bounds, lo, hi)
        self._inverse_current = True
