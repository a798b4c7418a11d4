"""`jettison aero-table build`: fill a table from our own CFD's steady solutions.

Every grid point places the boosters as mirror images at that pose relative to the
core. Poses where a booster comes closer to another body than
feasibility.MIN_CLEARANCE_M are marked infeasible before any meshing; every other
point is meshed (gmsh, the chosen preset), its steady flow converged with the
scenario's [cfd] settings, and each booster's force and moment about its CM
recorded. A point the mesher or the solver refuses (a pose outside the far field, a
solve that fails or gives loads that are not finite) is marked infeasible too, with
the reason in the provenance and on the progress line; the others go on. Infeasible
nodes are filled by feasibility.fill_infeasible (the nearest feasible node outward in
dy). Points are solved in parallel processes; the table file records its provenance.

A build takes hours on the default mesh (two on 2 cores), so each point's result is
appended to a journal beside the output (OUT.points.jsonl, journal.py) as it comes: the
same command run again after a crash or a kill solves only the points the journal
lacks, and those the solver refused unless --keep-refused (the journal's first line
names the scenario, grid, preset and clearance it belongs to; another one is not used),
and the journal is removed once the table is written.
"""

from __future__ import annotations

import json
import multiprocessing
import subprocess
import time
from importlib import metadata
from pathlib import Path

import numpy as np

from .feasibility import MIN_CLEARANCE_M, PoseClearance, fill_infeasible
from .journal import PointJournal, journal_key, scenario_digest
from .table import AXES, AeroTable

FILL_RULE = ("an infeasible node takes the loads of the first feasible node at larger dy in "
             "its (dx, yaw) column, else of the feasible node nearest in grid index distance")

SPEC_HELP = ("axis=start:stop:count or axis=v1;v2;..., comma-separated, over dx (m), dy (m), yaw (deg), "
             "e.g. dx=0:1:3,dy=0;0.1;0.5,yaw=0:4:3")


def parse_grid(spec: str, partial: bool = False) -> dict[str, np.ndarray]:
    """'dx=0:1:3,dy=0;0.1;0.5,yaw=0:4:3' -> {dx_m: [0, 0.5, 1], dy_m: [0, 0.1, 0.5], ...}:
    evenly spaced (start:stop:count) or listed (increasing values; nodes where the loads
    change fastest, near the core). `partial`: the axes not given are left out."""
    names = {"dx": "dx_m", "dy": "dy_m", "yaw": "yaw_deg"}
    grid = {}
    for part in filter(None, (p.strip() for p in spec.split(","))):
        name, _, rng = part.partition("=")
        values = _axis_values(part, rng)
        if name not in names or len(values) < 2 or np.any(np.diff(values) <= 0):
            raise ValueError(f"--grid {part!r}: axis must be one of {list(names)} "
                             "with >= 2 increasing values")
        grid[names[name]] = values
    missing = [a for a in AXES if a not in grid]
    if missing and not partial:
        raise ValueError(f"--grid {spec!r}: missing axes {missing}")
    return {a: grid[a] for a in AXES if a in grid}


def _axis_values(part: str, rng: str) -> np.ndarray:
    try:
        if ";" in rng:
            return np.array([float(v) for v in rng.split(";")])
        start, stop, count = rng.split(":")
        return np.linspace(float(start), float(stop), int(count))
    except ValueError:
        raise ValueError(f"--grid {part!r}: expected axis=start:stop:count or axis=v1;v2;...") from None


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


#: The scheme a pose is solved again with when the scenario's fails on it: on the coarse
#: mesh the block scheme (CFL 100) stalled at 1.5 orders and then diverged at a pose with
#: a 4 cm gap between a booster's tail and the core (dx 1.5 m, dy 0.6 m, yaw -7 deg),
#: where LU-SGS at its CFL of 20 reached the loads stop in 445 iterations. A steady
#: solution does not depend on the pseudo-time path to it, so the retry changes no answer
#: beyond the loads stop's tolerance; the solve record names it.
FALLBACK_CFD = {"scheme": "lusgs"}
#: The first attempt's iteration cap: on the coarse mesh the block scheme reached the
#: loads stop in 110-200 iterations at every pose it converged, and at the poses where it
#: stalled it stalled from the start (1.5 orders by iteration 50), so 500 tells a stall
#: without spending the scenario's 2000 (15-25 min) on it.
FIRST_ATTEMPT_ITERATIONS = 500


def solve_point(task: tuple[dict, dict, str]) -> dict:
    """Steady loads of every tabulated body at one grid point (runs in a worker):
    {"loads": {body: (force, moment)}, "solve": {cells, iterations, residual_drop,
    stopped_on, wall_s[, fallback]}}, or {"refused": reason} when the mesher refuses the
    pose or the solve fails with the scenario's settings and with FALLBACK_CFD's."""
    from jettison.services.cfd.mesh.errors import MeshInputError
    from jettison.services.cfd.mesh.generate import generate_mesh

    scenario, point, preset = task
    poses = poses_at(scenario, point)
    try:
        raw = generate_mesh(scenario, preset, poses)
    except MeshInputError as error:
        return {"refused": f"mesh: {error}"}
    fallback = {k: v for k, v in FALLBACK_CFD.items() if scenario["cfd"].get(k) != v}
    first_cfd = scenario["cfd"]
    if fallback:  # then a stall need not run to the scenario's cap
        first_cfd = {**first_cfd, "iterations": min(first_cfd["iterations"], FIRST_ATTEMPT_ITERATIONS)}
    out = _solved({**scenario, "cfd": first_cfd}, raw, poses, accept_cap=not fallback)
    if "refused" in out and fallback:
        first = out["refused"]
        out = _solved({**scenario, "cfd": {**scenario["cfd"], **fallback}}, raw, poses, accept_cap=True)
        if "refused" in out:
            return {"refused": f"{first}; with {fallback}: {out['refused']}"}
        out["solve"]["fallback"] = {"cfd": fallback, "first_attempt": first}
    return out


def _solved(scenario: dict, raw, poses: dict, accept_cap: bool) -> dict:
    """{"loads", "solve"} of one steady solve, or {"refused": "solver: why"} when it raises,
    diverges, gives loads that are not finite or, unless `accept_cap` (the last attempt,
    on the scenario's own cap: its stop is in the solve record), ends on the cap."""
    from jettison.services.cfd.steady_case import solve_steady_on_mesh

    try:
        result = solve_steady_on_mesh(scenario, raw, progress=lambda _line: None)
    except Exception as error:  # one pose's failure is recorded, the other poses go on
        cause = error.__cause__ or error.__context__
        reason = f"{type(error).__name__}: {error}" + (f" ({type(cause).__name__}: {cause})" if cause else "")
        return {"refused": f"solver: {reason}"}
    if result["stopped_on"] == "diverged" or (result["stopped_on"] == "cap" and not accept_cap):
        return {"refused": f"solver: stopped on {result['stopped_on']} after {result['iterations']} "
                           f"iterations, residual down {result['residual_drop']} orders"}
    loads = point_loads(scenario, poses, result["loads"])
    if not np.all(np.isfinite([v for f, m in loads.values() for v in f + m])):
        return {"refused": "solver: loads not finite"}
    return {"loads": loads, "solve": {k: result[k] for k in
                                      ("cells", "iterations", "residual_drop", "stopped_on", "wall_s")}}


def point_loads(scenario: dict, poses: dict, solved: dict) -> dict[str, tuple[list, list]]:
    """Each posed body's (force, moment about its current CM) from the solver's loads."""
    out = {}
    for name, (position, _q) in poses.items():
        loads = solved[name]
        force, moment_t0 = np.asarray(loads["force"]), np.asarray(loads["moment"])
        # The solver takes moments about the t = 0 CM; move them to the current CM.
        cm0 = np.asarray(scenario["bodies"][name]["cm_world"], float)
        moment = moment_t0 + np.cross(cm0 - position, force)
        out[name] = (force.tolist(), moment.tolist())
    return out


def feasibility_mask(scenario: dict, grid: dict[str, np.ndarray],
                     min_clearance_m: float = MIN_CLEARANCE_M) -> tuple[np.ndarray, np.ndarray]:
    """(clearance m, feasible) over the grid: the smallest clearance of the posed bodies."""
    shape = tuple(len(v) for v in grid.values())
    pose_clearance = PoseClearance(scenario)
    clearance = np.zeros(shape)
    for idx in np.ndindex(*shape):
        clearance[idx] = pose_clearance(poses_at(scenario, grid_point(grid, idx)))
    return clearance, clearance >= min_clearance_m


def grid_point(grid: dict[str, np.ndarray], idx: tuple) -> dict[str, float]:
    return {a: float(grid[a][i]) for a, i in zip(grid, idx, strict=True)}


def build_table(scenario: dict, grid: dict[str, np.ndarray], preset: str, workers: int = 2,
                progress=print, min_clearance_m: float = MIN_CLEARANCE_M,
                journal: Path | None = None, retry_refused: bool = True) -> AeroTable:
    shape = tuple(len(v) for v in grid.values())
    clearance, feasible = feasibility_mask(scenario, grid, min_clearance_m)
    nodes = [tuple(int(i) for i in idx) for idx in np.argwhere(feasible)]
    progress(f"aero-table: {feasible.sum()} of {feasible.size} points feasible "
             f"(clearance >= {min_clearance_m} m); solving those")
    bodies = tabulated_bodies(scenario)
    loads = {b: np.zeros((*shape, 6)) for b in bodies}
    solves, refused = [], []
    book = PointJournal(journal, journal_key(scenario, grid, preset, min_clearance_m))
    known = book.start()
    if known:
        progress(f"aero-table: {len(known)} points from the journal {journal}")
    started = time.monotonic()
    # A pose the solver refused is tried again (the code may have changed since) unless
    # the user keeps the refusal (a pose known not to converge costs half an hour); one
    # the mesher refused is not (its far field and the pose decide that alone).
    if retry_refused:
        known = {idx: out for idx, out in known.items() if not out.get("refused", "").startswith("solver:")}
    todo = [idx for idx in nodes if idx not in known]
    tasks = [(idx, (scenario, grid_point(grid, idx), preset)) for idx in todo]
    results = dict(known)
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        for done, (idx, out) in enumerate(pool.imap_unordered(_solve_indexed, tasks), 1):
            results[idx] = out
            book.add(idx, out)
            if "refused" in out:
                progress(f"aero-table: point {grid_point(grid, idx)} refused: {out['refused']}")
            elapsed = time.monotonic() - started
            progress(f"aero-table: {len(known) + done}/{len(nodes)} points, {elapsed:.0f} s, "
                     f"about {elapsed * (len(todo) - done) / done:.0f} s left")
    for idx in nodes:
        out, point = results[idx], grid_point(grid, idx)
        if "refused" in out:
            feasible[idx] = False
            refused.append({"point": point, "reason": out["refused"]})
            continue
        for b, (f, m) in out["loads"].items():
            loads[b][idx] = np.concatenate([f, m])
        solves.append({"point": point, **out["solve"]})
    loads = {b: fill_infeasible(v, feasible, AXES.index("dy_m")) for b, v in loads.items()}
    info = provenance(scenario, grid, preset) | {
        "feasibility": {"min_clearance_m": min_clearance_m, "fill": FILL_RULE,
                        "feasible_points": int(feasible.sum()), "points": int(feasible.size),
                        "clearance_m": np.round(clearance, 5).tolist(), "refused": refused},
        "solves": solves, "build_s": round(time.monotonic() - started, 1),
        "points_from_journal": len(known)}
    return AeroTable(grid, {b: v[..., :3] for b, v in loads.items()},
                     {b: v[..., 3:] for b, v in loads.items()}, bodies, info, feasible)


def _solve_indexed(task: tuple[tuple, tuple]) -> tuple[tuple, dict]:
    idx, point_task = task
    return idx, solve_point(point_task)


def provenance(scenario: dict, grid: dict, preset: str) -> dict:
    return {"scenario": scenario["run"]["name"], "scenario_files": scenario["meta"]["files"],
            "scenario_sha256": scenario_digest(scenario),
            "mesh_preset": preset, "flow": scenario.get("flow"), "cfd": scenario.get("cfd"),
            "grid": {k: v.tolist() for k, v in grid.items()},
            "solver": f"jettison {metadata.version('jettison')} cfd", "source": source_revision(),
            "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}


def source_revision() -> dict | None:
    """The git commit of this checkout and whether its CFD sources differ from it."""
    root = Path(__file__).resolve().parents[2]
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True,
                                text=True, check=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "services/cfd"], cwd=root,
                               capture_output=True, text=True, check=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return None  # not a git checkout (an installed package): the version says enough
    return {"commit": commit, "cfd_modified": sorted(line[3:] for line in dirty.splitlines())}


def add_cli(subparsers) -> None:
    table = subparsers.add_parser("aero-table", help="aerodynamic tables from the CFD")
    sub = table.add_subparsers(dest="aero_table_command", required=True)
    build = sub.add_parser("build", help="fill a table from steady CFD solutions")
    build.add_argument("scenario")
    build.add_argument("--grid", required=True, help=SPEC_HELP)
    build.add_argument("--preset", default=None, help="mesh preset (default: the scenario's)")
    build.add_argument("--workers", type=int, default=2)
    build.add_argument("--out", required=True, help="the table file (.npz)")
    build.add_argument("--journal", help="each solved pose, to resume from (default: OUT.points.jsonl)")
    build.add_argument("--keep-refused", action="store_true",
                       help="do not solve again the poses the journal records as refused by the solver")
    build.set_defaults(func=_cmd_build)
    from .damping import add_cli as add_damping_cli  # damping.py imports this module

    add_damping_cli(sub)


def _cmd_build(args) -> int:
    from jettison.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    grid = parse_grid(args.grid)
    preset = args.preset or scenario["cfd"]["preset"]
    journal = Path(args.journal) if args.journal else Path(args.out).with_suffix(".points.jsonl")
    table = build_table(scenario, grid, preset, args.workers,
                        progress=lambda line: print(line, flush=True), journal=journal,
                        retry_refused=not args.keep_refused)
    table.save(Path(args.out))
    journal.unlink(missing_ok=True)
    feasibility = table.provenance["feasibility"]
    print(json.dumps({"out": args.out, "points": feasibility["points"],
                      "feasible_points": feasibility["feasible_points"],
                      "refused_points": len(feasibility["refused"]),
                      "build_s": table.provenance["build_s"], "bodies": table.bodies}))
    return 0
