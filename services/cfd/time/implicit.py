"""The implicit pseudo-time update shared by the steady solve and the dual-time steps.

dU from LU-SGS for a residual R and a diagonal D (lusgs.py), then U += a dU with a <= 1
per cell so that rho and p change by at most `max_change` (relative) and stay positive.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..euler.residual import SpatialOperator
from .lusgs import lusgs_shared_sweeps, lusgs_sweeps
from .shared_sweeps import SharedSweepWork
from .sweep_blocks import sweep_blocks


@njit(cache=True)
def _pressure(r, mx, my, mz, e, gamma):
    return (gamma - 1.0) * (e - 0.5 * (mx * mx + my * my + mz * mz) / r)


@njit(cache=True, parallel=True)
def relaxed_update(U, dU, gamma, max_change):
    """U += a dU per cell with a <= 1 such that rho and p change by at most
    max_change of their values and stay positive; returns the number of cells limited."""
    limited = np.zeros(U.shape[0], np.int64)
    for c in prange(U.shape[0]):
        r0 = U[c, 0]
        p0 = _pressure(U[c, 0], U[c, 1], U[c, 2], U[c, 3], U[c, 4], gamma)
        a = 1.0
        for _ in range(30):
            r1 = U[c, 0] + a * dU[c, 0]
            p1 = -1.0
            if r1 > 0.0:
                p1 = _pressure(r1, U[c, 1] + a * dU[c, 1], U[c, 2] + a * dU[c, 2],
                               U[c, 3] + a * dU[c, 3], U[c, 4] + a * dU[c, 4], gamma)
            if p1 > 0.0 and abs(r1 - r0) <= max_change * r0 and abs(p1 - p0) <= max_change * p0:
                break
            a *= 0.5
        else:
            a = 0.0
        if a < 1.0:
            limited[c] = 1
        if a > 0.0:
            for v in range(5):
                U[c, v] += a * dU[c, v]
    return limited.sum()


class ImplicitUpdate:
    """LU-SGS + relaxed update on one operator's mesh, sweeping cells downstream first:
    with one sweep block, the sequential sweeps on every thread (shared_sweeps.py)."""

    def __init__(self, op: SpatialOperator, omega: float, max_change: float, blocks: int = 1):
        self.op, self.omega, self.max_change = op, omega, max_change
        self.blocks = sweep_blocks(op.mesh.cell_centroid, _direction(op), blocks)
        self.shared = (SharedSweepWork(op.mesh.cell_centroid, _direction(op))
                       if self.blocks.n_blocks == 1 else None)
        self.dU = np.zeros((op.mesh.n_cells, 5))
        self.dU_start = np.zeros_like(self.dU)

    def __call__(self, U: np.ndarray, R: np.ndarray, diagonal: np.ndarray) -> bool:
        """U += a dU in place; True if more than 0.1 % of the cells had to be limited
        (the caller then lowers the CFL)."""
        op, m = self.op, self.op.mesh
        geometry = (m.cell_neighbours, m.cell_faces, m.cell_face_sign, m.face_normal, m.face_area,
                    op.face_lambda, op.face_vgn, self.omega, op.gamma)
        if self.shared is not None:
            w, k = self.shared, self.shared.shares
            w.sweep(lambda alone: lusgs_shared_sweeps(k.cells, k.start, k.slot, k.share_of, k.rank,
                                                      k.streamwise, alone, w.gate, w.progress, U, R,
                                                      diagonal, *geometry, w.dU_slots, self.dU))
        else:
            k = self.blocks
            lusgs_sweeps(k.order, k.start, k.block_of, k.rank, U, R, diagonal, *geometry, self.dU,
                         self.dU_start)
        return relaxed_update(U, self.dU, op.gamma, self.max_change) > 1e-3 * U.shape[0]


def _direction(op: SpatialOperator) -> np.ndarray:
    v = op.free_stream.velocity_world
    n = np.linalg.norm(v)
    return v / n if n > 0.0 else np.array([1.0, 0.0, 0.0])
