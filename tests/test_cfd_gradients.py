"""Least-squares gradients (both stencils) and the exact wall pressure."""

import numpy as np
import pytest
from scipy.optimize import brentq

from jettison.services.cfd.euler.boundary import wall_pressure
from jettison.services.cfd.gradients.least_squares import adjugate3
from jettison.services.cfd.gradients.stencil import GradientStencil
from jettison.services.cfd.mesh.boxmesh import box_mesh
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh

GAMMA = 1.4


@pytest.fixture(scope="module")
def mesh():
    return build_fv_mesh(box_mesh((10, 6, 4), (1.0, 0.6, 0.4), jitter=0.25, seed=4))


@pytest.mark.parametrize("stencil", ["vertex", "face"])
def test_linear_fields_have_exact_gradients_away_from_the_boundary(mesh, stencil):
    """Least squares reproduces a linear field exactly (any stencil that spans space):
    interior cells' gradients equal the field's to round-off."""
    slope = np.array([[1.0, -2.0, 0.5], [0.3, 0.0, 4.0], [-1.0, 1.0, 1.0], [2.0, 2.0, -3.0],
                      [0.0, -0.7, 0.1]])
    W = 1.0 + mesh.cell_centroid @ slope.T
    g = GradientStencil(mesh, stencil)
    grad = np.zeros((mesh.n_cells, 5, 3))
    ghost = np.zeros((mesh.n_faces - mesh.n_interior, 5))
    g.gradients(W, ghost, grad)
    interior = np.all(mesh.cell_neighbours >= 0, axis=1)
    np.testing.assert_allclose(grad[interior], np.broadcast_to(slope, grad[interior].shape), atol=1e-9)


def test_vertex_stencil_is_every_cell_sharing_a_node(mesh):
    """Against a brute-force set intersection of node lists."""
    g = GradientStencil(mesh, "vertex")
    for c in (0, mesh.n_cells // 2, mesh.n_cells - 1):
        expected = {j for j in range(mesh.n_cells)
                    if j != c and set(mesh.tets[j]) & set(mesh.tets[c])}
        assert set(g.cells[g.offsets[c]:g.offsets[c + 1]]) == expected


def test_adjugate_over_determinant_is_the_inverse():
    """The 3x3 inverse both stencils share (least_squares.adjugate3), for a general
    (non-symmetric) matrix and a least-squares normal matrix sum w d d^T: A X = I and
    det A as numpy's LU gives it, to cond(A) eps (the accuracy of any inverse)."""
    rng = np.random.default_rng(3)
    d = rng.normal(size=(40, 3))
    w = 1.0 / (d * d).sum(axis=1)
    for a in (rng.normal(size=(3, 3)), np.einsum("k,ki,kj->ij", w, d, d)):
        *adjugate, det = adjugate3(*a.ravel())
        tolerance = 10.0 * np.linalg.cond(a) * np.finfo(float).eps
        np.testing.assert_allclose(a @ np.reshape(adjugate, (3, 3)) / det, np.eye(3), rtol=0, atol=tolerance)
        assert det == pytest.approx(np.linalg.det(a), rel=tolerance)


def _toro_pressure_function(p, rho, pk):
    """Toro (2009) eq. 4.6-4.7: the velocity jump across a shock or rarefaction to p."""
    a = np.sqrt(GAMMA * pk / rho)
    if p > pk:
        A, B = 2.0 / ((GAMMA + 1.0) * rho), (GAMMA - 1.0) / (GAMMA + 1.0) * pk
        return (p - pk) * np.sqrt(A / (p + B))
    return 2.0 * a / (GAMMA - 1.0) * ((p / pk) ** ((GAMMA - 1.0) / (2.0 * GAMMA)) - 1.0)


@pytest.mark.parametrize("q", [-300.0, -100.0, -1.0, 0.0, 5.0, 150.0, 600.0])
def test_wall_pressure_solves_the_mirror_riemann_problem(q):
    """The exact p* between a state moving at q into the wall and its mirror solves
    f(p*) = q (Toro's pressure function, root found independently by brentq)."""
    rho, p = 0.08, 4700.0
    n = np.array([0.6, 0.0, 0.8])
    u = q * n + np.array([0.8, 0.0, -0.6]) * 50.0  # a tangential part must not matter
    vgn = 20.0
    pstar = wall_pressure(rho, *(u + vgn * n), p, *n, vgn, GAMMA)
    expected = brentq(lambda x: _toro_pressure_function(x, rho, p) - q, 1e-9, 1e8, xtol=1e-10)
    assert pstar == pytest.approx(expected, rel=1e-9)


def test_wall_pressure_stays_positive_in_a_strong_expansion():
    """Flow leaving the wall faster than 2a/(gamma-1) opens a vacuum: p* = 0, never < 0
    (HLLC's linearised estimate p - rho a |q| is negative from |q| = a/gamma)."""
    rho, p = 0.08, 4700.0
    a = np.sqrt(GAMMA * p / rho)
    assert wall_pressure(rho, -0.9 * a, 0.0, 0.0, p, 1.0, 0.0, 0.0, 0.0, GAMMA) > 0.0
    assert wall_pressure(rho, -5.1 * a, 0.0, 0.0, p, 1.0, 0.0, 0.0, 0.0, GAMMA) == 0.0


def test_a_pickled_stencil_is_rebuilt_bit_for_bit_without_its_arrays(mesh):
    """A checkpoint pickles the CFD's operator: the stencil travels as its mesh alone (the
    vertex stencil's connectivity and weights were half a coupled checkpoint) and the
    rebuilt one holds the same arrays and gives the same gradients, on a moved mesh too."""
    import dataclasses
    import pickle

    moved = dataclasses.replace(mesh, cell_centroid=mesh.cell_centroid * 1.01)
    stencil = GradientStencil(mesh, "vertex")
    stencil.update_geometry(moved)
    again = pickle.loads(pickle.dumps(stencil))
    for name in ("offsets", "cells", "ghost_points", "inverse"):
        np.testing.assert_array_equal(getattr(again, name), getattr(stencil, name))
    stored = len(pickle.dumps(stencil)) - len(pickle.dumps(moved))
    assert stored < 1000 < stencil.inverse.nbytes + stencil.cells.nbytes
    rng = np.random.default_rng(3)
    W, ghost = rng.normal(size=(mesh.n_cells, 5)), rng.normal(size=(mesh.n_faces - mesh.n_interior, 5))
    grads = [np.zeros((mesh.n_cells, 5, 3)) for _ in range(2)]
    stencil.gradients(W, ghost, grads[0])
    again.gradients(W, ghost, grads[1])
    np.testing.assert_array_equal(grads[0], grads[1])


def test_first_gradients_on_a_moved_mesh_make_the_same_inverse_as_a_separate_pass(mesh):
    """A coupled step moves the mesh, then takes fresh gradients: they accumulate each
    cell's normal matrix in their own pass over the stencil. Reference: the same
    gradients with A^{-1} made first by its own kernel (reading `inverse`), bit for bit,
    and that A^{-1} against numpy's inverse of A assembled here from the stencil points."""
    import dataclasses

    rng = np.random.default_rng(5)
    moved = dataclasses.replace(mesh, cell_centroid=mesh.cell_centroid
                                + 0.01 * rng.normal(size=mesh.cell_centroid.shape))
    W, ghost = rng.normal(size=(mesh.n_cells, 5)), rng.normal(size=(mesh.n_faces - mesh.n_interior, 5))
    fused, separate = GradientStencil(mesh, "vertex"), GradientStencil(mesh, "vertex")
    grads = [np.zeros((mesh.n_cells, 5, 3)) for _ in range(2)]
    bounds = [(np.zeros((mesh.n_cells, 5)), np.zeros((mesh.n_cells, 5))) for _ in range(2)]
    fused.update_geometry(moved)
    fused.gradients(W, ghost, grads[0], *bounds[0])
    separate.update_geometry(moved)
    inverse = separate.inverse.copy()
    separate.gradients(W, ghost, grads[1], *bounds[1])
    np.testing.assert_array_equal(grads[0], grads[1])
    np.testing.assert_array_equal(bounds[0][0], bounds[1][0])
    np.testing.assert_array_equal(fused.inverse, inverse)
    xc, xg = moved.cell_centroid, separate.ghost_points
    for c in (0, mesh.n_cells // 3, mesh.n_cells - 1):
        points = [xc[j] for j in separate.cells[separate.offsets[c]:separate.offsets[c + 1]]]
        points += [xg[f - mesh.n_interior] for k, f in enumerate(mesh.cell_faces[c])
                   if mesh.cell_neighbours[c, k] < 0]
        d = np.array(points) - xc[c]
        a = np.einsum("k,ki,kj->ij", 1.0 / (d * d).sum(axis=1), d, d)
        exact = np.linalg.inv(a)
        np.testing.assert_allclose(inverse[c], exact, rtol=0,
                                   atol=10.0 * np.linalg.cond(a) * np.finfo(float).eps * np.abs(exact).max())
