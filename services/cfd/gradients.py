"""Weighted least-squares cell gradients.

For cell c with neighbour points x_k (the four face neighbours; across a wall or
symmetry face the mirror ghost at 2 x_f - x_c, across a far-field face the boundary
state at x_f), d_k = x_k - x_c and weights w_k = 1/|d_k|^2,
  grad phi_c = A^{-1} sum_k w_k d_k (phi_k - phi_c),  A = sum_k w_k d_k d_k^T.
The four face directions of a tet span space, so A is always invertible. The vectors
A^{-1} w_k d_k are geometry only and are computed once.
"""

import numpy as np
from numba import njit, prange

from .preprocess import FARFIELD, FVMesh


def lsq_weights(mesh: FVMesh) -> np.ndarray:
    """(M, 4, 3) vectors g_k with grad phi_c = sum_k g_k (phi_k - phi_c)."""
    faces = mesh.cell_faces
    xc = mesh.cell_centroid
    nb = mesh.cell_neighbours
    xf = mesh.face_centroid[faces]
    kind = mesh.face_kind[faces]
    mirror = 2.0 * xf - xc[:, None, :]
    target = np.where((kind == FARFIELD)[..., None], xf, mirror)
    target = np.where((nb >= 0)[..., None], xc[np.maximum(nb, 0)], target)
    d = target - xc[:, None, :]
    w = 1.0 / np.einsum("ckx,ckx->ck", d, d)
    a = np.einsum("ck,ckx,cky->cxy", w, d, d)
    return np.ascontiguousarray(np.einsum("cxy,cky->ckx", np.linalg.inv(a), w[..., None] * d))


@njit(cache=True, parallel=True)
def lsq_gradients(W, ghost, cell_neighbours, cell_faces, n_interior, weights, grad):
    """grad[c, v, :] = sum_k weights[c, k] (W_k[v] - W_c[v]) for all cells (gather, race-free)."""
    nv = W.shape[1]
    for c in prange(W.shape[0]):
        for v in range(nv):
            gx = 0.0
            gy = 0.0
            gz = 0.0
            for k in range(4):
                j = cell_neighbours[c, k]
                if j >= 0:
                    dphi = W[j, v] - W[c, v]
                else:
                    dphi = ghost[cell_faces[c, k] - n_interior, v] - W[c, v]
                gx += weights[c, k, 0] * dphi
                gy += weights[c, k, 1] * dphi
                gz += weights[c, k, 2] * dphi
            grad[c, v, 0] = gx
            grad[c, v, 1] = gy
            grad[c, v, 2] = gz
