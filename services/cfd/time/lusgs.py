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
A sweep is sequential by nature; ordering cells along the flow makes the forward sweep
nearly exact for supersonic flow. Threads share it by blocks of cells (sweep_blocks.py:
Gauss–Seidel inside a block, the pass's starting values across blocks), or, with one
block, by shares of the sequential sweep that give its bits (shared_sweeps.py).
n_ij points out of cell i.
"""

import numpy as np
from numba import njit, prange

from ..flux.euler import normal_flux
from .shared_sweeps import await_neighbour, begin_pass, cell_swept, from_slots, parties, sweep_cell, take_part
from .sweep_blocks import copy_or_zero


@njit(cache=True, inline="always")
def _offdiag(U, j, dU, q, nx, ny, nz, vgn, area, lam, omega, gamma, acc):
    """acc += (A/2) (F_n(U_j + dU_j) - F_n(U_j) - omega lambda dU_j), dU_j = dU[q]."""
    f1 = normal_flux(U[j, 0] + dU[q, 0], U[j, 1] + dU[q, 1], U[j, 2] + dU[q, 2],
                     U[j, 3] + dU[q, 3], U[j, 4] + dU[q, 4], nx, ny, nz, vgn, gamma)
    f0 = normal_flux(U[j, 0], U[j, 1], U[j, 2], U[j, 3], U[j, 4], nx, ny, nz, vgn, gamma)
    h = 0.5 * area
    for v in range(5):
        acc[v] += h * (f1[v] - f0[v] - omega * lam * dU[q, v])


@njit(cache=True, parallel=True)
def lusgs_sweeps(order, start, block_of, rank, U, R, D, cell_neighbours, cell_faces, cell_face_sign,
                 face_normal, face_area, face_lambda, face_vgn, omega, gamma, dU, dU_start):
    """One symmetric Gauss–Seidel sweep pair; writes the update dU (M, 5). The blocks of
    sweep_blocks.py run in parallel: a neighbour in another block enters with its value at
    the start of the pass, dU_start (zero forward, the forward result backward)."""
    for sweep in range(2):
        copy_or_zero(dU, dU_start, sweep == 0)
        for b in prange(start.shape[0] - 1):
            acc = np.empty(5)
            first, end = start[b], start[b + 1]
            for n in range(end - first):
                i = order[first + n] if sweep == 0 else order[end - 1 - n]
                for v in range(5):
                    acc[v] = 0.0
                for k in range(4):
                    j = cell_neighbours[i, k]
                    if j < 0:
                        continue
                    if (sweep == 0 and rank[j] < rank[i]) or (sweep == 1 and rank[j] > rank[i]):
                        f = cell_faces[i, k]
                        s = cell_face_sign[i, k]
                        _offdiag(U, j, dU if block_of[j] == b else dU_start, j, s * face_normal[f, 0],
                                 s * face_normal[f, 1], s * face_normal[f, 2], s * face_vgn[f],
                                 face_area[f], face_lambda[f], omega, gamma, acc)
                inv = 1.0 / D[i]
                if sweep == 0:
                    for v in range(5):
                        dU[i, v] = (-R[i, v] - acc[v]) * inv
                else:
                    for v in range(5):
                        dU[i, v] -= acc[v] * inv


@njit(cache=True, parallel=True)
def lusgs_shared_sweeps(cells, start, slot, share_of, rank, streamwise, alone, gate, progress, U, R, D,
                        cell_neighbours, cell_faces, cell_face_sign, face_normal, face_area, face_lambda,
                        face_vgn, omega, gamma, dU_slots, dU):
    """The sequential sweep pair (lusgs_sweeps with one block), its shares swept by as many
    threads, bit for bit the same (shared_sweeps.py); alone: one thread sweeps all. The
    update goes to dU_slots (slot order) and then to dU (cell order)."""
    for sweep in range(2):
        forward = sweep == 0
        begin_pass(gate, progress)
        for s in prange(parties(alone, start)):
            me, count = take_part(s, alone, gate, start, U.shape[0])
            seen = np.zeros(start.shape[0] - 1, np.int64)
            acc = np.empty(5)
            for n in range(count):
                i, k = sweep_cell(n, forward, me, start, cells, streamwise, slot)
                for v in range(5):
                    acc[v] = 0.0
                for q in range(4):
                    j = cell_neighbours[i, q]
                    if j < 0 or (rank[j] < rank[i]) != forward:
                        continue
                    await_neighbour(j, me, n, forward, share_of, slot, start, progress, seen)
                    f = cell_faces[i, q]
                    sg = cell_face_sign[i, q]
                    _offdiag(U, j, dU_slots, slot[j], sg * face_normal[f, 0], sg * face_normal[f, 1],
                             sg * face_normal[f, 2], sg * face_vgn[f], face_area[f], face_lambda[f],
                             omega, gamma, acc)
                inv = 1.0 / D[i]
                for v in range(5):
                    dU_slots[k, v] = (-R[i, v] - acc[v]) * inv if forward else dU_slots[k, v] - acc[v] * inv
                cell_swept(progress, me, n + 1, count)
    from_slots(dU_slots, slot, dU)
