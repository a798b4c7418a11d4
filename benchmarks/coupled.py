"""Wall time of the coupled standard case (dynamics + CFD over the bus), split by part.

Runs config/standard.toml through `jettison run` (jettison.launcher.Launcher) with the
CFD on the given preset, for the full 1.1 s or a shortened t_end (then the stepping
time is also extrapolated linearly to 1.1 s: remeshes come more often late in the
separation, so this underestimates the remesh share), and reports from the
recording: CFD time (steady t0, flow steps, mesh motion, remeshing), dynamics time,
bus time (stepping wall time not spent in either participant's step), the number of
remeshes and the sub-iterations per step. Last line: one JSON object.
    python benchmarks/coupled.py                          # coarse, full 1.1 s
    python benchmarks/coupled.py --t-end 0.1 --preset draft
Options: --coupling dual_time|quasi_steady, --subiterations N (dual time, per step),
--scheme lusgs|block (t0), --dual-scheme lusgs|block (the sub-iterations).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from jettison.interface.mcap_reader import read_messages
from jettison.launcher import Launcher

STANDARD = Path(__file__).resolve().parents[1] / "config" / "standard.toml"
T_END_FULL = 1.1


def scenario_text(args) -> str:
    n = args.subiterations
    subiterations = "" if n is None else f"dual_subiterations = {n}\nquasi_steady_iterations = {n}\n"
    schemes = "".join(f'{key} = "{value}"\n' for key, value in (("scheme", args.scheme),
                                                                 ("dual_scheme", args.dual_scheme)) if value)
    return f"""extends = "{STANDARD}"
[run]
name = "bench-coupled"
t_end = {args.t_end}
step_timeout_s = 900.0
[cfd]
preset = "{args.preset}"
coupling = "{args.coupling}"
{subiterations}field_every = 50
steady_cache = {str(args.cache).lower()}
{schemes}"""


def parts_from_recording(mcap: Path) -> dict:
    compute = {"dynamics": 0.0, "cfd": 0.0}
    first_ns = last_ns = None
    timing, steady, remeshes, cfd_steps = {}, {}, [], []
    for rec in read_messages(mcap, ["participants/*/done", "events/cfd"]):
        m = rec.message
        if m["schema"] == "jettison.StepDone" and m["step"] >= 0:
            compute[m["sender"]] = compute.get(m["sender"], 0.0) + m["compute_s"]
            if m["sender"] == "cfd":
                cfd_steps.append(m["compute_s"])
            first_ns = m["sent_ns"] if first_ns is None else min(first_ns, m["sent_ns"])
            last_ns = m["sent_ns"] if last_ns is None else max(last_ns, m["sent_ns"])
        elif m["schema"] == "jettison.StepDone":
            compute["initial_" + m["sender"]] = m["compute_s"]
        elif m["kind"] == "cfd_timing":
            timing = m["detail"]
        elif m["kind"] == "steady":
            steady = m["detail"]
        elif m["kind"] == "remesh":
            remeshes.append(m["detail"])
    return {"compute": compute, "stepping_s": (last_ns - first_ns) / 1e9, "timing": timing,
            "steady": steady, "remeshes": remeshes, "cfd_steps": cfd_steps}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="coarse", choices=("draft", "coarse", "medium", "fine"))
    parser.add_argument("--t-end", type=float, default=T_END_FULL)
    parser.add_argument("--coupling", default="dual_time", choices=("dual_time", "quasi_steady"))
    parser.add_argument("--subiterations", type=int, default=None,
                        help="per step (default: the scenario's, services/cfd/coupled/settings.py)")
    parser.add_argument("--cache", action="store_true", help="reuse a cached steady t0 flow")
    parser.add_argument("--scheme", default=None, help="t0 steady scheme (default: the scenario's)")
    parser.add_argument("--dual-scheme", default=None, help="dual-time update (default: the scenario's)")
    parser.add_argument("--out", default=None, help="keep the run folder here (default: a temporary one)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench_coupled.toml"
        path.write_text(scenario_text(args))
        started = time.perf_counter()
        result = Launcher(path, args.out or Path(tmp) / "run", show_progress=False).run()
        wall = time.perf_counter() - started
        if result.status != "completed":
            raise SystemExit(f"run failed: {result.error}")
        parts = parts_from_recording(result.run_dir / "run.mcap")
    timing, compute = parts["timing"], parts["compute"]
    steps = int(timing["steps"])
    stepping = parts["stepping_s"]
    bus = stepping - compute["dynamics"] - compute["cfd"]
    scale = T_END_FULL / args.t_end
    out = {
        "preset": args.preset, "coupling": args.coupling, "t_end_s": args.t_end, "steps": steps,
        "cells_t0": parts["steady"].get("cells"), "steady_iterations": parts["steady"].get("iterations"),
        "steady_residual_drop": parts["steady"].get("residual_drop"),
        "wall_total_s": round(wall, 1), "stepping_wall_s": round(stepping, 1),
        "steady_t0_s": timing["steady_s"], "cfd_flow_s": timing["cfd_s"],
        "mesh_motion_s": timing["motion_s"], "remesh_s": timing["remesh_s"],
        "dynamics_s": round(compute["dynamics"], 1), "bus_s": round(bus, 1),
        "remeshes": len(parts["remeshes"]),
        "subiterations_per_step": round(timing["subiterations"] / max(steps, 1), 2),
        "cfd_step_mean_s": round(compute["cfd"] / max(steps, 1), 3),
        "cfd_step_first_s": round(parts["cfd_steps"][0], 3),
        "cfd_step_median_s": round(float(np.median(parts["cfd_steps"])), 3),
        "stepping_extrapolated_1p1s_s": round(stepping * scale, 1),
        "remesh_mass_error_max": max((abs(r["mass_error"]) for r in parts["remeshes"]), default=0.0),
    }
    for key, value in out.items():
        print(f"{key:32s} {value}")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
