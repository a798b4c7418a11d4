"""Reconstructions of the old solution inside each old cell, chosen by name.

  "constant"  u(x) = u_c                                   (first order, bounded)
  "linear"    u(x) = u_c + grad u_c . (x - x_c)            (exact for linear u, may overshoot)
  "limited"   u(x) = u_c + phi_c grad u_c . (x - x_c)      (Barth-Jespersen at the vertices:
              within the vertex stencil's [lo, hi] everywhere in the cell)
Gradients are the vertex-stencil least squares of stencil.py, per conservative variable.
At evaluation, a point state with rho <= 0 or p <= 0 (possible when the five variables
are limited separately) falls back to the cell value; the admissible states form a
convex set, so averages of admissible point values stay admissible.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ..errors import CfdInputError
from ..gradients.least_squares import node_cells
from ..mesh.finite_volume import FVMesh
from .stencil import barth_jespersen_vertices, stencil_bounds, vertex_lsq_gradients

RECONSTRUCTIONS = ("constant", "linear", "limited")


@dataclass
class Reconstruction:
    U: np.ndarray  # (M, nv) cell averages
    slope: np.ndarray  # (M, nv, 3) limited gradient phi grad u
    lo: np.ndarray  # (M, nv) stencil minimum
    hi: np.ndarray  # (M, nv) stencil maximum


def reconstruct(name: str, mesh: FVMesh, U: np.ndarray) -> Reconstruction:
    if name not in RECONSTRUCTIONS:
        raise CfdInputError(f"transfer reconstruction {name!r} is not one of {RECONSTRUCTIONS}")
    U = np.ascontiguousarray(U, dtype=np.float64)
    offsets, cells = node_cells(mesh.tets, mesh.nodes.shape[0])
    lo, hi = stencil_bounds(U, mesh.tets, offsets, cells)
    if name == "constant":
        return Reconstruction(U, np.zeros((*U.shape, 3)), lo, hi)
    grad = vertex_lsq_gradients(U, mesh.cell_centroid, mesh.tets, offsets, cells)
    if name == "limited":
        phi = barth_jespersen_vertices(U, grad, lo, hi, mesh.cell_centroid, mesh.nodes, mesh.tets)
        grad *= phi[:, :, None]
    return Reconstruction(U, grad, lo, hi)


@njit(cache=True, parallel=True)
def evaluate_kernel(U, slope, xc, nodes, tets, host, bary, gamma, check_state, out):
    """out[i] = reconstruction of cell host[i] at the point with barycentrics bary[i]."""
    nv = U.shape[1]
    for i in prange(host.shape[0]):
        c = host[i]
        p = np.zeros(3)
        for k in range(4):
            for x in range(3):
                p[x] += bary[i, k] * nodes[tets[c, k], x]
        for v in range(nv):
            out[i, v] = U[c, v] + (slope[c, v, 0] * (p[0] - xc[c, 0]) + slope[c, v, 1] * (p[1] - xc[c, 1])
                                   + slope[c, v, 2] * (p[2] - xc[c, 2]))
        if check_state:
            rho = out[i, 0]
            kinetic = 0.5 * (out[i, 1] ** 2 + out[i, 2] ** 2 + out[i, 3] ** 2) / rho if rho > 0.0 else 0.0
            if rho <= 0.0 or (gamma - 1.0) * (out[i, 4] - kinetic) <= 0.0:
                for v in range(nv):
                    out[i, v] = U[c, v]
