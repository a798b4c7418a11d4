"""The joint reactions' least-squares solver (services/dynamics/min_norm.py) against
LAPACK's (np.linalg.lstsq, SVD-based) on the matrices reactions.py builds: one and two
spherical joints (two points: a rank-deficient 6 x 6, the pair's internal force
indeterminate), a weld-like joint with a couple, random arms and wrenches. Agreement to
1e-10 of the solution's size (both are backward stable on these well-conditioned
matrices; G = A^T A squares a condition number of about 10)."""

import numpy as np
import pytest

from jettison.services.dynamics.min_norm import min_norm_lstsq


def _cross(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _matrix(arms, couples):
    blocks = []
    for arm, couple in zip(arms, couples, strict=True):
        blocks.append(np.vstack([np.eye(3), _cross(arm)]))
        if couple:
            blocks.append(np.vstack([np.zeros((3, 3)), np.eye(3)]))
    return np.hstack(blocks)


@pytest.mark.parametrize("couples", [(False,), (False, False), (True,), (False, True), (False, False, False)])
def test_min_norm_solution_equals_lapack(couples):
    rng = np.random.default_rng(len(couples) + 7 * sum(couples))
    for _ in range(20):
        A = _matrix([rng.normal(0.0, 3.0, 3) for _ in couples], couples)
        b = rng.normal(0.0, 1e4, 6)
        expected = np.linalg.lstsq(A, b, rcond=None)[0]
        got = min_norm_lstsq(A, b)
        assert np.max(np.abs(got - expected)) <= 1e-10 * np.max(np.abs(expected))


def test_two_points_split_the_indeterminate_pair_evenly():
    """Two spherical joints at arms +-a along x, a pure force F along x on the body: any
    f1 + f2 = F balances it, the minimum norm one is f1 = f2 = F/2."""
    a = np.array([2.0, 0.0, 0.0])
    A = _matrix([a, -a], (False, False))
    got = min_norm_lstsq(A, np.array([100.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
    assert np.allclose(got, [50.0, 0.0, 0.0, 50.0, 0.0, 0.0], rtol=0, atol=1e-12)
