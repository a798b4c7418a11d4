"""One coupled step of the CFD as config/standard.toml runs it, against the same step with
the sequential implicit sweeps (the baseline: sweep_blocks = 1 on the mesh numbered
streamwise, as the standard case ran until 22 December), in one process, from the same
flow.

The step: the mesh watch's two health checks, the operator onto the step's geometry,
the dual-time sub-iterations (5 LU-SGS sub-iterations). The scenario's sweep blocks
(two: the halves either side of the mirror plane) run on the mesh numbered in those
blocks, as the solver numbers it (mesh/cell_order.py). Steps of the two alternate, so
that a shared machine's drift falls on both; the figure is the fastest of `--rounds`,
on one thread and on every thread. (Until 22 December's a490563 the baseline here was
the step before that day's rework of the gradients and the closing evaluation:
docs/numerics.md has those figures.)
Last line: one JSON object.
    .venv/bin/python benchmarks/coupled_step.py [--preset coarse] [--rounds 8]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time

import numba
from cfd_scaling import COUPLING_DT_S, renumbered, start_flow

from jettison.scenario import builtin_scenario_path, load_scenario
from jettison.services.cfd.euler.gas import free_stream_from_flow
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.motion.watch import mesh_health
from jettison.services.cfd.settings import CfdSettings
from jettison.services.cfd.time.dual import DualTimeStepper


def make_step(op: SpatialOperator, stepper: DualTimeStepper, U, raw):
    mesh, vgn = op.mesh, op.face_vgn.copy()

    def step() -> float:
        started = time.perf_counter()
        for _ in range(2):  # now and one step ahead
            mesh_health(raw.nodes, raw.tets)
        op.move_to(mesh, vgn)
        stepper.step(U)
        return (time.perf_counter() - started) * 1e3

    return step


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--preset", default="coarse")
    parser.add_argument("--rounds", type=int, default=8)
    args = parser.parse_args()
    scenario = load_scenario(builtin_scenario_path("standard"))
    settings = CfdSettings.from_scenario(scenario)
    blocks = settings.steady.sweep_blocks
    free_stream = free_stream_from_flow(scenario["flow"])
    raw = generate_mesh(scenario, args.preset)
    meshes = {"now": build_fv_mesh(raw, order_along=free_stream.velocity_world, sweep_blocks=blocks),
              "baseline": build_fv_mesh(raw, order_along=free_stream.velocity_world, sweep_blocks=1)}
    U0 = start_flow(SpatialOperator(meshes["now"], free_stream, settings.operator), settings, 40)
    steps = {}
    for label, mesh in meshes.items():
        op = SpatialOperator(mesh, free_stream, settings.operator)
        steady = dataclasses.replace(settings.steady, sweep_blocks=blocks if label == "now" else 1)
        U = renumbered(U0, meshes["now"], mesh)
        steps[label] = make_step(op, DualTimeStepper(op, settings.dual, COUPLING_DT_S, U, steady), U, raw)
    out = {"preset": args.preset, "cells": int(meshes["now"].n_cells), "sweep_blocks": blocks,
           "rounds": args.rounds}
    before = numba.get_num_threads()
    for threads in sorted({1, numba.config.NUMBA_NUM_THREADS}):
        numba.set_num_threads(threads)
        for step in steps.values():
            step()  # compiles, and puts each on its own step history
        best = {label: step() for label, step in steps.items()}
        for _ in range(args.rounds - 1):
            for label, step in steps.items():
                best[label] = min(best[label], step())
        ratio = best["now"] / best["baseline"]
        print(f"{threads} thread(s): step {best['now']:.1f} ms ({blocks} sweep blocks), "
              f"baseline {best['baseline']:.1f} ms (sequential sweeps; {ratio:.2f}x)")
        out[f"step_ms_{threads}_threads"] = round(best["now"], 1)
        out[f"baseline_step_ms_{threads}_threads"] = round(best["baseline"], 1)
    numba.set_num_threads(before)
    most = numba.config.NUMBA_NUM_THREADS
    out["speedup_1_to_all_threads"] = round(out["step_ms_1_threads"] / out[f"step_ms_{most}_threads"], 2)
    out["baseline_speedup_1_to_all_threads"] = round(
        out["baseline_step_ms_1_threads"] / out[f"baseline_step_ms_{most}_threads"], 2)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
