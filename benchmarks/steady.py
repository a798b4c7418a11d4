"""Steady (t = 0) flow of the standard case: LU-SGS (the baseline) against the block scheme.

Same mesh, same free-stream start, same process, one after the other. For each scheme:
iterations and wall time to drop the density residual by 6 orders (`residual_drop`),
the iteration at which 2..6 orders were reached, the cost of one iteration split into
its kernels, and the axial force on each body at convergence (world frame, N; from the
last residual's face fluxes, as `jettison cfd steady` gives them) with its difference
from LU-SGS's; the speed-up is the ratio of wall times to the drop both reached (6
orders, or LU-SGS's last drop where it stopped short: 5.9 on coarse). Last line: one
JSON object.

    .venv/bin/python benchmarks/steady.py [--preset coarse] [--iterations 2500] [--schemes lusgs,block]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time

import numba
import numpy as np

from jettison.scenario import builtin_scenario_path, load_scenario
from jettison.services.cfd.euler.gas import free_stream_from_flow
from jettison.services.cfd.euler.loads import integrate_loads, wall_pressure
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.settings import CfdSettings
from jettison.services.cfd.steady_case.run import body_moment_points
from jettison.services.cfd.time.block import block_gauss_seidel, factor_diagonal
from jettison.services.cfd.time.steady import SteadySolver


def _timed(fn, repeats: int = 5) -> float:
    fn()
    started = time.perf_counter()
    for _ in range(repeats):
        fn()
    return (time.perf_counter() - started) / repeats


def kernel_costs(solver: SteadySolver, U: np.ndarray) -> dict:
    """ms per call of each part of one iteration, on the converged U."""
    op, R = solver.op, solver.R
    costs = {"residual_ms": _timed(lambda: op.residual(U, R, freeze_limiter=True))}
    costs["iteration_ms"] = _timed(lambda: solver.iterate(U.copy(), 1.0, 10**9))
    if solver.settings.scheme == "block":
        b, m = solver.block, op.mesh
        sigma = op.spectral / solver.settings.block_cfl
        costs["jacobian_ms"] = _timed(lambda: b.jacobians(U))
        costs["factor_ms"] = _timed(lambda: factor_diagonal(b.jac, sigma, m.cell_faces, m.cell_face_sign,
                                                             b.D, b.pivot))
        k = b.blocks
        costs["sweeps_ms"] = _timed(lambda: block_gauss_seidel(
            k.order, k.start, k.block_of, R, b.jac, b.D, b.pivot, m.cell_neighbours, m.cell_faces,
            m.cell_face_sign, b.sweeps, b.dU, b.dU_start))
    return {k: round(v * 1e3, 2) for k, v in costs.items()}


def run_scheme(scheme: str, mesh, fs, settings: CfdSettings, iterations: int, moment_points) -> dict:
    steady = dataclasses.replace(settings.steady, scheme=scheme, iterations=iterations, report_every=50)
    op = SpatialOperator(mesh, fs, settings.operator)
    solver = SteadySolver(op, steady)
    U = np.tile(fs.conservative(), (mesh.n_cells, 1))
    solver.iterate(U.copy(), steady.cfl_start)  # compiles (or loads) every kernel first
    solver = SteadySolver(op, steady)
    stamps = []  # wall time after each iteration, to time any drop reached afterwards
    iterate = solver.iterate
    solver.iterate = lambda *a: (iterate(*a), stamps.append(time.perf_counter()))[0]
    started = time.perf_counter()
    result = solver.solve(U, progress=lambda line: print(f"  {scheme}: {line}", flush=True))
    wall = time.perf_counter() - started
    # Loads from the face fluxes of the last residual, as `jettison cfd steady` reports them.
    loads = integrate_loads(mesh, wall_pressure(mesh, op.face_flux), fs.pressure, moment_points)
    drops = np.log10(result.history[0] / np.maximum(result.history, 1e-300))
    reached = result.residual_drop >= steady.residual_drop
    return {
        "iterations_to_6_orders": result.iterations if reached else None,
        "wall_s_to_6_orders": round(wall, 2) if reached else None,
        "drop_orders": round(result.residual_drop, 2), "iterations_run": result.iterations,
        "wall_s_run": round(wall, 2), "s_per_iteration": round(wall / max(result.iterations, 1), 4),
        "iteration_at_orders": {o: int(np.argmax(drops >= o)) if (drops >= o).any() else None
                                for o in (2, 3, 4, 5, 6)},
        "drops": drops, "stamps_s": np.asarray(stamps) - started,
        "force_x_N": {body: round(float(v["force"][0]), 2) for body, v in loads.items()},
        "kernels_ms": kernel_costs(solver, U),
    }


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--preset", default="coarse")
    parser.add_argument("--iterations", type=int, default=2500)
    parser.add_argument("--schemes", default="lusgs,block", help="the first is the baseline")
    args = parser.parse_args()
    scenario = load_scenario(builtin_scenario_path("standard"))
    settings = CfdSettings.from_scenario(scenario)
    fs = free_stream_from_flow(scenario["flow"])
    mesh = build_fv_mesh(generate_mesh(scenario, args.preset), order_along=fs.velocity_world,
                         sweep_blocks=settings.steady.sweep_blocks)
    print(f"preset {args.preset}  cells {mesh.n_cells}  threads {numba.get_num_threads()}  "
          f"cores {os.cpu_count()}", flush=True)
    points = body_moment_points(scenario, mesh)
    schemes = args.schemes.split(",")
    out = {"preset": args.preset, "cells": mesh.n_cells, "threads": numba.get_num_threads()}
    for scheme in schemes:
        out[scheme] = run_scheme(scheme, mesh, fs, settings, args.iterations, points)
        shown = {k: v for k, v in out[scheme].items() if k not in ("drops", "stamps_s")}
        print(f"{scheme}: {json.dumps(shown)}", flush=True)
    compare(out, schemes)
    print(json.dumps(out))


def _wall_to(run: dict, drop: float) -> float | None:
    """Wall time (s) at the first iteration whose residual had dropped `drop` orders."""
    reached = np.nonzero(run["drops"][1:] >= drop)[0]  # drops[k + 1]: after iteration k
    return float(run["stamps_s"][min(reached[0], len(run["stamps_s"]) - 1)]) if reached.size else None


def compare(out: dict, schemes: list[str]) -> None:
    """Each scheme against the first: force change, and the wall time to the drop that
    both reached (the baseline's final drop if it stopped short of 6 orders)."""
    base = out[schemes[0]]
    for scheme in schemes:
        out[scheme]["common_drop_orders"] = min(out[s]["drop_orders"] for s in schemes)
    common = out[schemes[0]]["common_drop_orders"]
    for scheme in schemes:
        out[scheme]["wall_s_to_common_drop"] = _wall_to(out[scheme], common)
    for scheme in schemes[1:]:
        mine = out[scheme]
        mine["force_x_change_vs_baseline_percent"] = {
            b: round(100.0 * (f / base["force_x_N"][b] - 1.0), 3) for b, f in mine["force_x_N"].items()}
        walls = base["wall_s_to_common_drop"], mine["wall_s_to_common_drop"]
        if all(walls):
            mine["speedup_wall_vs_baseline"] = round(walls[0] / walls[1], 2)
    for scheme in schemes:
        del out[scheme]["drops"], out[scheme]["stamps_s"]


if __name__ == "__main__":
    main()
