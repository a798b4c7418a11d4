"""Mesh generation benchmark: cells, time and quality of each preset on the standard case.

Runs the domain of config/standard.toml (cfd.symmetry: the quarter y >= 0, z >= 0 since
25 December, the half z >= 0 before) at t = 0 poses.
The last line of output is one JSON object (units in the key names). Wall time
depends on the machine's load; the CPU time (all threads of this process) less so.

    /work/venv/bin/python benchmarks/mesh.py [--skip-fine]
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from jettison.scenario import load_scenario
from jettison.services.cfd.mesh.generate import PRESETS, generate_mesh

STANDARD = Path(__file__).resolve().parents[1] / "config" / "standard.toml"
GAP_SLAB = ((10.0, 16.0), (0.75, 0.80), (0.0, 0.05))  # x, y, z (m): core-booster gap


def gap_edge_m(mesh) -> float:
    """Median edge length (m) of the tets centred in a slab of the 0.05 m gap."""
    corners = mesh.nodes[mesh.tets]
    centre = corners.mean(axis=1)
    inside = np.all([(centre[:, k] > lo) & (centre[:, k] < hi)
                     for k, (lo, hi) in enumerate(GAP_SLAB)], axis=0)
    edges = np.linalg.norm(corners[inside][:, [0, 0, 0, 1, 1, 2]]
                           - corners[inside][:, [1, 2, 3, 2, 3, 3]], axis=2)
    return float(np.median(edges))


def main() -> None:
    scenario = load_scenario(STANDARD)
    generate_mesh(scenario, "draft")  # JIT and gmsh warm-up, not timed
    presets = ["coarse", "medium"] + ([] if "--skip-fine" in sys.argv else ["fine"])
    result = {}
    for preset in presets:
        started, started_cpu = time.perf_counter(), time.process_time()
        mesh = generate_mesh(scenario, preset)
        elapsed, cpu = time.perf_counter() - started, time.process_time() - started_cpu
        info = mesh.info
        print(f"{preset:7s} {info['cells']:8d} tets {info['nodes']:7d} nodes "
              f"{elapsed:6.1f} s (cpu {cpu:5.1f} s)  quality min {info['quality_min']:.3f} "
              f"mean {info['quality_mean']:.3f}  (<0.1: {info['quality_below_0p1']})  "
              f"gap edge {gap_edge_m(mesh) * 1000:.0f} mm  sizes {PRESETS[preset]}")
        result.update({f"{preset}_cells": info["cells"], f"{preset}_mesh_s": round(elapsed, 2),
                       f"{preset}_mesh_cpu_s": round(cpu, 2),
                       f"{preset}_min_quality": round(info["quality_min"], 4),
                       f"{preset}_gap_edge_m": round(gap_edge_m(mesh), 4)})
    print(json.dumps(result))


if __name__ == "__main__":
    main()
