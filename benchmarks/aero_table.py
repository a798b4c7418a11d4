"""Builds the standard case's draft aerodynamic table, config/tables/standard-draft.npz.

One command regenerates the table that config/standard-aerotable.toml reads (after a
change to the CFD, say); it prints the builder's progress and, last, one JSON object:
points, feasible and refused points, build time. About 30 min on 2 cores with one
worker (63 feasible points of 120, ~25-30 s each on the draft mesh).

    /work/venv/bin/python benchmarks/aero_table.py [--workers 2]

The grid covers the standard case's motion at 1.1 s (dx 0..5.6 m, dy 0..1.4 m, yaw
0..-18.6 deg in table coordinates: the boosters yaw nose-out, which is a negative yaw
of the right booster about z) with 4 x 5 x 6 nodes (the table run reaches -20.2 deg at 1.1 s).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RECIPE = ROOT / "config" / "tables" / "standard-draft.toml"
TABLE = ROOT / "config" / "tables" / "standard-draft.npz"
GRID = "dx=0:6:4,dy=0:1.6:5,yaw=-25:0:6"
PRESET = "draft"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=1,
                        help="parallel solves (each uses about one core)")
    parser.add_argument("--out", default=str(TABLE))
    args = parser.parse_args()
    command = [sys.executable, "-m", "jettison", "aero-table", "build", str(RECIPE),
               "--preset", PRESET, "--grid", GRID, "--workers", str(args.workers),
               "--out", args.out]
    print(" ".join(command), flush=True)
    last = ""
    with subprocess.Popen(command, stdout=subprocess.PIPE, text=True) as build:
        for line in build.stdout:  # the builder's progress, as it comes
            if last:
                print(last, flush=True)
            last = line.rstrip("\n")
    if build.returncode != 0:
        raise SystemExit(f"aero-table build failed (exit {build.returncode})")
    result = json.loads(last)
    print(json.dumps({"points": result["points"], "feasible_points": result["feasible_points"],
                      "refused_points": result["refused_points"], "build_s": result["build_s"],
                      "workers": args.workers, "preset": PRESET, "grid": GRID,
                      "out": result["out"]}))


if __name__ == "__main__":
    main()
