"""Builds the standard case's draft aerodynamic table, config/tables/standard-draft.npz.

One command regenerates the table that config/standard-aerotable.toml reads (after a
change to the CFD, say), in two steps, printing each one's progress:

1. `jettison aero-table build` over the grid below (233 of its 384 poses solved on the
   draft mesh, ~8 s each with 2 workers on 2 cores: about 25-35 min);
2. `jettison aero-table damping` from the coupled draft run of the standard case
   (config/verification/mesh-draft.toml; `--run DIR` names one already made, else it
   is run first, about 5 min): 22 more steady solves at its poses, about 4 min.

Last line: one JSON object: points, feasible and refused points, build and damping
times, the identified yaw-rate damping and its standard error.

    .venv/bin/python benchmarks/aero_table.py [--workers 2] [--run COUPLED_DRAFT_RUN] [--out FILE]

The grid covers the standard case, α = 3 and the first 0.66 s of the 650 kg booster
(dx 0..7.5 m, dy 0..3 m, yaw -30..0 deg in table coordinates: the boosters yaw
nose-out, a negative yaw of the right booster about z), its nodes closest near the
core and at small yaw, where the loads change fastest.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RECIPE = ROOT / "config" / "tables" / "standard-draft.toml"
TABLE = ROOT / "config" / "tables" / "standard-draft.npz"
COUPLED = ROOT / "config" / "verification" / "mesh-draft.toml"
GRID = "dx=0;0.5;1.5;3;5;7.5,dy=0;0.1;0.3;0.6;1;1.5;2.2;3,yaw=-30;-22;-16;-11;-7;-4;-2;0"
PRESET = "draft"


def streamed(command: list[str]) -> str:
    """Run a command, printing its output as it comes; its last line."""
    print(" ".join(command), flush=True)
    last = ""
    with subprocess.Popen(command, stdout=subprocess.PIPE, text=True) as child:
        for line in child.stdout:
            if last:
                print(last, flush=True)
            last = line.rstrip("\n")
    if child.returncode != 0:
        raise SystemExit(f"{command[2:4]} failed (exit {child.returncode})")
    return last


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2, help="parallel solves (each uses about one core)")
    parser.add_argument("--run", type=Path, help="a coupled draft run of the standard case (default: run it)")
    parser.add_argument("--out", default=str(TABLE))
    args = parser.parse_args()
    jettison = [sys.executable, "-m", "jettison"]
    work = Path(tempfile.mkdtemp(prefix="jettison-table-"))
    undamped = work / "undamped.npz"
    built = json.loads(streamed([*jettison, "aero-table", "build", str(RECIPE), "--preset", PRESET,
                                 "--grid", GRID, "--workers", str(args.workers), "--out", str(undamped)]))
    run = args.run
    if run is None:
        run = work / "coupled-draft"
        streamed([*jettison, "run", str(COUPLED), "--out", str(run), "--quiet"])
    started = time.monotonic()
    damping = json.loads(streamed([*jettison, "aero-table", "damping", str(undamped), "--run", str(run),
                                   "--workers", str(args.workers), "--out", args.out]))
    print(json.dumps({"points": built["points"], "feasible_points": built["feasible_points"],
                      "refused_points": built["refused_points"], "build_s": built["build_s"],
                      "damping_s": round(time.monotonic() - started, 1),
                      "n_r_n_m_s": damping["n_r_n_m_s"], "n_r_stderr_n_m_s": damping["stderr_n_m_s"],
                      "workers": args.workers, "preset": PRESET, "grid": GRID, "out": args.out}))


if __name__ == "__main__":
    main()
