"""The block-implicit steady scheme (time/block.py, euler/jacobian.py).

References: the Jacobian against central finite differences of the whole first-order
residual (residual.py, order 1) along random directions, a second method that shares
no assembly code with the face blocks; the block Gauss–Seidel solve against a direct
sparse solve of the same system; the converged flows against LU-SGS's on the same mesh
and against exact solutions (uniform flow; the oblique shock of tests/test_cfd_wedge.py).
"""

import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from jettison.services.cfd.euler.gas import FreeStream, free_stream_from_flow, primitive_to_conservative
from jettison.services.cfd.euler.loads import wall_pressure
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.boxmesh import box_mesh, carve
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.raw import Patch
from jettison.services.cfd.settings import OperatorSettings, SteadySettings
from jettison.services.cfd.time.block import BlockImplicitUpdate
from jettison.services.cfd.time.steady import SteadySolver

SUBSONIC = {"mach": 0.8, "pressure": 4728.9, "temperature": 217.65, "gamma": 1.4,
            "gas_constant": 287.053, "direction_world": [1.0, 0.3, -0.2]}
SIDES = ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")


def _box_with_body(n=6):
    """Jittered box: far field on five sides, a symmetry plane at z = 0, a carved wall
    body in the middle: every boundary kind the Jacobian linearises."""
    patches = {s: Patch(s, "farfield") for s in SIDES}
    patches["zmin"] = Patch("zmin", "symmetry")
    raw = box_mesh((n, n, n), patches=patches, jitter=0.2)
    mesh0 = build_fv_mesh(raw)
    inside = np.zeros(mesh0.n_cells, bool)
    inside[mesh0.raw_tet] = np.all(np.abs(mesh0.cell_centroid - 0.5) < 0.26, axis=1)
    return build_fv_mesh(carve(raw, inside, Patch("body", "wall", "body")))


def _disturbed_state(mesh, fs, rng, amplitude=0.2):
    W = np.tile(fs.primitive(), (mesh.n_cells, 1)) * (1.0 + amplitude * rng.uniform(-1, 1, (mesh.n_cells, 5)))
    U = np.zeros_like(W)
    primitive_to_conservative(W, fs.gamma, U)
    return U


def _jacobian_matrix(mesh, jac, sigma):
    """sigma I + dR1/dU as a sparse (5M, 5M) matrix, assembled from the face blocks
    by the rule of euler/jacobian.py."""
    rows, cols, vals = [], [], []
    r5, c5 = np.meshgrid(np.arange(5), np.arange(5), indexing="ij")

    def add(i, j, block):
        rows.append((5 * i + r5).ravel())
        cols.append((5 * j + c5).ravel())
        vals.append(block.ravel())

    for c in range(mesh.n_cells):
        add(c, c, sigma[c] * np.eye(5))
    for f in range(mesh.n_faces):
        o = mesh.face_owner[f]
        add(o, o, jac[f, 0])
        if f < mesh.n_interior:
            n = mesh.face_neighbour[f]
            add(o, n, jac[f, 1])
            add(n, n, -jac[f, 1])
            add(n, o, -jac[f, 0])
    m = 5 * mesh.n_cells
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(m, m))


@pytest.mark.parametrize("flux", ["hllc", "roe"])
def test_block_jacobian_matches_finite_differences_of_the_first_order_residual(flux):
    """J v from the face blocks equals (R1(U + e v) - R1(U - e v)) / 2e on a disturbed
    subsonic state with moving faces, walls, symmetry and far field. The blocks are
    one-sided differences with steps 1e-7 of each variable's size, so they agree to
    about 1e-7 of each variable's largest entry; 1e-5 leaves room for the flux's
    curvature and never hides a wrong block (a missing boundary term or sign is O(1))."""
    rng = np.random.default_rng(1)
    mesh = _box_with_body()
    fs = free_stream_from_flow(SUBSONIC)
    U = _disturbed_state(mesh, fs, rng)
    op = SpatialOperator(mesh, fs, OperatorSettings(flux=flux, order=1))
    op.face_vgn[:] = rng.uniform(-20.0, 20.0, mesh.n_faces)
    update = BlockImplicitUpdate(op, sweeps=1, max_change=0.5)
    update.jacobians(U)
    J = _jacobian_matrix(mesh, update.jac, np.zeros(mesh.n_cells))
    for _ in range(2):
        v = rng.normal(size=U.shape) * np.abs(U).mean(axis=0)
        e = 1e-6
        plus, minus = np.zeros_like(U), np.zeros_like(U)
        op.residual(U + e * v, plus, order=1)
        op.residual(U - e * v, minus, order=1)
        reference = (plus - minus) / (2.0 * e)
        Jv = (J @ v.ravel()).reshape(U.shape)
        scale = np.abs(reference).max(axis=0)
        assert np.all(np.abs(Jv - reference).max(axis=0) < 1e-5 * scale)


def test_block_gauss_seidel_converges_to_the_direct_solution():
    """Many symmetric block Gauss–Seidel passes solve (sigma I + J) dU = -R: against
    scipy's sparse LU of the same matrix, to 1e-10 relative (the passes converge
    geometrically; 40 of them at CFL 10 leave round-off)."""
    rng = np.random.default_rng(2)
    mesh = _box_with_body()
    fs = free_stream_from_flow(SUBSONIC)
    U = _disturbed_state(mesh, fs, rng, amplitude=0.05)
    op = SpatialOperator(mesh, fs, OperatorSettings(order=1))
    R = np.zeros_like(U)
    op.residual(U, R)
    update = BlockImplicitUpdate(op, sweeps=40, max_change=0.5)
    sigma = op.spectral / 10.0
    dU = update.solve(U, R, sigma)
    direct = spla.spsolve(_jacobian_matrix(mesh, update.jac, sigma).tocsc(), -R.ravel()).reshape(U.shape)
    assert np.all(np.abs(dU - direct).max(axis=0) < 1e-10 * np.abs(direct).max(axis=0))


def test_block_scheme_keeps_the_free_stream():
    """Uniform flow is an exact solution (closed cells, far field returning the free
    stream): 20 block iterations, second order, oblique supersonic stream on a
    jittered box, leave U unchanged to 1e-12 of each variable's scale."""
    raw = box_mesh((8, 8, 8), patches={s: Patch(s, "farfield") for s in SIDES}, jitter=0.2, seed=3)
    mesh = build_fv_mesh(raw)
    fs = free_stream_from_flow({**SUBSONIC, "mach": 1.6})
    op = SpatialOperator(mesh, fs)
    U = np.tile(fs.conservative(), (mesh.n_cells, 1))
    SteadySolver(op, SteadySettings(scheme="block", iterations=20)).solve(U)
    scale = np.abs(fs.conservative()) + fs.density * fs.speed
    assert np.all(np.abs(U - fs.conservative()).max(axis=0) < 1e-12 * scale)


MACH, THETA, GAMMA = 2.0, np.radians(10.0), 1.4
CORNER, LENGTH, HEIGHT = 0.2, 1.0, 0.9


def _ramp(points):
    x, y, z = points.T
    floor = np.where(x > CORNER, (x - CORNER) * np.tan(THETA), 0.0)
    return np.column_stack([x, floor + y * (HEIGHT - floor) / HEIGHT, z])


def _ramp_solve(scheme, nx=40, ny=34, sweep_blocks=1):
    """The 10° compression ramp of tests/test_cfd_wedge.py on a coarser mesh, second
    order HLLC + Venkatakrishnan (K = 5), to 6 orders."""
    patches = {side: Patch(side, "farfield") for side in ("xmin", "xmax", "ymax")}
    patches["ymin"] = Patch("ramp", "wall", "ramp")
    raw = box_mesh((nx, ny, 1), (LENGTH, HEIGHT, LENGTH / nx), patches=patches, mapping=_ramp, jitter=0.1)
    mesh = build_fv_mesh(raw)
    fs = FreeStream(1.0, np.array([MACH * np.sqrt(GAMMA), 0.0, 0.0]), 1.0, GAMMA, 1.0)
    op = SpatialOperator(mesh, fs, OperatorSettings(flux="hllc", limiter="venkatakrishnan", venkat_k=5.0))
    U = np.tile(fs.conservative(), (mesh.n_cells, 1))
    settings = dataclasses.replace(SteadySettings(iterations=800, cfl=100.0), scheme=scheme,
                                   sweep_blocks=sweep_blocks)
    result = SteadySolver(op, settings).solve(U)
    walls = np.nonzero(mesh.face_kind == 0)[0]
    x = mesh.face_centroid[walls, 0]
    sel = walls[(x > 0.4) & (x < 0.9)]
    p = wall_pressure(mesh, op.face_flux)
    return result, np.sum(p[sel] * mesh.face_area[sel]) / np.sum(mesh.face_area[sel]), op.W.copy()


def test_a_drop_reached_at_first_order_does_not_end_the_solve():
    """residual_drop (1 order) below block_first_order_drop (2): the solve goes on past
    the first-order start-up and stops on a second-order residual, so that the answer
    is of the configured order (a first-order one would silently pass the drop)."""
    patches = {side: Patch(side, "farfield") for side in ("xmin", "xmax", "ymax")}
    patches["ymin"] = Patch("ramp", "wall", "ramp")
    raw = box_mesh((20, 16, 1), (LENGTH, HEIGHT, LENGTH / 20), patches=patches, mapping=_ramp, jitter=0.1)
    mesh = build_fv_mesh(raw)
    fs = FreeStream(1.0, np.array([MACH * np.sqrt(GAMMA), 0.0, 0.0]), 1.0, GAMMA, 1.0)
    op = SpatialOperator(mesh, fs, OperatorSettings(venkat_k=5.0))
    U = np.tile(fs.conservative(), (mesh.n_cells, 1))
    solver = SteadySolver(op, SteadySettings(scheme="block", iterations=400, residual_drop=1.0))
    result = solver.solve(U)
    assert result.residual_drop >= 1.0 and not solver.first_order_phase
    assert solver.second_order_from is not None and result.iterations >= solver.second_order_from


@pytest.mark.slow
def test_block_scheme_converges_the_oblique_shock_to_the_lusgs_answer():
    """Both schemes reach 6 orders, the block one in under half of LU-SGS's iterations
    (measured 146 against 386). Ramp pressure: both within 1 % of oblique-shock theory
    (p2/p1 = 1.7066, tests/test_cfd_wedge.py) and within 1e-4 of each other: at
    6 orders the two fixed points differ only by the residual left and the limiter,
    frozen at different moments, which K = 5 keeps off the ramp (measured 1e-6)."""
    lusgs, p_lusgs, W_lusgs = _ramp_solve("lusgs")
    block, p_block, W_block = _ramp_solve("block")
    assert lusgs.residual_drop >= 6.0 and block.residual_drop >= 6.0
    assert block.iterations < lusgs.iterations / 2, (block.iterations, lusgs.iterations)
    ratio = 1.7066
    assert abs(p_lusgs - ratio) < 0.01 * ratio and abs(p_block - ratio) < 0.01 * ratio
    assert abs(p_block - p_lusgs) < 1e-4 * p_lusgs, (p_block, p_lusgs)


def test_block_dual_time_sub_iterations_reach_the_lusgs_step_solution():
    """dual_scheme = "block": the sub-iterations solve the same R*(U) = 0, so one Sod
    step (BDF1, dt 5 times the explicit one) iterated far past convergence must give
    LU-SGS's U^{n+1} to what the remaining residual allows (1e-9 of the state); to the
    usual 3-order drop the block sub-iterations need fewer passes than LU-SGS's."""
    from test_cfd_sod import DT_DUAL, _sod_setup

    from jettison.services.cfd.settings import DualTimeSettings
    from jettison.services.cfd.time.dual import DualTimeStepper

    converged, used = {}, {}
    for scheme in ("lusgs", "block"):
        mesh, op, U = _sod_setup(100)
        tight = DualTimeSettings(dual_drop=12.0, dual_subiterations=400, dual_cfl=20.0,
                                 dual_gradient_every=1, dual_scheme=scheme)
        DualTimeStepper(op, tight, DT_DUAL, U).step(U)
        converged[scheme] = U
        mesh, op, U = _sod_setup(100)
        usual = dataclasses.replace(tight, dual_drop=3.0, dual_subiterations=60)
        used[scheme] = DualTimeStepper(op, usual, DT_DUAL, U).step(U).subiterations
    assert np.abs(converged["block"] - converged["lusgs"]).max() < 1e-9
    assert used["block"] < used["lusgs"], used
