"""How much a body's loads jump at the remeshes of a coupled run.

    python -m jettison.verification.remesh_jumps RUN_DIR [RUN_DIR ...] [--body booster_right]

For each remesh event of the CFD, the first load after it against the straight-line
extrapolation of the two before: (F_y, M_z) relative jumps, their rms and largest per
run (docs/verification.md, "How much the 1.1 s answer moves"). Between remeshes the
loads are smooth, so the extrapolation's own error is of the order of the step's
second difference, far below the jumps measured.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from jettison.interface.mcap_reader import read_messages


def load_history(run_dir: Path, body: str) -> tuple[np.ndarray, list[float]]:
    """(rows t, F (3), M (3) in step order, the remesh times) from run.mcap."""
    rows, remeshes = [], []
    for rec in read_messages(run_dir / "run.mcap", ["events/cfd", f"loads/{body}"]):
        m = rec.message
        if rec.suffix == "events/cfd":
            if m["kind"] == "remesh":
                remeshes.append(float(m["event_t"]))
        else:
            rows.append((m["t"], *m["force_world"], *m["moment_world"]))
    return np.array(rows), remeshes


def jumps(history: np.ndarray, remeshes: list[float]) -> np.ndarray:
    """(remeshes, 3): time, relative jump of F_y, of M_z: the load of step i + 1 (the
    first after the remesh, i the step at its time, whichever side of step i the mesh
    changed) against the line through steps i - 2 and i - 1, extended to i + 1."""
    out = []
    for t in remeshes:
        i = int(np.argmin(np.abs(history[:, 0] - t)))
        if i < 2 or i + 1 >= len(history):
            continue
        columns = [2, 6]  # F_y, M_z
        predicted = 3.0 * history[i - 1, columns] - 2.0 * history[i - 2, columns]
        jump = history[i + 1, columns] / predicted - 1.0  # + : the load grew in magnitude
        out.append((t, *jump))
    return np.array(out).reshape(-1, 3)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--body", default="booster_right")
    args = parser.parse_args(argv)
    for run in args.runs:
        j = jumps(*load_history(run, args.body))
        if not len(j):
            print(f"{run}: no remesh")
            continue
        rms, top = np.sqrt(np.mean(j[:, 1:] ** 2, axis=0)), np.abs(j[:, 1:]).max(axis=0)
        print(f"{run}: {len(j)} remeshes; F_y jump rms {100 * rms[0]:.1f} % (max {100 * top[0]:.1f} %), "
              f"M_z rms {100 * rms[1]:.1f} % (max {100 * top[1]:.1f} %)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
