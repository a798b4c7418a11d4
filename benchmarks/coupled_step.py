"""One coupled step of the CFD as it runs now, against the same step as it ran before
22 December's rework (the baseline, in the same process, from the same flow).

The step: the operator onto the step's geometry, the dual-time sub-iterations (config/
standard.toml's: 5 LU-SGS sub-iterations), and the mesh watch's two health checks. The
baseline makes A^{-1} of every stencil in its own pass after the move (now the step's
first fresh gradients accumulate it), closes the step with a whole residual (now the
boundary faces' fluxes only; the baseline runs both, so it is over-counted by those,
about 1 % of a residual) and takes each health check as the per-tet volume and quality
kernels. Both give the same bits (tests/test_cfd_gradients.py, test_cfd_sod.py,
test_cfd_mesh_quality.py). Steps of the two alternate, so that a shared machine's
drift falls on both; the figure is the fastest of `--rounds`.
Last line: one JSON object.
    .venv/bin/python benchmarks/coupled_step.py [--preset coarse] [--rounds 8]
"""

from __future__ import annotations

import argparse
import json
import time

import numba
import numpy as np
from cfd_scaling import COUPLING_DT_S, start_flow

from jettison.scenario import builtin_scenario_path, load_scenario
from jettison.services.cfd.euler.gas import free_stream_from_flow
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.mesh.quality import tet_mean_ratio, tet_volumes
from jettison.services.cfd.motion.watch import mesh_health
from jettison.services.cfd.settings import CfdSettings
from jettison.services.cfd.time.dual import DualTimeStepper


def baseline_health(nodes: np.ndarray, tets: np.ndarray) -> None:
    tet_volumes(nodes, tets)
    tet_mean_ratio(nodes, tets)


def make_step(op: SpatialOperator, stepper: DualTimeStepper, U: np.ndarray, raw, baseline: bool):
    mesh, vgn, R = op.mesh, op.face_vgn.copy(), np.zeros_like(U)
    health = baseline_health if baseline else mesh_health

    def step() -> float:
        started = time.perf_counter()
        for _ in range(2):  # now and one step ahead
            health(raw.nodes, raw.tets)
        op.move_to(mesh, vgn)
        if baseline:
            op.stencil.inverse  # noqa: B018 (reading it runs the separate A^-1 pass)
        stepper.step(U)
        if baseline:
            op.residual(U, R, lagged_gradients=True)
        return (time.perf_counter() - started) * 1e3

    return step


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--preset", default="coarse")
    parser.add_argument("--rounds", type=int, default=8)
    args = parser.parse_args()
    scenario = load_scenario(builtin_scenario_path("standard"))
    settings = CfdSettings.from_scenario(scenario)
    free_stream = free_stream_from_flow(scenario["flow"])
    raw = generate_mesh(scenario, args.preset)
    mesh = build_fv_mesh(raw, order_along=free_stream.velocity_world)
    U0 = start_flow(SpatialOperator(mesh, free_stream, settings.operator), settings, 40)
    steps = {}
    for label in ("now", "baseline"):
        op = SpatialOperator(mesh, free_stream, settings.operator)
        stepper = DualTimeStepper(op, settings.dual, COUPLING_DT_S, U0, settings.steady)
        steps[label] = make_step(op, stepper, U0.copy(), raw, label == "baseline")
    out = {"preset": args.preset, "cells": int(mesh.n_cells), "rounds": args.rounds}
    before = numba.get_num_threads()
    for threads in sorted({1, numba.config.NUMBA_NUM_THREADS}):
        numba.set_num_threads(threads)
        for step in steps.values():
            step()  # compiles, and puts each on its own step history
        best = {label: step() for label, step in steps.items()}
        for _ in range(args.rounds - 1):
            for label, step in steps.items():
                best[label] = min(best[label], step())
        print(f"{threads} thread(s): step {best['now']:.1f} ms, baseline {best['baseline']:.1f} ms "
              f"({best['now'] / best['baseline']:.2f}x)")
        out[f"step_ms_{threads}_threads"] = round(best["now"], 1)
        out[f"baseline_step_ms_{threads}_threads"] = round(best["baseline"], 1)
    numba.set_num_threads(before)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
