"""Dynamics benchmark: the no-air standard case through DynamicsSolver.

Prints the wall time of the whole 1.1 s run (coupling steps of 1 ms, internal steps
of 0.1 ms, events located, clearance every coupling step), the internal steps per
wall second (simulated internal steps, t_end / internal_dt, over the wall time) and
the DART steps taken (bisection probes included). Last line: one JSON object.

    python benchmarks/dynamics.py [SCENARIO]
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from jettison.scenario import load_scenario
from jettison.services.dynamics.solver import DynamicsSolver, run_to_end

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    path = sys.argv[1] if len(sys.argv) > 1 else ROOT / "config" / "standard.toml"
    scenario = load_scenario(path)
    solver = DynamicsSolver(scenario)
    start_cpu, start = time.process_time(), time.perf_counter()
    run_to_end(solver, scenario)
    wall, cpu = time.perf_counter() - start, time.process_time() - start_cpu
    run = scenario["run"]
    internal_steps = round((run["t_end"] - run["t_start"]) / scenario["dynamics"]["internal_dt"])
    print(f"no-air run of {path}: {wall:.2f} s wall, {cpu:.2f} s CPU")
    print(f"internal steps: {internal_steps} ({internal_steps / wall:.0f} per wall s), "
          f"DART steps taken: {solver.dart_steps}")
    print(json.dumps({"internal_steps_per_s": round(internal_steps / wall, 1),
                      "no_air_wall_s": round(wall, 3), "no_air_cpu_s": round(cpu, 3),
                      "dart_steps": solver.dart_steps}))


if __name__ == "__main__":
    main()
