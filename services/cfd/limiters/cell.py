"""The per-cell limiter kernel: the named limiter (limiters/__init__.py's registry) at each face.

`cell_limiter` computes, per cell and primitive variable, the minimum over the cell's
four faces of the named limiter, against the min/max of the gradient stencil; "none"
leaves the gradients unlimited (phi = 1).
"""

import numpy as np
from numba import njit, prange

from . import LIMITERS, NONE_ID
from . import barth_jespersen as _bj
from . import venkatakrishnan as _vk


def limiter_id(name: str) -> int:
    """The kernel id of the limiter called `name` (the [cfd] `limiter` key)."""
    return LIMITERS[name]


@njit(cache=True, inline="always")
def _face_limiter(lid, d1, d2, eps2):
    if lid == _bj.ID:
        return _bj.barth_jespersen(d1, d2, eps2)
    return _vk.venkatakrishnan(d1, d2, eps2)


@njit(cache=True, parallel=True)
def cell_limiter(lid, W, lo, hi, grad, cell_faces, cell_centroid, face_centroid, eps2_cell, scale2, phi):
    """phi[c, v] = min over c's faces of limiter(D1, D2), D1 from the stencil bounds lo, hi
    (1 where D2 = 0); eps2 = eps2_cell[c] scale2[v]."""
    nv = W.shape[1]
    for c in prange(W.shape[0]):
        for v in range(nv):
            lim = 1.0
            if lid != NONE_ID:
                wc = W[c, v]
                eps2 = eps2_cell[c] * scale2[v]
                for k in range(4):
                    f = cell_faces[c, k]
                    d2 = (grad[c, v, 0] * (face_centroid[f, 0] - cell_centroid[c, 0])
                          + grad[c, v, 1] * (face_centroid[f, 1] - cell_centroid[c, 1])
                          + grad[c, v, 2] * (face_centroid[f, 2] - cell_centroid[c, 2]))
                    if d2 > 0.0:
                        lim = min(lim, _face_limiter(lid, hi[c, v] - wc, d2, eps2))
                    elif d2 < 0.0:
                        lim = min(lim, _face_limiter(lid, lo[c, v] - wc, d2, eps2))
            phi[c, v] = lim


def venkatakrishnan_eps2(cell_volume: np.ndarray, k: float, length_ref: float) -> np.ndarray:
    """(K h / L_ref)^3 per cell, h = V^(1/3); times scale^2 per variable in the kernel."""
    return (k * np.cbrt(cell_volume) / length_ref) ** 3
