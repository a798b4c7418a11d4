"""Sod's shock tube along a 3D tetrahedral channel against the exact Riemann solution.

Reference: the exact solution of the 1D Riemann problem (Toro, "Riemann Solvers and
Numerical Methods for Fluid Dynamics", ch. 4), computed here by Newton iteration on the
star pressure. Left (rho, u, p) = (1, 0, 1), right (0.125, 0, 0.1), gamma = 1.4, t = 0.2.
"""

import numpy as np
from scipy.optimize import brentq

from jettison.services.cfd.euler.gas import FreeStream, primitive_to_conservative
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.boxmesh import box_mesh
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.raw import Patch
from jettison.services.cfd.settings import DualTimeSettings, OperatorSettings
from jettison.services.cfd.time.dual import DualTimeStepper
from jettison.services.cfd.time.explicit import advance_explicit

GAMMA = 1.4
LEFT = (1.0, 0.0, 1.0)
RIGHT = (0.125, 0.0, 0.1)
T_END = 0.2
DT_DUAL = 2.0e-3  # s, dual time: 5 times the explicit step


def _pressure_function(p, rho, u, pk):
    """Toro's f_K(p): velocity change across the K wave (shock or rarefaction)."""
    a = np.sqrt(GAMMA * pk / rho)
    if p > pk:
        ak, bk = 2.0 / ((GAMMA + 1.0) * rho), (GAMMA - 1.0) / (GAMMA + 1.0) * pk
        return (p - pk) * np.sqrt(ak / (p + bk))
    return 2.0 * a / (GAMMA - 1.0) * ((p / pk) ** ((GAMMA - 1.0) / (2.0 * GAMMA)) - 1.0)


def exact_riemann(x, t, left=LEFT, right=RIGHT, x0=0.5):
    """Exact density, velocity, pressure at points x and time t (Toro ch. 4)."""
    rl, ul, pl = left
    rr, ur, pr = right
    g = GAMMA
    star = lambda p: _pressure_function(p, rl, ul, pl) + _pressure_function(p, rr, ur, pr) + ur - ul  # noqa: E731
    ps = brentq(star, 1e-8, 10.0 * max(pl, pr), xtol=1e-14)
    us = 0.5 * (ul + ur) + 0.5 * (_pressure_function(ps, rr, ur, pr) - _pressure_function(ps, rl, ul, pl))
    al, ar = np.sqrt(g * pl / rl), np.sqrt(g * pr / rr)
    s = (np.asarray(x) - x0) / t
    rho, u, p = np.empty_like(s), np.empty_like(s), np.empty_like(s)
    # Left rarefaction (ps < pl for Sod) and right shock (ps > pr).
    rls = rl * (ps / pl) ** (1.0 / g)
    als = al * (ps / pl) ** ((g - 1.0) / (2.0 * g))
    shl, stl = ul - al, us - als
    rrs = rr * ((ps / pr + (g - 1.0) / (g + 1.0)) / ((g - 1.0) / (g + 1.0) * ps / pr + 1.0))
    sr = ur + ar * np.sqrt((g + 1.0) / (2.0 * g) * ps / pr + (g - 1.0) / (2.0 * g))
    for i, si in enumerate(s):
        if si < shl:
            rho[i], u[i], p[i] = rl, ul, pl
        elif si < stl:
            ui = 2.0 / (g + 1.0) * (al + (g - 1.0) / 2.0 * ul + si)
            c = 2.0 / (g + 1.0) + (g - 1.0) / ((g + 1.0) * al) * (ul - si)
            rho[i], u[i], p[i] = rl * c ** (2.0 / (g - 1.0)), ui, pl * c ** (2.0 * g / (g - 1.0))
        elif si < us:
            rho[i], u[i], p[i] = rls, us, ps
        elif si < sr:
            rho[i], u[i], p[i] = rrs, us, ps
        else:
            rho[i], u[i], p[i] = rr, ur, pr
    return rho, u, p


def _sod_setup(nx, flux="hllc", order=2):
    walls = {"xmin": Patch("xmin", "wall", "tube"), "xmax": Patch("xmax", "wall", "tube")}
    h = 1.0 / nx
    raw = box_mesh((nx, 1, 1), (1.0, h, h), patches=walls)
    mesh = build_fv_mesh(raw)
    fs = FreeStream(1.0, np.zeros(3), 1.0, GAMMA, 1.0)
    op = SpatialOperator(mesh, fs, OperatorSettings(flux=flux, limiter="venkatakrishnan", venkat_k=1.0,
                                                  order=order))
    x = mesh.cell_centroid[:, 0]
    W = np.zeros((mesh.n_cells, 5))
    W[:, 0] = np.where(x < 0.5, LEFT[0], RIGHT[0])
    W[:, 4] = np.where(x < 0.5, LEFT[2], RIGHT[2])
    U = np.zeros_like(W)
    primitive_to_conservative(W, GAMMA, U)
    return mesh, op, U


def _l1_density_error(mesh, U):
    rho_exact, _, _ = exact_riemann(mesh.cell_centroid[:, 0], T_END)
    return float(np.sum(np.abs(U[:, 0] - rho_exact) * mesh.cell_volume) / np.sum(mesh.cell_volume))


def test_exact_riemann_star_state():
    """Toro's table 4.2 gives p* = 0.30313, u* = 0.92745 for Sod's problem."""
    rho, u, p = exact_riemann(np.array([0.5 + 0.1 * T_END]), T_END)
    assert abs(p[0] - 0.30313) < 1e-5 and abs(u[0] - 0.92745) < 1e-5


def test_sod_explicit_hllc_and_roe_converge():
    """Second-order MUSCL/HLLC, SSP-RK3 at CFL 0.9 of the cell bound V / sum(lambda A),
    on 100 and 200 cells: L1(rho) error below 0.9 h and falls.

    A shock-capturing scheme's L1 error at discontinuities is O(h): the shock (jump
    0.14) and contact (jump 0.16) are smeared over a few cells each, the rarefaction is
    resolved to second order; that sums to about 0.6 to 0.8 h for a limited
    second-order scheme (measured 0.66 h at 100 cells, 0.78 h at 200), while the
    first-order scheme gives 1.2 h: the 0.9 h bound separates the two. Roe with the
    entropy fix must satisfy the same bound.
    """
    errors = {}
    for nx in (100, 200):
        mesh, op, U = _sod_setup(nx)
        advance_explicit(op, U, T_END, cfl=0.9)
        errors[nx] = _l1_density_error(mesh, U)
        assert errors[nx] < 0.9 / nx, errors
    assert errors[200] < 0.75 * errors[100], errors
    mesh, op, U = _sod_setup(100, flux="roe")
    advance_explicit(op, U, T_END, cfl=0.9)
    assert _l1_density_error(mesh, U) < 0.9 / 100


def test_sod_dual_time_bdf2():
    """Dual time stepping (BDF2, LU-SGS sub-iterations to a 3-order drop) with a physical
    step 5 times the explicit one (acoustic CFL about 0.45 on the cell length h) on 100
    cells meets the explicit scheme's L1(rho) bound (0.9 h): the BDF2 error O(dt^2) is
    small against the O(h) capture error (measured 0.67 h; explicit 0.66 h)."""
    mesh, op, U = _sod_setup(100)
    settings = DualTimeSettings(dual_drop=3.0, dual_subiterations=60, dual_cfl=20.0, dual_gradient_every=1)
    stepper = DualTimeStepper(op, settings, DT_DUAL, U)
    for _ in range(int(round(T_END / DT_DUAL))):
        stats = stepper.step(U)
        assert stats.drop >= settings.dual_drop, stats  # solved to the drop, not stopped by the cap
    err = _l1_density_error(mesh, U)
    assert err < 0.9 / 100, err


def test_lagged_gradients_reach_the_same_step_solution():
    """Reference: the sub-iterations solve R*(U) = 0; with gradients and limiter
    recomputed only every second sub-iteration (gradient_every = 2) the fixed point is
    the same, because at a fixed point the lagged gradients are the current ones. Both
    steppers, iterated far past convergence on the same Sod step, must agree to
    what the remaining residual allows (1e-9 of the state), while a step solved only
    to the usual 3-order drop differs by more (so the comparison can fail)."""
    converged = {}
    for every in (1, 2):
        mesh, op, U = _sod_setup(100)
        settings = DualTimeSettings(dual_drop=12.0, dual_subiterations=400, dual_cfl=20.0,
                                    dual_gradient_every=every)
        DualTimeStepper(op, settings, DT_DUAL, U).step(U)
        converged[every] = U
    assert np.abs(converged[2] - converged[1]).max() < 1e-9
    mesh, op, U = _sod_setup(100)
    usual = DualTimeSettings(dual_drop=3.0, dual_subiterations=60, dual_cfl=20.0, dual_gradient_every=2)
    DualTimeStepper(op, usual, DT_DUAL, U).step(U)
    assert np.abs(U - converged[1]).max() > 1e-7


def test_after_a_step_the_boundary_fluxes_are_those_of_the_new_state():
    """Reference: the loads come from the boundary face fluxes the operator holds after a
    step. After the last sub-iteration's update the stepper evaluates them once more, so
    they must equal a fresh evaluation at U^{n+1} exactly: at first order (no gradients)
    a fresh residual's, at second order one with the step's lagged gradients; without it
    they would be one update old (which the interior faces, not evaluated again, are)."""
    for order, every in ((1, 1), (2, 5)):
        mesh, op, U = _sod_setup(100, order=order)
        settings = DualTimeSettings(dual_drop=12.0, dual_subiterations=3, dual_cfl=50.0,
                                    dual_gradient_every=every)
        stepper = DualTimeStepper(op, settings, DT_DUAL, U)
        assert stepper.step(U).subiterations == 3
        boundary = slice(mesh.n_interior, mesh.n_faces)
        after_step = op.face_flux.copy()
        op.residual(U, np.zeros_like(U), lagged_gradients=order == 2)
        assert np.array_equal(after_step[boundary], op.face_flux[boundary])
        assert not np.array_equal(after_step[:mesh.n_interior], op.face_flux[:mesh.n_interior])
