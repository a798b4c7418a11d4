"""`jettison aero-table damping`: a table's rate damping, identified from a coupled run.

Along a coupled run the CFD's loads differ from the steady loads at the same poses by
what the motion adds (and by the coupled run's own discretisation noise, chiefly the
jump at each remesh). Every `every_s` of the run, a steady solve at the pose the CFD
stepped with (the run's own scenario and mesh preset, build.solve_point) gives that
difference; its yaw moment, regressed on the yaw rate relative to the core by least
squares through the origin, is the damping derivative N_r, stored as D_zz (table.py).

Only D_zz: a case that moves in its plane never exercises the pitch and roll rates, so
the other entries stay zero. The fit's standard error and the share of the moment
difference it explains are recorded with it (provenance "rate_damping"), with every
sample, so that a reader sees how well one coefficient describes the difference.
"""

from __future__ import annotations

import json
import multiprocessing
from pathlib import Path

import numpy as np

from jettison.interface import frames, topics
from jettison.interface.mcap_reader import read_messages
from jettison.services.coordinator.schedule import step_seen

from .build import solve_point, tabulated_bodies
from .table import AeroTable, pose_coordinates


def motion_samples(run_dir: Path, scenario: dict, body: str, every_s: float) -> list[dict]:
    """Every `every_s` s of the run: the pose (table coordinates) and angular velocity
    relative to the core (core axes, rad/s) that the air's loads answered, and their
    moment about the CM (core axes, N m), for `body` at y > 0."""
    reference = scenario["run"]["reference_body"]
    bodies = scenario["bodies"]
    initial = np.asarray(bodies[body]["cm_world"], float) - np.asarray(bodies[reference]["cm_world"], float)
    states, loads = {}, {}
    keys = [topics.state(reference), topics.state(body), topics.loads(body)]
    for rec in read_messages(run_dir / "run.mcap", keys):
        (loads if rec.suffix == keys[2] else states)[(rec.suffix, rec.message["step"])] = rec.message
    if not loads or not states:
        raise ValueError(f"{run_dir}: no loads or no states of {body} recorded")
    stages = {name: p["stage"] for name, p in scenario["participants"].items()}
    writer, reader = (stages[next(iter(m.values()))["sender"]] for m in (states, loads))
    samples, next_t = [], every_s
    for (_, step), load in sorted(loads.items(), key=lambda item: item[0][1]):
        seen = step_seen(writer, reader, step)  # the states these loads answered
        ref, state = states.get((keys[0], seen)), states.get((keys[1], seen))
        if ref is None or state is None or state["t"] < next_t - 1e-9:
            continue
        next_t += every_s
        rotation = frames.quat_to_matrix(ref["orientation_wxyz"])
        rel = frames.relative_motion(ref, state)
        omega = rotation.T @ (state["angular_velocity_world"] - ref["angular_velocity_world"])
        samples.append({"t": float(state["t"]),
                        "point": pose_coordinates(rel["position"], rel["yaw_deg"], initial, 1.0),
                        "omega_rel_core": omega.tolist(),
                        "coupled_moment_core": (rotation.T @ load["moment_world"]).tolist()})
    return samples


def fit_rate_damping(rates: np.ndarray, moment_differences: np.ndarray) -> dict:
    """N_r of dM = N_r r by least squares through the origin, its standard error, and the
    rms of dM before and after removing N_r r."""
    r, dm = np.asarray(rates, float), np.asarray(moment_differences, float)
    if len(r) < 2 or not np.any(r):
        raise ValueError(f"need at least two samples with a yaw rate, got rates {r.tolist()}")
    n_r = float(r @ dm / (r @ r))
    residual = dm - n_r * r
    stderr = float(np.sqrt(residual @ residual / (len(r) - 1) / (r @ r)))
    return {"n_r_n_m_s": n_r, "stderr_n_m_s": stderr, "samples": len(r),
            "rms_before_n_m": float(np.sqrt(np.mean(dm**2))),
            "rms_after_n_m": float(np.sqrt(np.mean(residual**2)))}


def steady_loads(scenario: dict, body: str, points: list[dict], workers: int = 2) -> list[tuple[list, list]]:
    """The steady CFD (force, moment about the CM) of `body` at each pose, core axes, on
    the scenario's mesh preset: one build.solve_point per pose, `workers` at once."""
    tasks = [(scenario, point, scenario["cfd"]["preset"]) for point in points]
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        solved = pool.map(solve_point, tasks)
    refused = [(p, out["refused"]) for p, out in zip(points, solved, strict=True) if "refused" in out]
    if refused:
        raise RuntimeError(f"steady solves refused: {refused}")
    return [out["loads"][body] for out in solved]


def identify(table: AeroTable, run_dir: Path, every_s: float = 0.05, workers: int = 2,
             progress=print, steady=steady_loads) -> dict:
    """The fit (fit_rate_damping) of the run's coupled yaw moment less the steady one at the
    same poses (`steady(scenario, body, points, workers)`), with every sample, and how well
    the table interpolates those steady loads (interpolation_error)."""
    from jettison.verification.uncertainty import with_new_defaults

    # A run resolved before a [cfd] key existed solves steadily as that key's default does.
    scenario = with_new_defaults(json.loads((run_dir / "scenario.json").read_text()))
    body = next(b for b, mirror in tabulated_bodies(scenario).items() if mirror > 0)
    samples = motion_samples(run_dir, scenario, body, every_s)
    progress(f"aero-table damping: {len(samples)} steady solves "
             f"({scenario['cfd']['preset']}) along {run_dir}")
    solved = steady(scenario, body, [s["point"] for s in samples], workers)
    for sample, (force, moment) in zip(samples, solved, strict=True):
        sample["steady_force_core"], sample["steady_moment_core"] = list(force), list(moment)
    rates = np.array([s["omega_rel_core"][2] for s in samples])
    differences = np.array([s["coupled_moment_core"][2] - s["steady_moment_core"][2] for s in samples])
    return fit_rate_damping(rates, differences) | {
        "run": str(run_dir), "body": body, "mesh_preset": scenario["cfd"]["preset"], "every_s": every_s,
        "table_scenario": table.provenance.get("scenario"),
        "interpolation": interpolation_error(table, body, samples), "samples_detail": samples}


def interpolation_error(table: AeroTable, body: str, samples: list[dict]) -> dict:
    """The table's interpolated steady loads (no damping) against the steady solutions at
    the samples' poses: rms of the difference in F_x, F_y (N) and M_z (N m), and each as a
    share of the steady load's rms. What it measures is the grid's spacing and each pose's
    own mesh noise together (the nodes and the samples are all solved on their own mesh)."""
    errors, values = [], []
    for sample in samples:
        force, moment, _outside = table.loads(body, sample["point"])
        table_loads = np.array([force[0], force[1], moment[2]])
        steady = np.array([sample["steady_force_core"][0], sample["steady_force_core"][1],
                           sample["steady_moment_core"][2]])
        errors.append(table_loads - steady)
        values.append(steady)
    rms_error = np.sqrt(np.mean(np.square(errors), axis=0))
    rms_value = np.sqrt(np.mean(np.square(values), axis=0))
    out = {"samples": len(samples)}
    for i, (load, unit) in enumerate((("fx", "n"), ("fy", "n"), ("mz", "n_m"))):
        out[f"rms_{load}_{unit}"] = float(rms_error[i])
        out[f"rms_{load}_share"] = float(rms_error[i] / rms_value[i])
    return out


def with_damping(table: AeroTable, identified: dict) -> AeroTable:
    """The table with D_zz = the identified N_r and the identification in its provenance."""
    damping = np.zeros((3, 3))
    damping[2, 2] = identified["n_r_n_m_s"]
    return AeroTable(table.axes, table.force, table.moment, table.mirror,
                     table.provenance | {"rate_damping": identified}, table.feasible, damping)


def add_cli(sub) -> None:
    damping = sub.add_parser("damping", help="identify a table's yaw-rate damping from a coupled run")
    damping.add_argument("table", help="the table file (.npz) to add it to")
    damping.add_argument("--run", required=True, help="a coupled run's directory (run.mcap, scenario.json)")
    damping.add_argument("--every", type=float, default=0.05, help="sample spacing along the run, s")
    damping.add_argument("--workers", type=int, default=2)
    damping.add_argument("--out", required=True, help="the table file to write (.npz)")
    damping.set_defaults(func=_cmd_damping)


def _cmd_damping(args) -> int:
    table = AeroTable.load(args.table)
    identified = identify(table, Path(args.run), args.every, args.workers,
                          progress=lambda line: print(line, flush=True))
    with_damping(table, identified).save(Path(args.out))
    print(json.dumps({k: v for k, v in identified.items() if k != "samples_detail"} | {"out": args.out}))
    return 0
