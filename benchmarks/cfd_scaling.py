"""Threads and mesh size: what one coupled step of the CFD costs (benchmarks/cfd.py's part).

A coupled step is, per physical step, the operator's move onto the step's geometry
(least-squares weights, limiter scales) and the dual-time sub-iterations (residuals,
the implicit sweeps, the relaxed update): `step_ms` times exactly that, on the mesh at
rest (a step of DualTimeStepper plus SpatialOperator.move_to), from a partly converged
t0 flow, the fastest step of ROUNDS rounds over every configuration in turn. Measured
on 1 thread and on every thread, with sweep blocks on the mesh
numbered in blocks (as the solver numbers it then) and with the sequential sweeps
(sweep_blocks = 1, the baseline) on the same mesh numbered streamwise, so that the
speed-up from threads and the blocks' share of it come from one run. (Since 26
December the sequential sweeps run on every thread with the same bits,
time/shared_sweeps.py: benchmarks/coupled_step.py sets them against one thread's.)
"""

from __future__ import annotations

import dataclasses
import time

import numba
import numpy as np

from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.settings import CfdSettings
from jettison.services.cfd.time.dual import DualTimeStepper
from jettison.services.cfd.time.steady import SteadySolver

COUPLING_DT_S = 1.0e-3  # config/standard.toml
STEPS = 3  # timed steps per configuration and round (after one untimed, which compiles)
ROUNDS = 3  # rounds over every configuration in turn, so that a machine's drift falls on all


def start_flow(op: SpatialOperator, settings: CfdSettings, iterations: int) -> np.ndarray:
    """A t0 flow `iterations` steady iterations from the free stream (no loads stop)."""
    steady = dataclasses.replace(settings.steady, iterations=iterations, loads_tolerance=0.0)
    U = np.tile(op.free_stream.conservative(), (op.mesh.n_cells, 1))
    SteadySolver(op, steady).solve(U)
    return U


def step_ms(op: SpatialOperator, settings: CfdSettings, U0: np.ndarray, threads: int, blocks: int) -> float:
    """Wall ms of one coupled step's CFD kernels (see the module docstring), the fastest
    of STEPS: a mean let one slow step of a shared machine through (one setup measured
    twice came out 359 and 251 ms)."""
    numba.set_num_threads(threads)
    steady = dataclasses.replace(settings.steady, sweep_blocks=blocks)
    stepper = DualTimeStepper(op, settings.dual, COUPLING_DT_S, U0, steady)
    U = U0.copy()
    mesh, vgn = op.mesh, op.face_vgn.copy()

    used = []

    def one_step():
        op.move_to(mesh, vgn)
        used.append(stepper.step(U).subiterations)

    one_step()
    used.clear()
    fastest = np.inf
    for _ in range(STEPS):
        started = time.perf_counter()
        one_step()
        fastest = min(fastest, time.perf_counter() - started)
    if len(set(used)) != 1 or used[0] != settings.dual.dual_subiterations:
        print(f"  ({threads} threads, {blocks} blocks: sub-iterations per step {used})")
    return fastest * 1e3


def renumbered(U: np.ndarray, source, target) -> np.ndarray:
    """Cell averages on `source` in `target`'s numbering (two FVMeshes of one RawMesh)."""
    cell_of_tet = np.empty_like(source.raw_tet)
    cell_of_tet[source.raw_tet] = np.arange(source.n_cells)
    return U[cell_of_tet[target.raw_tet]]


def scaling(raw, op: SpatialOperator, settings: CfdSettings, U0: np.ndarray, blocks: int) -> dict:
    """step_ms on 1 and on all threads: `blocks` sweep blocks on op's mesh (numbered in
    those blocks, as the solver numbers it, mesh/cell_order.py) and the sequential sweeps
    (the baseline) on the same RawMesh numbered streamwise, from the same flow; restores
    the thread count."""
    most = numba.config.NUMBA_NUM_THREADS
    streamwise = build_fv_mesh(raw, order_along=op.free_stream.velocity_world, sweep_blocks=1)
    sequential_op = SpatialOperator(streamwise, op.free_stream, settings.operator)
    cases = (("sequential", 1, sequential_op, renumbered(U0, op.mesh, streamwise)),
             ("blocks", blocks, op, U0))
    before = numba.get_num_threads()
    table: dict[str, float] = {}
    try:
        for _ in range(ROUNDS):
            for label, b, on, U in cases:
                for n in sorted({1, most}):
                    key = f"{label}_{n}_threads"
                    table[key] = min(table.get(key, np.inf), step_ms(on, settings, U, n, b))
    finally:
        numba.set_num_threads(before)
    return {k: round(v, 1) for k, v in table.items()}
