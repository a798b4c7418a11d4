"""Quadrature rules on a tetrahedron, as barycentric points and weights (summing to 1).

Only rules with positive weights are offered: the cell average is then a convex
combination of point values, so it cannot leave their range (boundedness).
  "centroid"  1 point, exact for linear functions.
  "degree2"   4 points (a, b, b, b) and permutations, a = (5 + 3 sqrt 5)/20,
              b = (5 - sqrt 5)/20, weights 1/4: exact for quadratics.
"""

from __future__ import annotations

import numpy as np

from ..errors import CfdInputError

_A = (5.0 + 3.0 * np.sqrt(5.0)) / 20.0
_B = (5.0 - np.sqrt(5.0)) / 20.0
RULES = {
    "centroid": (np.full((1, 4), 0.25), np.ones(1)),
    "degree2": (np.array([[_A, _B, _B, _B], [_B, _A, _B, _B], [_B, _B, _A, _B], [_B, _B, _B, _A]]),
                np.full(4, 0.25)),
}


def quadrature_rule(name: str) -> tuple[np.ndarray, np.ndarray]:
    """(barycentric points (Q, 4), weights (Q,))."""
    if name not in RULES:
        raise CfdInputError(f"transfer quadrature {name!r} is not one of {sorted(RULES)}")
    return RULES[name]


def quadrature_points(nodes: np.ndarray, tets: np.ndarray, name: str) -> tuple[np.ndarray, np.ndarray]:
    """World points (M*Q, 3), cell-major (cell c's points are rows c*Q .. c*Q+Q-1), and weights."""
    bary, weights = quadrature_rule(name)
    points = np.einsum("qk,mkx->mqx", bary, nodes[tets])
    return points.reshape(-1, 3), weights
