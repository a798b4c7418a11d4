"""3-vector and 3x3 products summed in a fixed order, in Python floats.

numpy's `@`, `dot` and `linalg.norm` of small arrays go to BLAS (OpenBLAS), which picks
its kernel for the CPU at run time: the same product can differ in its last bit from one
machine to another, and a coupled run carries such a bit through its remeshes to a few
tenths of a percent of its answer (docs/verification.md, "Even the last bit"). These
give IEEE doubles summed left to right, the same on any machine, at about numpy's cost
for arrays this small.
"""

from __future__ import annotations

import math

import numpy as np


def dot3(a, b) -> float:
    """a . b of two 3-vectors."""
    (a0, a1, a2), (b0, b1, b2) = np.asarray(a, float).tolist(), np.asarray(b, float).tolist()
    return a0 * b0 + a1 * b1 + a2 * b2


def norm(a) -> float:
    """|a| of a vector of any length, summed in order."""
    return math.sqrt(sum(x * x for x in np.asarray(a, float).tolist()))


def mat_vec(m, x) -> np.ndarray:
    """M x for a 3x3 M and a 3-vector x."""
    (x0, x1, x2) = np.asarray(x, float).tolist()
    return np.array([r0 * x0 + r1 * x1 + r2 * x2 for r0, r1, r2 in np.asarray(m, float).tolist()])


def mat_t_vec(m, x) -> np.ndarray:
    """M^T x for a 3x3 M and a 3-vector x."""
    (x0, x1, x2) = np.asarray(x, float).tolist()
    (a, b, c) = np.asarray(m, float).tolist()
    return np.array([a[k] * x0 + b[k] * x1 + c[k] * x2 for k in range(3)])


def mat_mat(a, b) -> np.ndarray:
    """A B of two 3x3 matrices."""
    rows, cols = np.asarray(a, float).tolist(), np.asarray(b, float).T.tolist()
    return np.array([[r[0] * c[0] + r[1] * c[1] + r[2] * c[2] for c in cols] for r in rows])


def mat_t_mat(a, b) -> np.ndarray:
    """A^T B of two 3x3 matrices."""
    return mat_mat(np.asarray(a, float).T, b)
