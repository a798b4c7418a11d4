"""One coupled step of the CFD as config/standard.toml runs it (the quarter domain y >= 0,
z >= 0, its sequential implicit sweeps shared by the threads, time/shared_sweeps.py,
since 26 December), against a baseline in the same process, each from its own flow
after 40 steady iterations. The baseline (--baseline):
- "serial-sweeps" (default): the same step with the sweeps on one thread, as they ran
  until 25 December (the same bits: time/shared_sweeps.py);
- a scenario file, e.g. config/verification/half-domain.toml: the half domain z >= 0,
  its sweeps in two blocks, as the standard case ran from 22 to 25 December.

The step: the mesh watch's two health checks, the operator onto the step's geometry,
the dual-time sub-iterations. Each mesh is numbered as the solver numbers it for its
sweep blocks (mesh/cell_order.py). Steps of the two alternate, so that a shared
machine's drift falls on both, and so do the thread counts (one thread and every
thread, round after round); each figure is the fastest of `--rounds`. (Until 22
December's a490563 the baseline here was the step before that day's rework of the
gradients: docs/numerics.md has those figures.)
Last line: one JSON object.
    .venv/bin/python benchmarks/coupled_step.py [--preset coarse] [--rounds 8] [--baseline serial-sweeps|TOML]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numba
import numpy as np
from cfd_scaling import COUPLING_DT_S, start_flow

from jettison.scenario import builtin_scenario_path, load_scenario
from jettison.services.cfd.euler.gas import free_stream_from_flow
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.motion.watch import mesh_health
from jettison.services.cfd.settings import CfdSettings
from jettison.services.cfd.time.dual import DualTimeStepper

HALF_DOMAIN = Path(__file__).resolve().parents[1] / "config" / "verification" / "half-domain.toml"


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


def prepared_step(scenario: dict, preset: str, serial_sweeps: bool = False):
    """(cells, sweep blocks, the step) of a scenario's CFD on its t = 0 mesh; serial_sweeps:
    one thread sweeps (the sequential kernel without the shares)."""
    settings = CfdSettings.from_scenario(scenario)
    blocks = settings.steady.sweep_blocks
    free_stream = free_stream_from_flow(scenario["flow"])
    raw = generate_mesh(scenario, preset)
    mesh = build_fv_mesh(raw, order_along=free_stream.velocity_world, sweep_blocks=blocks)
    op = SpatialOperator(mesh, free_stream, settings.operator)
    U = start_flow(op, settings, 40)
    stepper = DualTimeStepper(op, settings.dual, COUPLING_DT_S, U, settings.steady)
    if serial_sweeps:
        (stepper.block if settings.dual.dual_scheme == "block" else stepper.update).shared = None
    return int(mesh.n_cells), blocks, make_step(op, stepper, U, raw)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--preset", default="coarse")
    parser.add_argument("--rounds", type=int, default=8)
    parser.add_argument("--baseline", default="serial-sweeps",
                        help=f"'serial-sweeps' or a scenario file (e.g. {HALF_DOMAIN})")
    args = parser.parse_args()
    standard = load_scenario(builtin_scenario_path("standard"))
    baseline = (prepared_step(standard, args.preset, serial_sweeps=True) if args.baseline == "serial-sweeps"
                else prepared_step(load_scenario(args.baseline), args.preset))
    prepared = {"now": prepared_step(standard, args.preset), "baseline": baseline}
    steps = {label: step for label, (_, _, step) in prepared.items()}
    cells = {label: n for label, (n, _, _) in prepared.items()}
    out = {"preset": args.preset, "baseline": args.baseline, "cells": cells["now"],
           "baseline_cells": cells["baseline"],
           "sweep_blocks": prepared["now"][1], "baseline_sweep_blocks": prepared["baseline"][1],
           "rounds": args.rounds}
    before = numba.get_num_threads()
    counts = sorted({1, numba.config.NUMBA_NUM_THREADS})
    for threads in counts:
        numba.set_num_threads(threads)
        for step in steps.values():
            step()  # compiles, and puts each on its own step history
    best = {(label, n): np.inf for label in steps for n in counts}
    for _ in range(args.rounds):  # thread counts alternate too: a drift falls on all figures
        for threads in counts:
            numba.set_num_threads(threads)
            for label, step in steps.items():
                best[label, threads] = min(best[label, threads], step())
    for threads in counts:
        now, base = best["now", threads], best["baseline", threads]
        per_cell = {"now": now * 1e6 / cells["now"], "baseline": base * 1e6 / cells["baseline"]}
        print(f"{threads} thread(s): step {now:.1f} ms ({cells['now']} cells, "
              f"{per_cell['now']:.0f} ns/cell), baseline {base:.1f} ms "
              f"({cells['baseline']} cells, {per_cell['baseline']:.0f} ns/cell; {now / base:.2f}x)")
        out[f"step_ms_{threads}_threads"] = round(now, 1)
        out[f"baseline_step_ms_{threads}_threads"] = round(base, 1)
        out[f"step_ns_per_cell_{threads}_threads"] = round(per_cell["now"])
        out[f"baseline_step_ns_per_cell_{threads}_threads"] = round(per_cell["baseline"])
    numba.set_num_threads(before)
    most = numba.config.NUMBA_NUM_THREADS
    out["speedup_1_to_all_threads"] = round(out["step_ms_1_threads"] / out[f"step_ms_{most}_threads"], 2)
    out["baseline_speedup_1_to_all_threads"] = round(
        out["baseline_step_ms_1_threads"] / out[f"baseline_step_ms_{most}_threads"], 2)
    out["step_over_baseline"] = round(
        out[f"step_ms_{most}_threads"] / out[f"baseline_step_ms_{most}_threads"], 3)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
