"""Implicit sweeps shared among threads by blocks of cells (time/sweep_blocks.py).

References: the partition's stated properties; the LU-SGS sweeps against a plain
Python transcription of the formulas in time/lusgs.py (sequential, and with the
blocks' rule: a neighbour in another block enters with the pass's starting value); the
blocked block Gauss–Seidel against a direct sparse solve; the same bits on one thread
and on two; and the oblique-shock ramp converging to the sequential sweeps' answer.
"""

from __future__ import annotations

from pathlib import Path

import numba
import numpy as np
import scipy.sparse.linalg as spla
from test_cfd_block import (
    SUBSONIC,
    _box_with_body,
    _disturbed_state,
    _jacobian_matrix,
    _ramp_solve,
)

from jettison.services.cfd.euler.gas import free_stream_from_flow
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.flux.euler import normal_flux
from jettison.services.cfd.mesh.cell_order import transverse_axis
from jettison.services.cfd.settings import OperatorSettings
from jettison.services.cfd.time.block import BlockImplicitUpdate
from jettison.services.cfd.time.implicit import ImplicitUpdate
from jettison.services.cfd.time.sweep_blocks import sweep_blocks


def test_blocks_are_equal_slabs_across_the_flow_each_swept_downstream():
    grid = np.meshgrid(np.arange(20.0), np.linspace(0.0, 4.0, 25), np.linspace(0.0, 1.0, 2), indexing="ij")
    rng = np.random.default_rng(0)
    x = np.column_stack([g.ravel() for g in grid])  # widest across the flow in y
    x[:, 0] += rng.uniform(0.0, 0.5, len(x))  # no ties in the streamwise order
    direction = np.array([1.0, 0.0, 0.0])
    assert abs(abs(transverse_axis(x, direction)[1]) - 1.0) < 1e-12
    blocks = sweep_blocks(x, direction, 6)
    counts = np.diff(blocks.start)
    assert counts.sum() == 1000 and counts.max() - counts.min() <= 1
    assert np.array_equal(np.sort(blocks.order), np.arange(1000))
    for b in range(6):
        cells = blocks.order[blocks.start[b]:blocks.start[b + 1]]
        assert np.all(blocks.block_of[cells] == b)
        assert np.all(np.diff(x[cells, 0]) >= 0.0)  # upstream first
    # Slabs: every cell of block b lies at y below every cell of block b + 1.
    y_of = [x[blocks.block_of == b, 1] for b in range(6)]
    assert all(y_of[b].max() <= y_of[b + 1].min() for b in range(5))
    assert np.array_equal(blocks.rank[np.argsort(x[:, 0], kind="stable")], np.arange(1000))
    single = sweep_blocks(x, direction, 1)
    assert np.array_equal(single.order, np.argsort(x[:, 0], kind="stable"))


def _reference_lusgs(update: ImplicitUpdate, U, R, D):
    """time/lusgs.py's formulas transcribed: forward then backward, neighbours across a
    block boundary at the pass's starting value (0 forward, dU* backward)."""
    op, m, k = update.op, update.op.mesh, update.blocks
    dU = np.zeros_like(U)
    for sweep in range(2):
        start = np.zeros_like(U) if sweep == 0 else dU.copy()
        for b in range(k.n_blocks):
            cells = k.order[k.start[b]:k.start[b + 1]]
            for i in (cells if sweep == 0 else cells[::-1]):
                acc = np.zeros(5)
                for s in range(4):
                    j = m.cell_neighbours[i, s]
                    if j < 0 or (k.rank[j] < k.rank[i]) != (sweep == 0):
                        continue
                    f, sign = m.cell_faces[i, s], m.cell_face_sign[i, s]
                    x = dU if k.block_of[j] == b else start
                    n = sign * m.face_normal[f]
                    args = (n[0], n[1], n[2], sign * op.face_vgn[f], op.gamma)
                    dF = np.array(normal_flux(*(U[j] + x[j]), *args)) - np.array(normal_flux(*U[j], *args))
                    acc += 0.5 * m.face_area[f] * (dF - update.omega * op.face_lambda[f] * x[j])
                dU[i] = (-R[i] - acc) / D[i] if sweep == 0 else dU[i] - acc / D[i]
    return dU


def _subsonic_case():
    rng = np.random.default_rng(4)
    mesh = _box_with_body(5)
    fs = free_stream_from_flow(SUBSONIC)
    U = _disturbed_state(mesh, fs, rng, amplitude=0.05)
    op = SpatialOperator(mesh, fs, OperatorSettings(order=1))
    R = np.zeros_like(U)
    op.residual(U, R)
    return op, U, R, op.spectral * (1.0 / 10.0 + 0.5)


def test_lusgs_sweeps_are_the_formulas_sequentially_and_by_blocks():
    op, U, R, D = _subsonic_case()
    for blocks in (1, 3):
        update = ImplicitUpdate(op, omega=1.0, max_change=0.5, blocks=blocks)
        reference = _reference_lusgs(update, U, R, D)
        update(U.copy(), R, D)
        scale = np.abs(reference).max(axis=0)
        assert np.all(np.abs(update.dU - reference).max(axis=0) <= 1e-12 * scale), blocks


def test_blocked_block_gauss_seidel_converges_to_the_direct_solution():
    """Gauss–Seidel inside 4 blocks, Jacobi between them: 60 passes at CFL 10 solve the
    same system as scipy's sparse LU, to 1e-10 relative."""
    op, U, R, _ = _subsonic_case()
    update = BlockImplicitUpdate(op, sweeps=60, max_change=0.5, blocks=4)
    sigma = op.spectral / 10.0
    dU = update.solve(U, R, sigma)
    direct = spla.spsolve(_jacobian_matrix(op.mesh, update.jac, sigma).tocsc(), -R.ravel()).reshape(U.shape)
    assert np.all(np.abs(dU - direct).max(axis=0) < 1e-10 * np.abs(direct).max(axis=0))


def test_the_sweeps_give_the_same_bits_on_one_thread_and_on_several():
    threads = numba.config.NUMBA_NUM_THREADS
    assert threads >= 2, "the CI machine has at least two cores; this test needs them"
    op, U, R, D = _subsonic_case()
    results = []
    before = numba.get_num_threads()
    try:
        for n in (1, threads):
            numba.set_num_threads(n)
            lusgs = ImplicitUpdate(op, omega=1.0, max_change=0.5, blocks=4)
            lusgs(U.copy(), R, D)
            block = BlockImplicitUpdate(op, sweeps=2, max_change=0.5, blocks=4)
            results.append((lusgs.dU.copy(), block.solve(U, R, op.spectral / 10.0).copy()))
    finally:
        numba.set_num_threads(before)
    assert all(np.array_equal(a, b) for a, b in zip(results[0], results[1], strict=True))


def test_the_ramp_converges_to_the_sequential_answer_with_blocks():
    """The 10° ramp (tests/test_cfd_block.py) to 6 orders, block scheme, 4 sweep blocks
    against 1: the same fixed point (the residual is the same; only the way to it
    changed), ramp pressure within 1e-4."""
    sequential, p_sequential, _ = _ramp_solve("block")
    blocked, p_blocked, _ = _ramp_solve("block", sweep_blocks=4)
    assert sequential.residual_drop >= 6.0 and blocked.residual_drop >= 6.0
    assert abs(p_blocked - p_sequential) < 1e-4 * p_sequential
    assert blocked.iterations <= 1.5 * sequential.iterations, (blocked.iterations, sequential.iterations)



def test_the_mesh_numbers_its_cells_in_the_sweep_order():
    """build_fv_mesh(sweep_blocks=B) numbers the cells block after block, upstream first
    inside each (so that a blocked sweep walks the arrays forward); B = 1 is the
    numbering it always had (the streamwise order alone)."""
    from jettison.services.cfd.mesh.boxmesh import box_mesh
    from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
    from jettison.services.cfd.mesh.raw import Patch

    raw = box_mesh((12, 8, 4), (3.0, 2.0, 1.0), patches={s: Patch(s, "farfield") for s in
                                                          ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")},
                   jitter=0.2, seed=5)
    direction = np.array([1.0, 0.0, 0.0])
    plain = build_fv_mesh(raw, order_along=direction)
    assert np.array_equal(plain.raw_tet, build_fv_mesh(raw, order_along=direction, sweep_blocks=1).raw_tet)
    assert np.all(np.diff(plain.cell_centroid @ direction) >= 0.0)
    blocked = build_fv_mesh(raw, order_along=direction, sweep_blocks=4)
    blocks = sweep_blocks(blocked.cell_centroid, direction, 4)
    assert np.all(np.diff(blocks.block_of) >= 0)  # block after block
    for b in range(4):
        x = blocked.cell_centroid[blocks.block_of == b] @ direction
        assert np.all(np.diff(x) >= 0.0)  # upstream first inside each
    assert np.array_equal(blocks.order, np.arange(blocked.n_cells))


def test_the_half_domains_two_blocks_are_its_mirror_halves():
    """config/verification/half-domain.toml sweeps in two blocks so that two threads
    share the sweeps;
    on its mirrored mesh (meshed on y >= 0, then mirrored) the cut falls on the mirror
    plane: one block is y < 0, the other y > 0, and the k-th cell of one block's sweep
    is the mirror image of the other's k-th, so the two sweeps are mirror images."""
    from scipy.spatial import cKDTree

    from jettison.scenario import load_scenario
    from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
    from jettison.services.cfd.mesh.generate import generate_mesh
    from jettison.services.cfd.settings import CfdSettings

    scenario = load_scenario(Path(__file__).resolve().parents[1] / "config" / "verification"
                             / "half-domain.toml")
    blocks_asked = CfdSettings.from_scenario(scenario).steady.sweep_blocks
    assert blocks_asked == 2
    direction = free_stream_from_flow(scenario["flow"]).velocity_world
    mesh = build_fv_mesh(generate_mesh(scenario, "draft"), order_along=direction, sweep_blocks=blocks_asked)
    blocks = sweep_blocks(mesh.cell_centroid, direction, blocks_asked)
    y = mesh.cell_centroid[:, 1]
    sides = [np.sign(y[blocks.block_of == b]) for b in range(2)]
    assert {float(sides[0][0]), float(sides[1][0])} == {-1.0, 1.0}
    assert all(np.all(s == s[0]) for s in sides)
    distance, mirror = cKDTree(mesh.cell_centroid).query(mesh.cell_centroid * [1.0, -1.0, 1.0])
    assert distance.max() < 1e-9
    place = np.empty(mesh.n_cells, np.int64)
    place[blocks.order] = np.arange(mesh.n_cells)
    first = blocks.order[:blocks.start[1]]
    assert np.array_equal(place[mirror[first]] - blocks.start[1], np.arange(first.size))
