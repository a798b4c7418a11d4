"""Block-implicit pseudo-time update: the first-order flux Jacobian, block Gauss–Seidel.

Solves, approximately, the linearised implicit step
  (sigma_i I + J) dU = -R,   sigma_i = S_i / CFL (+ c V_i / dt in dual time),
where R is the residual being driven to zero (second order) and J = dR1/dU the
Jacobian of the first-order residual in 5x5 blocks (euler/jacobian.py): a diagonal
block per cell, an off-diagonal one per face side. Against LU-SGS, whose diagonal is
the scalar S_i (1/CFL + omega/2) and whose off-diagonal products are Rusanov-split
(dissipation lambda I on every wave), J carries the flux's own upwinding per wave and
the boundary conditions' linearisation, so the CFL can grow to 1e3-1e5 and each step
approaches a Newton step of the first-order scheme (defect correction).

The linear system is solved by `sweeps` symmetric block Gauss–Seidel passes (forward
then backward in the streamwise cell order, latest values of every neighbour, from
dU = 0): one pass is block LU-SGS; supersonic flow is nearly solved by the forward
pass. The diagonal blocks are LU-factorised once per step (partial pivoting).
The face Jacobians and the factorisation run in parallel, and so do the sweeps, by
blocks of cells (sweep_blocks.py: Gauss–Seidel inside a block, the pass's starting
values across blocks) or, with one block, by shares of the sequential sweep that give
its bits (shared_sweeps.py).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..euler.jacobian import face_jacobians
from ..euler.residual import SpatialOperator
from .implicit import _direction, relaxed_update
from .shared_sweeps import (
    SharedSweepWork,
    await_neighbour,
    begin_pass,
    cell_swept,
    from_slots,
    parties,
    sweep_cell,
    take_part,
)
from .sweep_blocks import copy_or_zero, sweep_blocks


@njit(cache=True, parallel=True)
def factor_diagonal(jac, sigma, cell_faces, cell_face_sign, D, pivot):
    """D_c = sigma_c I + sum over the cell's faces of its own side's block (+J_L where it
    owns the face, -J_R where it is the neighbour), LU-factorised in place with row
    pivots (D = P L U, unit L below the diagonal, U on and above it)."""
    for c in prange(D.shape[0]):
        for r in range(5):
            for k in range(5):
                D[c, r, k] = 0.0
            D[c, r, r] = sigma[c]
        for s in range(4):
            f = cell_faces[c, s]
            side, sign = (0, 1.0) if cell_face_sign[c, s] > 0.0 else (1, -1.0)
            for r in range(5):
                for k in range(5):
                    D[c, r, k] += sign * jac[f, side, r, k]
        _lu5(D, pivot, c)


@njit(cache=True, inline="always")
def _lu5(D, pivot, c):
    for k in range(5):
        p = k
        for r in range(k + 1, 5):
            if abs(D[c, r, k]) > abs(D[c, p, k]):
                p = r
        pivot[c, k] = p
        if p != k:
            for j in range(5):
                D[c, k, j], D[c, p, j] = D[c, p, j], D[c, k, j]
        inv = 1.0 / D[c, k, k]
        for r in range(k + 1, 5):
            D[c, r, k] *= inv
            for j in range(k + 1, 5):
                D[c, r, j] -= D[c, r, k] * D[c, k, j]


@njit(cache=True, inline="always")
def _lu5_solve(D, pivot, c, b, x, i):
    """x[i] = D_c^{-1} b (b is overwritten)."""
    for k in range(5):
        p = pivot[c, k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for r in range(5):
        for k in range(r):
            b[r] -= D[c, r, k] * b[k]
    for r in range(4, -1, -1):
        for k in range(r + 1, 5):
            b[r] -= D[c, r, k] * b[k]
        b[r] /= D[c, r, r]
    for v in range(5):
        x[i, v] = b[v]


@njit(cache=True, inline="always")
def _subtract_neighbour(b, jac, f, face_sign, x, q):
    """b -= O x[q]: the off-diagonal block towards the cell across face f (+J_R,f if the
    cell owns f, face_sign > 0; -J_L,f otherwise) times that neighbour's dU, x[q]."""
    side, sign = (1, 1.0) if face_sign > 0.0 else (0, -1.0)
    for r in range(5):
        acc = 0.0
        for c in range(5):
            acc += jac[f, side, r, c] * x[q, c]
        b[r] -= sign * acc


@njit(cache=True, parallel=True)
def block_gauss_seidel(order, start, block_of, R, jac, D, pivot, cell_neighbours, cell_faces,
                       cell_face_sign, sweeps, dU, dU_start):
    """`sweeps` symmetric block Gauss–Seidel passes on (D + O) dU = -R from dU = 0, where
    cell i's off-diagonal block towards the cell across face f is +J_R,f if i owns f,
    -J_L,f otherwise. The cell blocks of sweep_blocks.py run in parallel: a neighbour in
    another block enters with its value at the start of the pass (dU_start)."""
    dU[:] = 0.0
    for _ in range(sweeps):
        for direction in range(2):
            copy_or_zero(dU, dU_start, False)
            for blk in prange(start.shape[0] - 1):
                b = np.empty(5)
                first, end = start[blk], start[blk + 1]
                for n in range(end - first):
                    i = order[first + n] if direction == 0 else order[end - 1 - n]
                    for v in range(5):
                        b[v] = -R[i, v]
                    for s in range(4):
                        j = cell_neighbours[i, s]
                        if j < 0:
                            continue
                        x = dU if block_of[j] == blk else dU_start
                        _subtract_neighbour(b, jac, cell_faces[i, s], cell_face_sign[i, s], x, j)
                    _lu5_solve(D, pivot, i, b, dU, i)


@njit(cache=True, parallel=True)
def adapt_local_cfl(dU, dU_before, U, gamma, local):
    """Per-cell CFL factor: halved where this update reverses the last one (their
    dot product, each variable scaled by the cell's rho, rho (|u| + a), E, is negative:
    a period-two oscillation of the defect correction, seen in base wakes above CFL
    ~100), else grown by 1.25 back to 1. Then dU_before = dU."""
    for c in prange(U.shape[0]):
        r = U[c, 0]
        u2 = (U[c, 1] ** 2 + U[c, 2] ** 2 + U[c, 3] ** 2) / (r * r)
        p = max((gamma - 1.0) * (U[c, 4] - 0.5 * r * u2), 0.0)
        m = r * (u2**0.5 + (gamma * p / r) ** 0.5)
        dot = dU[c, 0] * dU_before[c, 0] / (r * r) + dU[c, 4] * dU_before[c, 4] / (U[c, 4] * U[c, 4])
        for v in range(1, 4):
            dot += dU[c, v] * dU_before[c, v] / (m * m)
        local[c] = max(0.5 * local[c], 1e-3) if dot < 0.0 else min(1.25 * local[c], 1.0)
        for v in range(5):
            dU_before[c, v] = dU[c, v]


class BlockImplicitUpdate:
    """Block-implicit update on one operator's mesh: face Jacobians of the first-order
    flux at U, block Gauss–Seidel for dU, then the relaxed update of implicit.py."""

    def __init__(self, op: SpatialOperator, sweeps: int, max_change: float, blocks: int = 1):
        self.op, self.sweeps, self.max_change = op, sweeps, max_change
        self.blocks = sweep_blocks(op.mesh.cell_centroid, _direction(op), blocks)
        self.shared = (SharedSweepWork(op.mesh.cell_centroid, _direction(op))
                       if self.blocks.n_blocks == 1 else None)
        m, nf = op.mesh.n_cells, op.mesh.n_faces
        self.jac = np.zeros((nf, 2, 5, 5))
        self.D = np.zeros((m, 5, 5))
        self.pivot = np.zeros((m, 5), np.int64)
        self.dU = np.zeros((m, 5))
        self.dU_before = np.zeros((m, 5))
        self.dU_start = np.zeros((m, 5))
        self.local = np.ones(m)  # per-cell CFL factor (adapt_local_cfl)

    def jacobians(self, U: np.ndarray) -> None:
        """The face blocks of dR1/dU at U (jac)."""
        op, m = self.op, self.op.mesh
        face_jacobians(op.flux_id, U, m.face_owner, m.face_neighbour, m.face_normal, m.face_area,
                       m.face_kind, op.face_vgn, m.n_interior, op.winf, op.gamma, self.jac)

    def solve(self, U: np.ndarray, R: np.ndarray, sigma: np.ndarray) -> np.ndarray:
        """dU of (sigma I + dR1/dU) dU = -R by block Gauss–Seidel (dU is a work array)."""
        m = self.op.mesh
        self.jacobians(U)
        factor_diagonal(self.jac, sigma / self.local, m.cell_faces, m.cell_face_sign, self.D, self.pivot)
        system = (R, self.jac, self.D, self.pivot, m.cell_neighbours, m.cell_faces, m.cell_face_sign,
                  self.sweeps)
        if self.shared is not None:
            w, k = self.shared, self.shared.shares
            w.sweep(lambda alone: block_gauss_seidel_shared(k.cells, k.start, k.slot, k.share_of, k.rank,
                                                            k.streamwise, alone, w.gate, w.progress, *system,
                                                            w.dU_slots, self.dU_start, self.dU))
        else:
            k = self.blocks
            block_gauss_seidel(k.order, k.start, k.block_of, *system, self.dU, self.dU_start)
        return self.dU

    def __call__(self, U: np.ndarray, R: np.ndarray, sigma: np.ndarray) -> bool:
        """U += a dU in place; True if more than 0.1 % of the cells had to be limited."""
        dU = self.solve(U, R, sigma)
        adapt_local_cfl(dU, self.dU_before, U, self.op.gamma, self.local)
        return relaxed_update(U, dU, self.op.gamma, self.max_change) > 1e-3 * U.shape[0]


@njit(cache=True, inline="always")
def _shared_cell(i, k, done, forward, me, start, slot, share_of, rank, progress, seen, R, jac, D, pivot,
                 cell_neighbours, cell_faces, cell_face_sign, dU_slots, dU_before_pass, b):
    """Cell i's new dU into slot k, after `done` cells of this thread: earlier
    neighbours' new values (awaited when another share's), later ones' from the pass
    before."""
    for v in range(5):
        b[v] = -R[i, v]
    for q in range(4):
        j = cell_neighbours[i, q]
        if j < 0:
            continue
        x = dU_before_pass
        if (rank[j] < rank[i]) == forward:
            await_neighbour(j, me, done, forward, share_of, slot, start, progress, seen)
            x = dU_slots
        _subtract_neighbour(b, jac, cell_faces[i, q], cell_face_sign[i, q], x, slot[j])
    _lu5_solve(D, pivot, i, b, dU_slots, k)


@njit(cache=True, parallel=True)
def block_gauss_seidel_shared(cells, start, slot, share_of, rank, streamwise, alone, gate, progress, R,
                              jac, D, pivot, cell_neighbours, cell_faces, cell_face_sign, sweeps,
                              dU_slots, dU_before_pass, dU):
    """block_gauss_seidel with one block, its shares swept by as many threads, bit for bit
    the same (shared_sweeps.py); alone: one thread sweeps all. A neighbour later in the
    pass enters with its value from the pass before (dU_before_pass, which it holds in the
    sequential sweep too), an earlier one with its new value, once published. The update
    goes to dU_slots (slot order) and then to dU (cell order)."""
    dU_slots[:] = 0.0
    for _ in range(sweeps):
        for direction in range(2):
            forward = direction == 0
            copy_or_zero(dU_slots, dU_before_pass, False)
            begin_pass(gate, progress)
            for s in prange(parties(alone, start)):
                me, count = take_part(s, alone, gate, start, R.shape[0])
                seen = np.zeros(start.shape[0] - 1, np.int64)
                b = np.empty(5)
                for n in range(count):
                    i, k = sweep_cell(n, forward, me, start, cells, streamwise, slot)
                    _shared_cell(i, k, n, forward, me, start, slot, share_of, rank, progress, seen, R,
                                 jac, D, pivot, cell_neighbours, cell_faces, cell_face_sign, dU_slots,
                                 dU_before_pass, b)
                    cell_swept(progress, me, n + 1, count)
    from_slots(dU_slots, slot, dU)
