"""The sequential implicit sweeps shared by threads (time/shared_sweeps.py, threads/gate.py).

References: the sequential sweep itself (one block, one thread), which the shared
sweeps must reproduce to the last bit on any number of threads and shares, including
more shares than threads (the gate then lets one thread sweep alone); the gate's
stated outcomes; the partition's stated properties.
"""

from __future__ import annotations

import time

import numba
import numpy as np
from numba import njit, prange
from test_cfd_block import SUBSONIC, _disturbed_state

from jettison.services.cfd.euler.gas import free_stream_from_flow
from jettison.services.cfd.euler.jacobian import face_jacobians
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.boxmesh import box_mesh
from jettison.services.cfd.mesh.cell_order import transverse_axis
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.raw import Patch
from jettison.services.cfd.settings import OperatorSettings
from jettison.services.cfd.threads.gate import (
    GATE_SIZE,
    PARALLEL,
    SOLO,
    STANDBY,
    enter,
    new_gate,
    new_progress,
)
from jettison.services.cfd.time.block import block_gauss_seidel, block_gauss_seidel_shared, factor_diagonal
from jettison.services.cfd.time.lusgs import lusgs_shared_sweeps, lusgs_sweeps
from jettison.services.cfd.time.shared_sweeps import (
    BIN_CELLS,
    RETIME_EVERY,
    SharedSweepWork,
    shares_of,
    sweep_shares,
)
from jettison.services.cfd.time.sweep_blocks import sweep_blocks

DIRECTION = np.array([1.0, 0.3, -0.2]) / np.linalg.norm([1.0, 0.3, -0.2])


def _case():
    """A jittered box of 8640 tets (several runs of BIN_CELLS), far field and a symmetry
    plane, a disturbed subsonic state and its second-order residual."""
    patches = {s: Patch(s, "farfield") for s in ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")}
    patches["zmin"] = Patch("zmin", "symmetry")
    raw = box_mesh((16, 10, 9), (4.0, 2.0, 1.5), patches=patches, jitter=0.2, seed=3)
    mesh = build_fv_mesh(raw, order_along=DIRECTION)
    fs = free_stream_from_flow(SUBSONIC)
    U = _disturbed_state(mesh, fs, np.random.default_rng(7), amplitude=0.05)
    op = SpatialOperator(mesh, fs, OperatorSettings())
    R = np.zeros_like(U)
    op.residual(U, R)
    return op, U, R


def _shares(mesh, n_shares):
    """sweep_shares' shares, or for n_shares = "uneven" two shares drawn at random, one
    with a tenth of the cells: its thread runs ahead of the other and must wait for it
    at almost every cell whose upstream neighbour is the other's."""
    if n_shares != "uneven":
        return sweep_shares(mesh.cell_centroid, DIRECTION, n_shares)
    share_of = (np.random.default_rng(11).uniform(size=mesh.n_cells) < 0.1).astype(np.int64)
    return shares_of(share_of, 2, np.argsort(mesh.cell_centroid @ DIRECTION, kind="stable"))


def _lusgs(op, U, R, D, n_shares=None, alone=False):
    m = op.mesh
    geometry = (m.cell_neighbours, m.cell_faces, m.cell_face_sign, m.face_normal, m.face_area,
                op.face_lambda, op.face_vgn, 1.0, op.gamma)
    dU = np.zeros_like(U)
    if n_shares is None:  # the sequential sweep: one block
        k = sweep_blocks(m.cell_centroid, DIRECTION, 1)
        lusgs_sweeps(k.order, k.start, k.block_of, k.rank, U, R, D, *geometry, dU, np.zeros_like(U))
        return dU
    k = _shares(m, n_shares)
    lusgs_shared_sweeps(k.cells, k.start, k.slot, k.share_of, k.rank, k.streamwise, alone, new_gate(),
                        new_progress(k.n_shares), U, R, D, *geometry, np.zeros_like(U), dU)
    return dU


def _block_gs(op, U, R, sigma, n_shares=None, alone=False, sweeps=2):
    m = op.mesh
    jac = np.zeros((m.n_faces, 2, 5, 5))
    face_jacobians(op.flux_id, U, m.face_owner, m.face_neighbour, m.face_normal, m.face_area, m.face_kind,
                   op.face_vgn, m.n_interior, op.winf, op.gamma, jac)
    D, pivot = np.zeros((m.n_cells, 5, 5)), np.zeros((m.n_cells, 5), np.int64)
    factor_diagonal(jac, sigma, m.cell_faces, m.cell_face_sign, D, pivot)
    system = (R, jac, D, pivot, m.cell_neighbours, m.cell_faces, m.cell_face_sign, sweeps)
    dU = np.zeros_like(U)
    if n_shares is None:
        k = sweep_blocks(m.cell_centroid, DIRECTION, 1)
        block_gauss_seidel(k.order, k.start, k.block_of, *system, dU, np.zeros_like(U))
        return dU
    k = _shares(m, n_shares)
    block_gauss_seidel_shared(k.cells, k.start, k.slot, k.share_of, k.rank, k.streamwise, alone, new_gate(),
                              new_progress(k.n_shares), *system, np.zeros_like(U), np.zeros_like(U), dU)
    return dU


def test_shared_sweeps_give_the_sequential_sweeps_bits():
    """Shares swept by as many threads (2: even, and uneven at random, where a thread that
    did not wait would read neighbours not yet swept), by fewer threads than shares (3 on
    2: one sweeps alone after the gate's wait), and alone by request: the sequential LU-SGS pair
    and block Gauss–Seidel (two symmetric passes), bit for bit."""
    assert numba.config.NUMBA_NUM_THREADS >= 2, "the CI machine has at least two cores; this test needs them"
    op, U, R = _case()
    D = op.spectral * (1.0 / 1000.0 + 0.5) + 1.5 * op.mesh.cell_volume / 1e-3
    sigma = op.spectral / 1000.0 + 1.5 * op.mesh.cell_volume / 1e-3
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(2)
        lusgs, block = _lusgs(op, U, R, D), _block_gs(op, U, R, sigma)
        assert np.abs(lusgs).max() > 0.0 and np.abs(block).max() > 0.0
        for n_shares, alone in ((2, False), ("uneven", False), (3, False), (2, True)):
            assert np.array_equal(_lusgs(op, U, R, D, n_shares, alone), lusgs), (n_shares, alone)
            assert np.array_equal(_block_gs(op, U, R, sigma, n_shares, alone), block), (n_shares, alone)
    finally:
        numba.set_num_threads(before)


@njit(parallel=True)
def _roles(parties, spins):
    gate, roles = np.zeros(GATE_SIZE, np.int64), np.full(parties, -1, np.int64)
    for p in prange(parties):
        roles[p] = enter(gate, parties, spins)
    return roles


def test_the_gate_lets_all_in_together_or_one_alone():
    """All parties running at once all go on in parallel; parties run in turn by one
    thread: the first goes alone once it has waited, the others stand by."""
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(2)
        assert list(_roles(2, 1 << 28)) == [PARALLEL, PARALLEL]
        numba.set_num_threads(1)
        assert list(_roles(3, 1000)) == [SOLO, STANDBY, STANDBY]
    finally:
        numba.set_num_threads(before)


def test_shares_split_each_stretch_of_the_flow_evenly_across_it():
    rng = np.random.default_rng(1)
    x = rng.uniform(0.0, 1.0, (3 * BIN_CELLS + 100, 3)) * [10.0, 4.0, 1.0]  # widest across in y
    direction = np.array([1.0, 0.0, 0.0])
    shares = sweep_shares(x, direction, 3)
    axis = transverse_axis(x, direction)
    assert abs(abs(axis[1]) - 1.0) < 1e-2
    assert np.array_equal(shares.slot[shares.cells], np.arange(x.shape[0]))
    assert np.array_equal(shares.streamwise, np.argsort(x[:, 0], kind="stable"))
    for t in range(3):
        cells = shares.cells[shares.start[t]:shares.start[t + 1]]
        assert np.all(shares.share_of[cells] == t)
        assert np.all(np.diff(shares.rank[cells]) > 0)  # upstream first
    for first in range(0, x.shape[0], BIN_CELLS):
        run = shares.streamwise[first:first + BIN_CELLS]
        counts = np.bincount(shares.share_of[run], minlength=3)
        assert counts.max() - counts.min() <= 1
        across = [x[run[shares.share_of[run] == t]] @ axis for t in range(3)]
        assert across[0].max() <= across[1].min() and across[1].max() <= across[2].min()


def test_the_faster_way_is_taken_shared_or_alone():
    """SharedSweepWork.sweep times both ways and takes the faster until it times them
    again; a run that is slower shared (threads waiting for partners off their cores)
    goes alone, one that is faster shared stays shared."""
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(2)
        x = np.random.default_rng(2).uniform(size=(5000, 3))
        for slow_way in (False, True):
            work = SharedSweepWork(x, np.array([1.0, 0.0, 0.0]))
            ways = []

            def run(alone, ways=ways, slow_way=slow_way):
                ways.append(alone)
                time.sleep(0.02 if alone == slow_way else 0.001)

            for _ in range(RETIME_EVERY + 3):
                work.sweep(run)
            assert ways[1:3] == [False, True]  # timed: shared, then alone
            assert set(ways[3:RETIME_EVERY]) == {not slow_way}
            assert ways[RETIME_EVERY + 1:] == [False, True]  # timed again
        numba.set_num_threads(1)  # fewer threads than shares: alone, untimed
        ways.clear()
        work.sweep(run)
        assert ways == [True]
    finally:
        numba.set_num_threads(before)
