"""How coarse a table's grid can be: its sub-grids' interpolation error along coupled paths.

    python -m jettison.verification.table_grid TABLE [--grid SPEC]...

The table's damping identification (`jettison aero-table damping`) solved the steady
flow at poses along a coupled run and kept those loads in the table's provenance. Each
grid given (build.parse_grid's listed values, every one a node of TABLE; an axis left
out keeps all its nodes) is cut out
of the table, and both tables interpolate the steady loads at those poses: the rms
error in F_x, F_y and M_z says what dropping the other nodes costs on the path that
matters, beside what the full grid already misses (the grid's spacing and each pose's
own mesh noise together). A cut keeps the full table's values at its nodes, its
infeasible nodes' fill included, so a cut grid is judged as if built on its own but
for the fill. Last line: one JSON object.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from jettison.services.aero_table.build import parse_grid
from jettison.services.aero_table.damping import interpolation_error
from jettison.services.aero_table.table import AeroTable


def cut(table: AeroTable, grid: dict[str, np.ndarray]) -> AeroTable:
    """The table on a sub-grid: every value of `grid` must be one of the table's nodes."""
    index = []
    for axis, nodes in table.axes.items():
        values = grid.get(axis, nodes)
        found = [int(np.argmin(np.abs(nodes - v))) for v in values]
        missing = [float(v) for v, i in zip(values, found, strict=True) if abs(nodes[i] - v) > 1e-9]
        if missing:
            raise ValueError(f"{axis}: {missing} are not nodes of the table ({nodes.tolist()})")
        index.append(found)
    cells = np.ix_(*index)
    return AeroTable({a: table.axes[a][i] for a, i in zip(table.axes, index, strict=True)},
                     {b: v[cells] for b, v in table.force.items()},
                     {b: v[cells] for b, v in table.moment.items()},
                     table.mirror, table.provenance | {"cut_from": table.provenance.get("grid")},
                     table.feasible[cells], table.rate_damping)


def path_samples(table: AeroTable) -> tuple[str, list[dict]]:
    """(body, samples) of the table's damping identification, with their steady loads."""
    identified = table.provenance.get("rate_damping") or {}
    samples = identified.get("samples_detail", [])
    if not samples or "steady_force_core" not in samples[0]:
        raise ValueError("the table's damping identification kept no steady forces "
                         "(identified before they were kept): run `jettison aero-table damping` again")
    return identified["body"], samples


def compare_grids(table: AeroTable, grids: list[str]) -> dict:
    body, samples = path_samples(table)
    rows = {"full": {"nodes": int(table.feasible.size), "feasible": int(table.feasible.sum()),
                     **interpolation_error(table, body, samples)}}
    for spec in grids:
        sub = cut(table, parse_grid(spec, partial=True))
        rows[spec] = {"nodes": int(sub.feasible.size), "feasible": int(sub.feasible.sum()),
                      **interpolation_error(sub, body, samples)}
    return {"body": body, "samples": len(samples), "grids": rows}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("table", type=Path)
    parser.add_argument("--grid", action="append", default=[],
                        help="a sub-grid, e.g. dx=0;3,yaw=-30;0 (repeatable)")
    args = parser.parse_args()
    result = compare_grids(AeroTable.load(args.table), args.grid)
    print(f"{result['body']}: steady loads at {result['samples']} poses of the damping's coupled run")
    width = max(len(spec) for spec in result["grids"])
    print(f"{'grid':<{width}} {'feasible':>8} {'Fx rms N':>9} {'Fy rms N':>9} {'Mz rms N m':>11}")
    for spec, row in result["grids"].items():
        print(f"{spec:<{width}} {row['feasible']:>8} {row['rms_fx_n']:>9.0f} {row['rms_fy_n']:>9.0f} "
              f"{row['rms_mz_n_m']:>11.0f}")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
