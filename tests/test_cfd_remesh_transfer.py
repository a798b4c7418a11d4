"""Solution transfer at a remesh (remesh/transfer.py), between unrelated jittered box meshes.

References: a linear field is its own linear reconstruction and the cell average of a
linear function is its centroid value, so the transfer with "linear" reconstruction is
exact to round-off; the conservation correction restores the old totals exactly
(round-off); a limited reconstruction and a positive-weight quadrature can only form
convex combinations of old values, so a discontinuous field gains no new extrema; a
transfer onto the same mesh must return the old averages.
"""

import numpy as np
import pytest

from jettison.services.cfd.mesh.boxmesh import box_mesh, carve
from jettison.services.cfd.mesh.farfield import FarField
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.raw import Patch
from jettison.services.cfd.remesh.transfer import transfer_solution

ROUND_OFF = 1e-12  # relative, sums over ~10^4 cells of O(1) values


@pytest.fixture(scope="module")
def meshes():
    old = build_fv_mesh(box_mesh((8, 7, 6), lengths=(1.0, 0.9, 0.8), jitter=0.2, seed=1))
    new = build_fv_mesh(box_mesh((10, 9, 7), lengths=(1.0, 0.9, 0.8), jitter=0.2, seed=2))
    return old, new


def linear_state(x):
    """(rho, rho u, rho v, rho w, E), linear in x, with rho > 0 and p > 0 throughout."""
    return np.stack([1.0 + 0.2 * x[:, 0] + 0.1 * x[:, 1], 0.3 * x[:, 2] - 0.1, 0.2 + 0.1 * x[:, 0],
                     -0.1 * x[:, 1], 3.0 + 0.5 * x[:, 0] - 0.2 * x[:, 2]], axis=1)


def smooth_state(x):
    """A smooth nonlinear state, so that the transfer is not exact."""
    rho = 1.0 + 0.3 * np.sin(4.0 * x[:, 0]) * np.cos(3.0 * x[:, 1])
    u = np.stack([0.5 + 0.2 * np.cos(5.0 * x[:, 2]), 0.1 * x[:, 0] ** 2, -0.2 * np.sin(3 * x[:, 1])], axis=1)
    p = 1.0 + 0.2 * np.cos(4.0 * x[:, 0] * x[:, 2])
    return np.column_stack([rho, rho[:, None] * u, p / 0.4 + 0.5 * rho * (u * u).sum(axis=1)])


def step_state(x):
    """Sod-like: (rho, p) = (1, 1) for x < 0.47, (0.125, 0.1) beyond; moving at u = 0.3."""
    left = x[:, 0] < 0.47
    rho = np.where(left, 1.0, 0.125)
    p = np.where(left, 1.0, 0.1)
    return np.column_stack([rho, 0.3 * rho, 0 * rho, 0 * rho, p / 0.4 + 0.5 * rho * 0.09])


def test_linear_field_is_transferred_exactly(meshes):
    old, new = meshes
    U, report = transfer_solution(old, linear_state(old.cell_centroid), new, reconstruction="linear")
    expected = linear_state(new.cell_centroid)
    assert np.abs(U - expected).max() <= ROUND_OFF * np.abs(expected).max()
    assert report.points_outside == 0


def test_totals_conserved_after_correction(meshes):
    """Before the correction the totals are off by the interpolation error; after it, round-off."""
    old, new = meshes
    U, report = transfer_solution(old, smooth_state(old.cell_centroid), new, reconstruction="limited")
    before, after = np.abs(report.relative_error_before), np.abs(report.relative_error_after)
    assert before.max() > 1e-8  # there was an error to correct
    assert after.max() <= ROUND_OFF
    # The corrected field is still close to the smooth one: second order, h ~ 0.1.
    assert np.abs(U - smooth_state(new.cell_centroid)).max() < 0.1


def test_discontinuity_stays_bounded(meshes):
    """Limited: every new value within the old [min, max] per variable, after the correction too.
    Unlimited linear reconstruction overshoots here, which is why "limited" is the default."""
    old, new = meshes
    U_old = step_state(old.cell_centroid)
    lo, hi = U_old.min(axis=0), U_old.max(axis=0)
    tol = 1e-14 * np.abs(U_old).max()
    U, report = transfer_solution(old, U_old, new, reconstruction="limited")
    assert np.all(U >= lo - tol) and np.all(U <= hi + tol)
    assert np.abs(report.relative_error_after).max() <= ROUND_OFF
    U_lin, _ = transfer_solution(old, U_old, new, reconstruction="linear", conserve=False)
    assert U_lin[:, 0].max() > hi[0] + 1e-3 or U_lin[:, 0].min() < lo[0] - 1e-3


def test_same_mesh_returns_the_old_averages(meshes):
    """The quadrature of a cell's own linear reconstruction is its average (exact rule)."""
    old, _ = meshes
    U_old = smooth_state(old.cell_centroid)
    U, _ = transfer_solution(old, U_old, old, reconstruction="limited")
    assert np.abs(U - U_old).max() <= ROUND_OFF * np.abs(U_old).max()


def test_free_stream_with_a_differently_faceted_hole():
    """Two meshes of a box minus a ball-like hole carved at different resolutions: the
    domains differ (points fall outside the old mesh and are clamped). A uniform state
    stays uniform to round-off before the correction; the correction then shifts it by
    the relative volume change (the only way to keep the totals), and the totals match."""
    def holed(n, seed):
        raw = box_mesh((n, n, n), jitter=0.15, seed=seed)
        centre = raw.nodes[raw.tets].mean(axis=1)
        hole = np.linalg.norm(centre - 0.5, axis=1) < 0.2
        return build_fv_mesh(carve(raw, hole, Patch("ball", "wall", body="ball")))
    old, new = holed(12, 3), holed(15, 4)
    state = np.array([0.0757, 35.8, 0.0, 0.0, 20300.0])  # the standard free stream, SI
    U, report = transfer_solution(old, np.tile(state, (old.n_cells, 1)), new, conserve=False)
    assert report.points_outside > 0
    assert np.abs(U - state).max() <= ROUND_OFF * np.abs(state).max()
    U, report = transfer_solution(old, np.tile(state, (old.n_cells, 1)), new)
    assert np.abs(report.relative_error_after).max() <= ROUND_OFF
    ratio = report.volume_old_m3 / report.volume_new_m3
    assert np.allclose(U[:, [0, 1, 4]], state[[0, 1, 4]] * ratio, rtol=1e-12)


def test_a_grown_domain_adds_exactly_the_free_stream_it_was_filled_with():
    """Reference: a remesh in a grown far-field box (mesh/farfield.py) fills the new
    region from the nearest old cell and counts it as added. For a uniform state the
    added totals are state x (V_new - V_old) to round-off, the state stays uniform
    (the correction has nothing but round-off to put back), and without
    `old_domain` the same transfer would have squeezed the old totals into the larger
    volume, lowering the state by V_old / V_new (the contrast that makes the test bite)."""
    old = build_fv_mesh(box_mesh((8, 7, 6), lengths=(1.0, 0.9, 0.8), jitter=0.2, seed=1))
    new = build_fv_mesh(box_mesh((12, 7, 6), lengths=(1.5, 0.9, 0.8), jitter=0.2, seed=2))
    old_box = FarField(np.zeros(3), np.array([1.0, 0.9, 0.8]), 0.1, 0.1, 0.1)
    state = np.array([0.0757, 35.8, 0.0, 0.0, 20300.0])  # the standard free stream, SI
    U, report = transfer_solution(old, np.tile(state, (old.n_cells, 1)), new, old_domain=old_box)
    added_volume = report.volume_new_m3 - report.volume_old_m3
    assert added_volume == pytest.approx(0.5 * 0.9 * 0.8, rel=1e-12)
    assert np.allclose(report.totals_added, state * added_volume, rtol=1e-12, atol=0.0)
    assert np.abs(report.relative_error_after).max() <= ROUND_OFF
    assert np.abs(U - state).max() <= ROUND_OFF * np.abs(state).max()
    squeezed, _ = transfer_solution(old, np.tile(state, (old.n_cells, 1)), new)
    assert np.allclose(squeezed[:, 0], state[0] * report.volume_old_m3 / report.volume_new_m3, rtol=1e-9)
