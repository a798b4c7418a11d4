"""`jettison aero-table build`: fill a table from our own CFD's steady solutions.

Every grid point places the boosters as mirror images at that pose relative to the
core, meshes the configuration (gmsh, the scenario's preset), converges the steady
flow and records each booster's force and moment about its CM. Points are solved
in parallel processes; the table file records its provenance.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import time
from importlib import metadata
from pathlib import Path

import numpy as np

from .table import AXES, AeroTable

SPEC_HELP = "axis=start:stop:count,... over dx (m), dy (m), yaw (deg), e.g. dx=0:1:3,dy=0:0.5:3,yaw=0:4:3"


def parse_grid(spec: str) -> dict[str, np.ndarray]:
    """'dx=0:1:3,dy=0:0.5:2,yaw=0:4:3' -> {dx_m: [...], dy_m: [...], yaw_deg: [...]}"""
    names = {"dx": "dx_m", "dy": "dy_m", "yaw": "yaw_deg"}
    grid = {}
    for part in filter(None, (p.strip() for p in spec.split(","))):
        name, _, rng = part.partition("=")
        try:
            start, stop, count = rng.split(":")
            values = np.linspace(float(start), float(stop), int(count))
        except ValueError:
            raise ValueError(f"--grid {part!r}: expected axis=start:stop:count") from None
        if name not in names or int(count) < 2:
            raise ValueError(f"--grid {part!r}: axis must be one of {list(names)} with count >= 2")
        grid[names[name]] = values
    missing = [a for a in AXES if a not in grid]
    if missing:
        raise ValueError(f"--grid {spec!r}: missing axes {missing}")
    return {a: grid[a] for a in AXES}


def tabulated_bodies(scenario: dict) -> dict[str, float]:
    """Free bodies and their mirror sign (-1 for a body that starts at y < 0)."""
    return {n: (-1.0 if b["cm_world"][1] < 0 else 1.0)
            for n, b in scenario["bodies"].items() if not b["fixed"]}


def poses_at(scenario: dict, point: dict[str, float]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every tabulated body at the pose `point`, mirrored in y for the left ones."""
    poses = {}
    for name, mirror in tabulated_bodies(scenario).items():
        cm0 = np.asarray(scenario["bodies"][name]["cm_world"], float)
        position = cm0 + np.array([point["dx_m"], mirror * point["dy_m"], 0.0])
        half = np.radians(mirror * point["yaw_deg"]) / 2.0
        poses[name] = (position, np.array([np.cos(half), 0.0, 0.0, np.sin(half)]))
    return poses


def solve_point(task: tuple[dict, dict, str]) -> dict[str, tuple[list, list]]:
    """Steady loads of every tabulated body at one grid point (runs in a worker)."""
    from jettison.services.cfd.mesh.generate import generate_mesh
    from jettison.services.cfd.steady_case import solve_steady_on_mesh

    scenario, point, preset = task
    poses = poses_at(scenario, point)
    result = solve_steady_on_mesh(scenario, generate_mesh(scenario, preset, poses),
                                  progress=lambda _line: None)
    out = {}
    for name, (position, _q) in poses.items():
        loads = result["loads"][name]
        force, moment_t0 = np.asarray(loads["force"]), np.asarray(loads["moment"])
        # The solver takes moments about the t = 0 CM; move them to the current CM.
        cm0 = np.asarray(scenario["bodies"][name]["cm_world"], float)
        moment = moment_t0 + np.cross(cm0 - position, force)
        out[name] = (force.tolist(), moment.tolist())
    return out


def build_table(scenario: dict, grid: dict[str, np.ndarray], preset: str, workers: int = 2,
                progress=print) -> AeroTable:
    shape = tuple(len(v) for v in grid.values())
    nodes = list(np.ndindex(*shape))
    tasks = [(scenario, {a: float(grid[a][i]) for a, i in zip(grid, idx, strict=True)}, preset)
             for idx in nodes]
    bodies = tabulated_bodies(scenario)
    force = {b: np.zeros((*shape, 3)) for b in bodies}
    moment = {b: np.zeros((*shape, 3)) for b in bodies}
    started = time.monotonic()
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        for done, (idx, loads) in enumerate(zip(nodes, pool.imap(solve_point, tasks), strict=True), 1):
            for b, (f, m) in loads.items():
                force[b][idx], moment[b][idx] = f, m
            elapsed = time.monotonic() - started
            progress(f"aero-table: {done}/{len(nodes)} points, {elapsed:.0f} s, "
                     f"about {elapsed * (len(nodes) - done) / done:.0f} s left")
    return AeroTable(grid, force, moment, bodies, provenance(scenario, grid, preset))


def provenance(scenario: dict, grid: dict, preset: str) -> dict:
    body = json.dumps({k: v for k, v in scenario.items() if k != "meta"}, sort_keys=True)
    return {"scenario": scenario["run"]["name"], "scenario_files": scenario["meta"]["files"],
            "scenario_sha256": hashlib.sha256(body.encode()).hexdigest(),
            "mesh_preset": preset, "flow": scenario.get("flow"),
            "grid": {k: v.tolist() for k, v in grid.items()},
            "solver": f"jettison {metadata.version('jettison')} cfd",
            "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}


def add_cli(subparsers) -> None:
    table = subparsers.add_parser("aero-table", help="aerodynamic tables from the CFD")
    sub = table.add_subparsers(dest="aero_table_command", required=True)
    build = sub.add_parser("build", help="fill a table from steady CFD solutions")
    build.add_argument("scenario")
    build.add_argument("--grid", required=True, help=SPEC_HELP)
    build.add_argument("--preset", default=None, help="mesh preset (default: the scenario's)")
    build.add_argument("--workers", type=int, default=2)
    build.add_argument("--out", required=True, help="the table file (.npz)")
    build.set_defaults(func=_cmd_build)


def _cmd_build(args) -> int:
    from jettison.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    grid = parse_grid(args.grid)
    preset = args.preset or scenario["cfd"]["preset"]
    table = build_table(scenario, grid, preset, args.workers,
                        progress=lambda line: print(line, flush=True))
    table.save(Path(args.out))
    print(json.dumps({"out": args.out, "points": int(np.prod([len(v) for v in grid.values()])),
                      "bodies": table.bodies}))
    return 0
