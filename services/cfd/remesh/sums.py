"""Sums over cells that give the same bits on any machine and with any thread count.

numpy's `volume @ U` calls BLAS (OpenBLAS here), whose kernel is picked at run time for
the CPU and whose work is split among its threads: the same totals then differ in the
last bits from one machine, or one OPENBLAS_NUM_THREADS / OMP_NUM_THREADS, to another.
The remesh transfer's conservation correction is made of such totals, and the remesh
scatter (docs/verification.md) carries a last-bit change in the transferred flow to
0.1-0.7 % of the answer at 1.1 s, so a run would not repeat on another machine. These
kernels sum in a fixed order instead: blocks of BLOCK terms in index order, then the
block sums in order (the error of a pairwise sum, nearly: ~ sqrt(n/BLOCK + BLOCK) eps).
"""

from __future__ import annotations

import numpy as np
from numba import njit

BLOCK = 256


@njit(cache=True)
def ordered_sum(x: np.ndarray) -> float:
    """sum of x (n,) in the fixed order above."""
    total = 0.0
    for start in range(0, x.shape[0], BLOCK):
        part = 0.0
        for i in range(start, min(start + BLOCK, x.shape[0])):
            part += x[i]
        total += part
    return total


def weighted_totals(volume: np.ndarray, U: np.ndarray) -> np.ndarray:
    """sum_c volume[c] U[c, :] (nv,), each variable's products summed by ordered_sum."""
    return np.array([ordered_sum(volume * U[:, v]) for v in range(U.shape[1])])
