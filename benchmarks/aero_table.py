"""Builds one of the standard case's aerodynamic tables, config/tables/standard-<preset>.npz.

One command regenerates a table that the table-driven scenarios read (after a change
to the CFD, say), in two steps, printing each one's progress:

1. `jettison aero-table build` over the preset's grid below, from the recipe
   config/tables/standard-<preset>.toml;
2. `jettison aero-table damping` from the coupled run of the standard case on the same
   preset (`--run DIR` names one already made, else it is run first): steady solves at
   its poses, every 0.1 s on coarse (11) and 0.05 s on draft (22).

Measured on 2 cores (2 workers):
  coarse (the default preset, config/standard-aerotable.toml's table): 60 feasible of
      144 poses; 47 converge with the block scheme in 61-200 s of one core each, 9 stall
      and LU-SGS reaches the loads stop after 5-10 min (one its 2000-iteration cap), 4
      near the core converge with neither (~25 min each) and are filled: about 4 CPU
      hours, two hours on 2 cores; the coupled run ~12 min; damping (11 solves) ~10 min.
  draft (kept for the draft comparisons): 185 of 384 poses (the dx = 7.5 plane
      refused), ~8 s each: 25-35 min; the coupled run ~5 min; damping ~4 min.

Last line: one JSON object: points, feasible and refused points, build and damping
times, the identified yaw-rate damping and its standard error.

    .venv/bin/python benchmarks/aero_table.py [--preset draft|coarse] [--workers 2]
        [--run COUPLED_RUN] [--journal FILE [--keep-refused]] [--out FILE]

The grids cover the standard case, alpha = 3 and most of the 650 kg booster's path
(dx 0..5 m, dy 0..2.2 or 3 m, yaw -30..0 deg in table coordinates: the boosters yaw
nose-out, a negative yaw of the right booster about z), their nodes closest near the
core and at small yaw, where the loads change fastest. The coarse grid is a subset of
the draft one, chosen by interpolating the draft table's subsets along the coupled
paths (docs/verification.md, "The aero table against the coupled run").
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
TABLES = ROOT / "config" / "tables"
# preset -> (grid, the coupled standard case on that preset, the damping's sample spacing s)
RECIPES = {
    "coarse": ("dx=0;1.5;3;5,dy=0;0.1;0.3;0.6;1;2.2,yaw=-30;-22;-16;-11;-7;0",
               ROOT / "config" / "standard.toml", 0.1),
    "draft": ("dx=0;0.5;1.5;3;5;7.5,dy=0;0.1;0.3;0.6;1;1.5;2.2;3,yaw=-30;-22;-16;-11;-7;-4;-2;0",
              ROOT / "config" / "verification" / "mesh-draft.toml", 0.05),
}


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
    parser.add_argument("--preset", choices=sorted(RECIPES), default="draft")
    parser.add_argument("--workers", type=int, default=2, help="parallel solves (each uses about one core)")
    parser.add_argument("--run", type=Path,
                        help="a coupled run of the standard case on the same preset (default: run it)")
    parser.add_argument("--out", help="default: config/tables/standard-<preset>.npz")
    parser.add_argument("--journal", help="the build's journal, to resume (default: a new one)")
    parser.add_argument("--keep-refused", action="store_true",
                        help="resuming, do not solve again the poses the journal has refused")
    args = parser.parse_args()
    grid, coupled, every = RECIPES[args.preset]
    recipe = TABLES / f"standard-{args.preset}.toml"
    out = args.out or str(TABLES / f"standard-{args.preset}.npz")
    jettison = [sys.executable, "-m", "jettison"]
    work = Path(tempfile.mkdtemp(prefix="jettison-table-"))
    undamped = work / "undamped.npz"
    built = json.loads(streamed([*jettison, "aero-table", "build", str(recipe), "--preset", args.preset,
                                 "--grid", grid, "--workers", str(args.workers), "--out", str(undamped),
                                 *(["--journal", args.journal] if args.journal else []),
                                 *(["--keep-refused"] if args.keep_refused else [])]))
    run = args.run
    if run is None:
        run = work / f"coupled-{args.preset}"
        streamed([*jettison, "run", str(coupled), "--out", str(run), "--quiet"])
    started = time.monotonic()
    damping = json.loads(streamed([*jettison, "aero-table", "damping", str(undamped), "--run", str(run),
                                   "--every", str(every), "--workers", str(args.workers), "--out", out]))
    print(json.dumps({"points": built["points"], "feasible_points": built["feasible_points"],
                      "refused_points": built["refused_points"], "build_s": built["build_s"],
                      "damping_s": round(time.monotonic() - started, 1),
                      "n_r_n_m_s": damping["n_r_n_m_s"], "n_r_stderr_n_m_s": damping["stderr_n_m_s"],
                      "workers": args.workers, "preset": args.preset, "grid": grid, "out": out}))


if __name__ == "__main__":
    main()
