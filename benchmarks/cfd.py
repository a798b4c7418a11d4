"""CFD solver benchmark on the standard case's mesh (its domain: the quarter since 25
December; t = 0 poses).

Prints: cells; time per pseudo-iteration (residual + the scenario's implicit update:
config/standard.toml names the block scheme; benchmarks/steady.py compares it with
LU-SGS) and per cell and
iteration; the kernels' share, and beside them the residual with the four-face-neighbour
gradient stencil as the baseline (cheaper, but its scheme is unstable on tetrahedra:
docs/numerics.md); memory per cell (tracemalloc peak of the solver's
arrays, the mesh included); and iterations and wall time to drop the density residual
by 6 orders (or as far as it gets within the iteration cap). Then a coupled step's
CFD kernels (benchmarks/cfd_scaling.py) on 1 thread and on every thread, sequential
sweeps (the baseline) and in the scenario's sweep blocks: the speed-up from threads; and the same step
per cell on the other presets (--scaling-presets), to see whether the cost grows
linearly with the mesh. Last line: one JSON object.

    .venv/bin/python benchmarks/cfd.py [--preset coarse] [--iterations 1500] [--blocks B]
        [--scaling-presets draft,medium]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time
import tracemalloc

import numba
import numpy as np
from cfd_scaling import scaling, start_flow, step_ms

from jettison.scenario import builtin_scenario_path, load_scenario
from jettison.services.cfd.euler.gas import free_stream_from_flow
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.settings import CfdSettings
from jettison.services.cfd.time.steady import SteadySolver


def _timed(fn, repeats: int) -> float:
    fn()
    started = time.perf_counter()
    for _ in range(repeats):
        fn()
    return (time.perf_counter() - started) / repeats


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--preset", default="coarse")
    parser.add_argument("--iterations", type=int, default=2500)
    parser.add_argument("--blocks", type=int, default=None,
                        help="sweep blocks to compare with 1 (default: config/standard.toml's)")
    parser.add_argument("--scaling-presets", default="draft,medium",
                        help="presets whose coupled step is timed per cell beside --preset's")
    args = parser.parse_args()
    scenario = load_scenario(builtin_scenario_path("standard"))
    settings = CfdSettings.from_scenario(scenario)
    args.blocks = args.blocks or settings.steady.sweep_blocks
    steady = dataclasses.replace(settings.steady, iterations=args.iterations, report_every=50,
                                 sweep_blocks=args.blocks)
    raw = generate_mesh(scenario, args.preset)
    tracemalloc.start()
    fs = free_stream_from_flow(scenario["flow"])
    mesh = build_fv_mesh(raw, order_along=fs.velocity_world, sweep_blocks=args.blocks)
    op = SpatialOperator(mesh, fs, settings.operator)
    solver = SteadySolver(op, steady)
    U = np.tile(fs.conservative(), (mesh.n_cells, 1))
    solver.iterate(U, 2.0)  # compiles (or loads) every kernel, allocates the work arrays
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    cells = mesh.n_cells
    print(f"cells {cells}  threads {numba.get_num_threads()}  cores {os.cpu_count()}  "
          f"threading layer {numba.threading_layer()}")
    R = solver.R
    t_res = _timed(lambda: op.residual(U, R), 10)
    t_iter = _timed(lambda: solver.iterate(U, 2.0), 10)
    print(f"residual {t_res * 1e3:.1f} ms, {steady.scheme} update {(t_iter - t_res) * 1e3:.1f} ms, "
          f"iteration {t_iter * 1e3:.1f} ms = {t_iter / cells * 1e9:.0f} ns per cell")
    face = SpatialOperator(mesh, fs, dataclasses.replace(settings.operator, gradient_stencil="face"))
    t_face = _timed(lambda: face.residual(U, R), 10)
    print(f"baseline: residual with the face-neighbour stencil {t_face * 1e3:.1f} ms "
          f"(the vertex stencil costs {t_res / t_face:.2f}x)")
    print(f"memory {peak / cells:.0f} bytes per cell (tracemalloc peak, mesh + solver arrays)")
    U = np.tile(fs.conservative(), (mesh.n_cells, 1))
    solver = SteadySolver(op, steady)
    started = time.perf_counter()
    result = solver.solve(U, progress=print)
    wall = time.perf_counter() - started
    reached = result.residual_drop >= 6.0
    print(f"steady: {result.iterations} iterations, drop {result.residual_drop:.2f} orders, "
          f"{wall:.1f} s{'' if reached else ' (6 orders not reached)'}")
    threads = scaling(raw, op, settings, U, args.blocks)
    most = numba.config.NUMBA_NUM_THREADS
    speedup = {label: round(threads[f"{label}_1_threads"] / threads[f"{label}_{most}_threads"], 2)
               for label in ("sequential", "blocks")}
    print(f"coupled step (move + {settings.dual.dual_subiterations} sub-iterations), ms: {threads}; "
          f"speed-up 1 -> {most} threads: sequential sweeps {speedup['sequential']}x, "
          f"{args.blocks} sweep blocks {speedup['blocks']}x")
    per_cell = {args.preset: round(threads[f"blocks_{most}_threads"] / cells * 1e6, 1)}
    for preset in [p for p in args.scaling_presets.split(",") if p and p != args.preset]:
        other = build_fv_mesh(generate_mesh(scenario, preset), order_along=fs.velocity_world,
                              sweep_blocks=args.blocks)
        other_op = SpatialOperator(other, fs, settings.operator)
        U_other = start_flow(other_op, settings, 100)
        ms = step_ms(other_op, settings, U_other, most, args.blocks)
        per_cell[preset] = round(ms / other.n_cells * 1e6, 1)
        print(f"{preset}: {other.n_cells} cells, coupled step {per_cell[preset]} ns per cell "
              f"({most} threads, {args.blocks} blocks)")
    print(json.dumps({
        "coupled_step_ms": threads, "threads": most, "sweep_blocks": args.blocks,
        "speedup_1_to_all_threads": speedup, "coupled_step_ns_per_cell": per_cell,
        "cells": cells, "ns_per_cell_iter": round(t_iter / cells * 1e9, 1),
        "residual_ns_per_cell": round(t_res / cells * 1e9, 1),
        "baseline_face_stencil_residual_ns_per_cell": round(t_face / cells * 1e9, 1),
        "bytes_per_cell": round(peak / cells),
        "iterations_to_6_orders": result.iterations if reached else None,
        "wall_s_to_6_orders": round(wall, 2) if reached else None,
        "residual_drop_reached": round(result.residual_drop, 2), "iterations_run": result.iterations,
        "wall_s_run": round(wall, 2),
    }))


if __name__ == "__main__":
    main()
