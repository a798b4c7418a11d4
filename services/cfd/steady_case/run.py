"""`jettison cfd steady SCENARIO`: the steady flow of a scenario at its t = 0 poses.

Meshes the scenario (mesh.generate), builds the finite-volume mesh, starts from the
free stream of [flow], converges with the [cfd] settings (see settings.py and
docs/numerics.md) and integrates the loads on every body about its CM (world frame,
whole body even on a half domain), in total and by wall part (nose, afterbody, base).
"""

from __future__ import annotations

import json
import time

import numpy as np

from ..euler.base_pressure import loads_pressure
from ..euler.gas import free_stream_from_flow
from ..euler.loads import integrate_loads, loaded_bodies
from ..euler.residual import SpatialOperator
from ..mesh.finite_volume import build_fv_mesh
from ..mesh.presets import PRESETS
from ..settings import CfdSettings
from ..time.settled import monitor_for
from ..time.steady import SteadySolver, steady_record


def body_moment_points(scenario: dict, mesh) -> dict[str, np.ndarray]:
    """CM (world, m) of every scenario body whose loads the mesh gives (walls, images)."""
    loaded = loaded_bodies(mesh)
    return {name: np.asarray(body["cm_world"], float)
            for name, body in scenario.get("bodies", {}).items() if name in loaded}


def solve_steady_on_mesh(scenario: dict, raw_mesh, progress=print) -> dict:
    """Converge the steady flow on a given RawMesh; the run_steady result without mesh_s."""
    settings = CfdSettings.from_scenario(scenario)
    started = time.perf_counter()
    free_stream = free_stream_from_flow(scenario["flow"])
    mesh = build_fv_mesh(raw_mesh, order_along=free_stream.velocity_world,
                         sweep_blocks=settings.steady.sweep_blocks)
    op = SpatialOperator(mesh, free_stream, settings.operator)
    U = np.tile(free_stream.conservative(), (mesh.n_cells, 1))
    monitor = monitor_for(op, scenario, settings.steady)
    result = SteadySolver(op, settings.steady).solve(U, progress=progress, loads=monitor)
    pressure = loads_pressure(mesh, op.face_flux, free_stream, settings.loads.base_pressure)
    loads = integrate_loads(mesh, pressure, free_stream.pressure, body_moment_points(scenario, mesh))
    return {"cells": mesh.n_cells, **steady_record(result),
            "wall_s": round(time.perf_counter() - started, 3), "loads": loads}


def run_steady(scenario: dict, preset: str = "coarse", progress=print) -> dict:
    """Mesh the scenario with `preset`, converge its steady flow, return cells,
    iterations, residual_drop, wall_s, mesh_s and loads {body: {force N, moment N m}}."""
    from jettison.services.cfd.mesh.generate import generate_mesh

    started = time.perf_counter()
    raw = generate_mesh(scenario, preset)
    mesh_s = time.perf_counter() - started
    progress(f"mesh: {raw.tets.shape[0]} tets ({preset}) in {mesh_s:.1f} s")
    result = solve_steady_on_mesh(scenario, raw, progress)
    result["mesh_s"] = round(mesh_s, 3)
    return result


def add_cli(subparsers) -> None:
    """Register `cfd steady SCENARIO [--preset coarse|medium|fine]`."""
    cfd = subparsers.add_parser("cfd", help="the CFD solver on its own")
    sub = cfd.add_subparsers(dest="cfd_command", required=True)
    steady = sub.add_parser("steady", help="steady flow at the t = 0 poses; last line: JSON")
    steady.add_argument("scenario", help="scenario TOML")
    steady.add_argument("--preset", default=None, choices=tuple(PRESETS),
                        help="mesh preset (default: the scenario's [cfd] preset or coarse)")
    steady.set_defaults(func=_cmd_steady)


def _cmd_steady(args) -> int:
    from jettison.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    preset = args.preset or scenario["cfd"]["preset"]
    result = run_steady(scenario, preset, progress=lambda line: print(line, flush=True))
    print(json.dumps(result))
    return 0
