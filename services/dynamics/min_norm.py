"""The minimum-norm least-squares solution x = A+ b of a small dense system, without LAPACK.

The joint reactions' split (reactions.py) fed np.linalg.lstsq, whose answer depends on
the BLAS kernels numpy's OpenBLAS picks for the CPU it detects: the same run gave other
last bits in a container than on its host (OpenBLAS chose SkylakeX kernels in one and
Haswell ones in the other), and the reaction at a release feeds the motion, so whole
trajectories differed. This solver is plain loops compiled by Numba: the same bits
wherever it runs.

Method: the Gram matrix G = A^T A is factored by Cholesky with diagonal pivoting,
G = F F^T with F = P L (n x r, r the rank: pivots below RANK_TOL of the largest
diagonal end the factorisation), so that G+ = F (F^T F)^-2 F^T and A+ b = G+ A^T b.
G squares A's condition number; the reaction matrices hold unit blocks and lever arms
of metres, so it stays far from round-off trouble.
"""

from __future__ import annotations

import numpy as np
from numba import njit

RANK_TOL = 1e-10


@njit(cache=True)
def _cholesky_solve(M, y):
    """M^-1 y for a small symmetric positive definite M (plain Cholesky)."""
    r = M.shape[0]
    L = np.zeros((r, r))
    for j in range(r):
        s = M[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        L[j, j] = np.sqrt(s)
        for i in range(j + 1, r):
            s = M[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / L[j, j]
    z = np.zeros(r)
    for i in range(r):
        s = y[i]
        for k in range(i):
            s -= L[i, k] * z[k]
        z[i] = s / L[i, i]
    x = np.zeros(r)
    for i in range(r - 1, -1, -1):
        s = z[i]
        for k in range(i + 1, r):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]
    return x


@njit(cache=True)
def _gram_factor(A):
    """F (n x r) with A^T A = F F^T, by pivoted Cholesky (see the module docstring)."""
    n = A.shape[1]
    G = _transposed_times_matrix(A, A)
    largest = 0.0
    for i in range(n):
        largest = max(largest, G[i, i])
    F = np.zeros((n, n))
    residual = G.copy()
    r = 0
    for _ in range(n):
        p, best = -1, RANK_TOL * largest
        for i in range(n):
            if residual[i, i] > best:
                p, best = i, residual[i, i]
        if p < 0:
            break
        pivot = np.sqrt(residual[p, p])
        for i in range(n):
            F[i, r] = residual[i, p] / pivot
        for i in range(n):
            for j in range(n):
                residual[i, j] -= F[i, r] * F[j, r]
        r += 1
    return F[:, :r].copy()


@njit(cache=True)
def _transposed_times(A, v):
    """A^T v, summed in row order (the same bits on every machine)."""
    m, n = A.shape
    out = np.zeros(n)
    for i in range(n):
        s = 0.0
        for k in range(m):
            s += A[k, i] * v[k]
        out[i] = s
    return out


@njit(cache=True)
def _transposed_times_matrix(A, B):
    """A^T B, column by column."""
    out = np.zeros((A.shape[1], B.shape[1]))
    for j in range(B.shape[1]):
        out[:, j] = _transposed_times(A, B[:, j])
    return out


@njit(cache=True)
def min_norm_lstsq(A, b):
    """x = A+ b: the least-squares solution of A x = b of smallest norm."""
    F = _gram_factor(A)
    M = _transposed_times_matrix(F, F)
    y = _transposed_times(F, _transposed_times(A, b))
    w = _cholesky_solve(M, _cholesky_solve(M, y))
    return _transposed_times(F.T, w)  # F w
