"""Mesh motion and remesh transfer on the standard case (coarse preset, ~130k tets).

Times each piece the solver calls per coupling step (deformation, quality watch, ALE
geometry) and per remesh (transfer), and measures the GCL defect and the transfer's
conservation errors. The booster motion is a planar separation scaled from the one at
1.1 s (4.5 m in x, 1.3 m in y, 8 deg yaw): small enough here to keep the mesh valid.
Last line: one JSON object with units in the key names.
    python benchmarks/motion.py coarse                 # timings and errors
    python benchmarks/motion.py draft remesh-count     # remeshes over the whole motion
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from jettison.scenario import load_scenario
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.motion.deform import RigidBlendDeformation
from jettison.services.cfd.motion.gcl import AleGeometry, gcl_defect
from jettison.services.cfd.motion.geometry import moved_fv_mesh
from jettison.services.cfd.motion.rigid import RigidMotion
from jettison.services.cfd.motion.watch import QualityWatch
from jettison.services.cfd.remesh.transfer import transfer_solution

BOOSTERS = {"booster_right": 1.0, "booster_left": -1.0}


def motions(scenario: dict, s: float) -> dict:
    out = {}
    for name, side in BOOSTERS.items():
        c0 = np.array(scenario["bodies"][name]["cm_world"], float)
        yaw = np.radians(8.0 * s) * side
        rot = np.array([[np.cos(yaw), -np.sin(yaw), 0.0], [np.sin(yaw), np.cos(yaw), 0.0], [0, 0, 1.0]])
        out[name] = RigidMotion(rot, c0, c0 + np.array([4.5 * s, 1.3 * s * side, 0.0]))
    return out


def poses(motion: dict) -> dict:
    """generate_mesh poses (CM, quaternion (w, x, y, z)) of the planar (yaw-only) motions."""
    out = {}
    for name, m in motion.items():
        yaw = np.arctan2(m.rotation[1, 0], m.rotation[0, 0])
        out[name] = (m.cm_world, np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]))
    return out


def flow_state(x: np.ndarray) -> np.ndarray:
    """A smooth made-up flow around the free stream (rho, rho u, rho v, rho w, E), SI."""
    rho = 0.0757 * (1.0 + 0.3 * np.exp(-((x[:, 1] ** 2 + x[:, 2] ** 2) / 4.0)) * np.sin(0.5 * x[:, 0]))
    u = 473.2 * (1.0 - 0.1 * np.exp(-(x[:, 1] ** 2) / 2.0))
    p = 4728.9 * rho / 0.0757
    return np.column_stack([rho, rho * u, 0 * rho, 0 * rho, p / 0.4 + 0.5 * rho * u * u])


def timed(fn, repeat=3):
    fn()  # compile / warm
    started = time.perf_counter()
    for _ in range(repeat):
        out = fn()
    return out, (time.perf_counter() - started) / repeat


def main(preset: str = "coarse") -> dict:
    root = Path(__file__).resolve().parents[1]
    scenario = load_scenario(root / "config" / "standard.toml")
    raw = generate_mesh(scenario, preset)
    fv = build_fv_mesh(raw)
    print(f"mesh {preset}: {raw.tets.shape[0]} tets, {raw.nodes.shape[0]} nodes, {fv.n_faces} faces")
    started = time.perf_counter()
    deform = RigidBlendDeformation(raw)
    setup_s = time.perf_counter() - started
    dt = 1e-3
    s1, s2 = 0.002, 0.0025
    x1, deform_s = timed(lambda: deform.node_positions(motions(scenario, s1)))
    x2 = deform.node_positions(motions(scenario, s2))
    watch = QualityWatch(raw.nodes, raw.tets)
    report, watch_s = timed(lambda: QualityWatch.check(_fresh(watch, x1), x2))
    ale = AleGeometry(fv)
    ale.advance(x1, dt, "bdf2")
    geometry_s = timed(lambda: _fresh_ale(ale, x1).advance(x2, dt, "bdf2"))[1]
    step = _fresh_ale(ale, x1).advance(x2, dt, "bdf2")
    volume1 = moved_fv_mesh(fv, x1, ale.face_nodes).cell_volume  # in fv's cell order
    defect = gcl_defect(fv, volume1, step.volume_new, step.swept)
    gcl_relative = float(np.abs(defect).max() / step.volume_new.max())
    print(f"deformation setup {setup_s:.3f} s, per step {deform_s * 1e3:.1f} ms")
    print(f"watch per step {watch_s * 1e3:.1f} ms: {report.decision.value}, q_min now "
          f"{report.now.min_quality:.3f}, predicted {report.predicted.min_quality:.3f}, "
          f"limit {report.quality_limit:.3f}")
    print(f"ALE geometry per step {geometry_s * 1e3:.1f} ms; GCL defect max {gcl_relative:.2e} of max V")
    remesh_at = _first_remesh(scenario, deform, raw)
    print(f"march ds = 0.001 (4.5 mm in x per step): remesh asked after s = {remesh_at:.3f} "
          f"({4.5 * remesh_at * 100:.1f} cm in x, {1.3 * remesh_at * 100:.1f} cm in y)")
    # Remesh at the current poses, transfer from the deformed old mesh.
    old = build_fv_mesh(_moved(raw, x2))
    started = time.perf_counter()
    new_raw = generate_mesh(scenario, preset, poses=poses(motions(scenario, s2)))
    remesh_s = time.perf_counter() - started
    new = build_fv_mesh(new_raw)
    U_old = flow_state(old.cell_centroid)
    (U_new, tr), transfer_s = timed(lambda: transfer_solution(old, U_old, new), repeat=1)
    summary = tr.summary()
    print(f"remesh (gmsh) {remesh_s:.1f} s -> {new.n_cells} tets; transfer {transfer_s:.2f} s, "
          f"{tr.points_outside} quadrature points outside the old mesh")
    print(f"domain volume old {tr.volume_old_m3:.6f} m3, new {tr.volume_new_m3:.6f} m3")
    for key in ("relative_error_before", "relative_error_after"):
        print(key, {k: f"{v:.2e}" for k, v in summary[key].items()})
    scale = np.maximum(np.abs(U_old).max(axis=0), 1e-300)
    field_error = np.abs(U_new - flow_state(new.cell_centroid)).max(axis=0) / scale
    return {
        "preset": preset, "cells": int(raw.tets.shape[0]), "nodes": int(raw.nodes.shape[0]),
        "deform_setup_s": setup_s, "deform_step_ms": deform_s * 1e3, "watch_step_ms": watch_s * 1e3,
        "ale_geometry_step_ms": geometry_s * 1e3, "gcl_defect_max_relative": gcl_relative,
        "remesh_gmsh_s": remesh_s, "transfer_s": transfer_s, "transfer_cells_new": int(new.n_cells),
        "transfer_points_outside": tr.points_outside,
        "mass_error_before_relative": summary["relative_error_before"]["mass"],
        "mass_error_after_relative": summary["relative_error_after"]["mass"],
        "energy_error_before_relative": summary["relative_error_before"]["energy"],
        "energy_error_after_relative": summary["relative_error_after"]["energy"],
        "momentum_x_error_before_relative": summary["relative_error_before"]["momentum_x"],
        "momentum_x_error_after_relative": summary["relative_error_after"]["momentum_x"],
        "field_error_max_relative": float(field_error.max()),
        "first_remesh_fraction_of_final_motion": remesh_at,
    }


def _first_remesh(scenario, deform, raw, ds=0.001) -> float:
    """Fraction s of the 1.1 s motion at which the watch first asks for a remesh."""
    from jettison.services.cfd.motion.watch import Decision

    watch = QualityWatch(raw.nodes, raw.tets)
    for n in range(1, 1001):
        if watch.check(deform.node_positions(motions(scenario, n * ds))).decision is not Decision.KEEP:
            return n * ds
    return 1.0


def _moved(raw, nodes):
    from dataclasses import replace
    return replace(raw, nodes=nodes)


def _fresh(watch: QualityWatch, previous: np.ndarray) -> QualityWatch:
    watch.previous = previous
    return watch


def _fresh_ale(ale: AleGeometry, nodes: np.ndarray) -> AleGeometry:
    ale.nodes = nodes
    return ale


def remesh_count(preset: str, ds: float = 0.001) -> dict:
    """March s from 0 to 1 in steps ds (the motion scaled uniformly), remeshing when asked."""
    from jettison.services.cfd.motion.moving_mesh import MovingMesh
    from jettison.services.cfd.motion.watch import Decision

    root = Path(__file__).resolve().parents[1]
    scenario = load_scenario(root / "config" / "standard.toml")
    moving = MovingMesh(lambda p, box: generate_mesh(scenario, preset, p, box), poses(motions(scenario, 0.0)))
    at, started = [], time.perf_counter()
    for n in range(1, int(round(1.0 / ds)) + 1):
        step = moving.advance(poses(motions(scenario, n * ds)), 1e-3)
        if step.decision is Decision.REMESH_BEFORE:
            raise RuntimeError(f"mesh went bad unannounced at s = {n * ds}")
        if step.decision is Decision.REMESH_AFTER:
            moving.remesh(np.ones((moving.mesh.n_cells, 1)), gamma=None)
            at.append(round(n * ds, 4))
    wall = time.perf_counter() - started
    print(f"{preset}: {len(at)} remeshes for s = 0 .. 1 in steps of {ds}, at s = {at}; {wall:.0f} s")
    return {"preset": preset, "remeshes": len(at), "remesh_at_fraction": at, "march_wall_s": wall}


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[2] == "remesh-count":
        print(json.dumps(remesh_count(sys.argv[1])))
    else:
        print(json.dumps(main(sys.argv[1] if len(sys.argv) > 1 else "coarse")))
