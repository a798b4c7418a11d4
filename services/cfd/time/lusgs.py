"""Matrix-free LU-SGS (Jameson & Yoon 1987; Luo, Baum & Löhner 1998) on tetrahedra.

Solves (D + L) D^{-1} (D + U) dU = -R approximately, with the first-order flux Jacobian
split as A^± = (A ± omega lambda I)/2 so that
  D_i = V_i/dt_i + (omega/2) sum_f lambda_f A_f       (the caller passes D),
and the off-diagonal products evaluated matrix-free from the Euler flux itself:
  A(U_j) dU_j · n_ij ≈ dF_j = F_n(U_j + dU_j) - F_n(U_j).
Forward sweep (cells in `order`, j earlier than i):
  dU*_i = D_i^{-1} [-R_i - sum_{j<i} (A_f/2) (dF_j - omega lambda_f dU*_j)]
Backward sweep (j later than i):
  dU_i = dU*_i - D_i^{-1} sum_{j>i} (A_f/2) (dF_j - omega lambda_f dU_j)
Sweeps are sequential by nature; ordering cells along the flow makes the forward sweep
nearly exact for supersonic flow. n_ij points out of cell i.
"""

import numpy as np
from numba import njit

from ..flux.euler import normal_flux


@njit(cache=True, inline="always")
def _offdiag(U, dU, j, nx, ny, nz, vgn, area, lam, omega, gamma, acc):
    """acc += (A/2) (F_n(U_j + dU_j) - F_n(U_j) - omega lambda dU_j)."""
    f1 = normal_flux(U[j, 0] + dU[j, 0], U[j, 1] + dU[j, 1], U[j, 2] + dU[j, 2],
                     U[j, 3] + dU[j, 3], U[j, 4] + dU[j, 4], nx, ny, nz, vgn, gamma)
    f0 = normal_flux(U[j, 0], U[j, 1], U[j, 2], U[j, 3], U[j, 4], nx, ny, nz, vgn, gamma)
    h = 0.5 * area
    for v in range(5):
        acc[v] += h * (f1[v] - f0[v] - omega * lam * dU[j, v])


@njit(cache=True)
def lusgs_sweeps(order, rank, U, R, D, cell_neighbours, cell_faces, cell_face_sign, face_normal,
                 face_area, face_lambda, face_vgn, omega, gamma, dU):
    """One symmetric Gauss–Seidel sweep pair; writes the update dU (M, 5)."""
    acc = np.empty(5)
    m = order.shape[0]
    for sweep in range(2):
        for idx in range(m):
            i = order[idx] if sweep == 0 else order[m - 1 - idx]
            for v in range(5):
                acc[v] = 0.0
            for k in range(4):
                j = cell_neighbours[i, k]
                if j < 0:
                    continue
                if (sweep == 0 and rank[j] < rank[i]) or (sweep == 1 and rank[j] > rank[i]):
                    f = cell_faces[i, k]
                    s = cell_face_sign[i, k]
                    _offdiag(U, dU, j, s * face_normal[f, 0], s * face_normal[f, 1],
                             s * face_normal[f, 2], s * face_vgn[f], face_area[f], face_lambda[f],
                             omega, gamma, acc)
            inv = 1.0 / D[i]
            if sweep == 0:
                for v in range(5):
                    dU[i, v] = (-R[i, v] - acc[v]) * inv
            else:
                for v in range(5):
                    dU[i, v] -= acc[v] * inv


def streamwise_order(cell_centroid: np.ndarray, direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cells sorted by x·d (upstream first) and each cell's rank in that order."""
    order = np.argsort(cell_centroid @ direction, kind="stable").astype(np.int64)
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    return order, rank
