"""The aerodynamic table built by our CFD, against independent CFD solves; its feasibility
mask against hand-computed distances; the standard case run with the committed table."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from jettison.interface.mcap_reader import read_messages
from jettison.launcher import Launcher
from jettison.scenario import load_scenario
from jettison.services.aero_table.build import build_table, feasibility_mask
from jettison.services.aero_table.table import AeroTable

CONFIG = Path(__file__).parents[1] / "config"
BOOSTERS = {"booster_right": 1.0, "booster_left": -1.0}  # mirror sign in y
IN_PLANE = {"Fx": 0, "Fy": 1, "Mz": 5}  # components of (force, moment) the motion uses

# A small copy of the standard configuration (the same radii, 0.05 m gap, Mach 1.6
# flow; bodies 6 m and 4 m long) so that a draft mesh has ~7k cells and a steady solve
# of ITERATIONS takes about a second. The booster's base is 2 m aft of its CM.
MINI = """
[run]
name = "aero-table-mini"
t_end = 0.01
coupling_dt = 1.0e-3
reference_body = "core"

[flow]
mach = 1.6
pressure = 4728.9
temperature = 217.65
gamma = 1.4
gas_constant = 287.053
direction_world = [1.0, 0.0, 0.0]

[participants.dynamics]
service = "dynamics"

[bodies.core]
mass = 5000.0
inertia_body = [[500.0, 0.0, 0.0], [0.0, 9000.0, 0.0], [0.0, 0.0, 9000.0]]
cm_world = [3.0, 0.0, 0.0]
fixed = true
[bodies.core.shape]
kind = "revolution"
nose_world = [0.0, 0.0, 0.0]
axis_world = [1.0, 0.0, 0.0]
segments = [{ kind = "cone", length = 1.5, radius_start = 0.0, radius_end = 0.75 },
            { kind = "cylinder", length = 4.5, radius = 0.75 }]
""" + "".join(f"""
[bodies.{name}]
mass = 500.0
inertia_body = [[60.0, 0.0, 0.0], [0.0, 700.0, 0.0], [0.0, 0.0, 700.0]]
cm_world = [3.5, {1.3 * sign}, 0.0]
[bodies.{name}.shape]
kind = "revolution"
nose_world = [1.5, {1.3 * sign}, 0.0]
axis_world = [1.0, 0.0, 0.0]
segments = [{{ kind = "cone", length = 0.75, radius_start = 0.0, radius_end = 0.5 }},
            {{ kind = "cylinder", length = 3.25, radius = 0.5 }}]
""" for name, sign in BOOSTERS.items()) + """
[cfd]
symmetry = ["z"]
iterations = 100
"""
PRESET = "draft"
# 2 nodes per axis. At dy = 0 both yaws swing the base into the core (2 sin 2° = 0.07 m
# > the 0.05 m gap): those 4 nodes are infeasible and filled from dy = 0.3.
GRID = {"dx_m": np.array([0.0, 0.2]), "dy_m": np.array([0.0, 0.3]),
        "yaw_deg": np.array([-4.0, -2.0])}


@pytest.fixture(scope="module")
def mini(tmp_path_factory) -> dict:
    path = tmp_path_factory.mktemp("mini") / "mini.toml"
    path.write_text(MINI)
    return load_scenario(path)


@pytest.fixture(scope="module")
def mini_journal(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("journal") / "mini.points.jsonl"


@pytest.fixture(scope="module")
def mini_table(mini, mini_journal, tmp_path_factory) -> AeroTable:
    """The real builder (worker process, file round trip) on the 2 x 2 x 2 grid."""
    table = build_table(mini, GRID, PRESET, workers=1, progress=lambda _line: None, journal=mini_journal)
    path = tmp_path_factory.mktemp("table") / "mini.npz"
    table.save(path)
    return AeroTable.load(path)


def independent_loads(scenario: dict, point: dict[str, float]) -> dict[str, np.ndarray]:
    """(Fx, Fy, Fz, Mx, My, Mz) of each booster from a mesh and steady solve of its own,
    the poses written out here (not the builder's poses_at) and the moments integrated
    about the posed CM directly (not moved from the t = 0 CM as the builder does)."""
    from jettison.services.cfd.mesh.generate import generate_mesh
    from jettison.services.cfd.steady_case import solve_steady_on_mesh

    poses, posed = {}, copy.deepcopy(scenario)
    for name, sign in BOOSTERS.items():
        position = np.asarray(scenario["bodies"][name]["cm_world"]) + [
            point["dx_m"], sign * point["dy_m"], 0.0]
        half_yaw = np.radians(sign * point["yaw_deg"]) / 2.0  # about z; quaternion (w, x, y, z)
        poses[name] = (position, np.array([np.cos(half_yaw), 0.0, 0.0, np.sin(half_yaw)]))
        posed["bodies"][name]["cm_world"] = position.tolist()
    raw = generate_mesh(scenario, PRESET, poses)  # bodies placed from the t = 0 CMs
    loads = solve_steady_on_mesh(posed, raw, progress=lambda _line: None)["loads"]
    return {name: np.concatenate([loads[name]["force"], loads[name]["moment"]])
            for name in BOOSTERS}


def table_loads(table: AeroTable, point: dict[str, float]) -> dict[str, np.ndarray]:
    return {name: np.concatenate(table.loads(name, point)[:2]) for name in BOOSTERS}


@pytest.mark.slow
def test_table_reproduces_the_cfd_at_its_grid_points(mini, mini_table):
    """Reference: an independent mesh and steady solve of a feasible node's pose, in this
    process. The solver is deterministic (same mesh, same iterations, elementwise
    kernels), so the table must equal it to round-off: 1e-9 of the load's size allows
    for the one cross product by which the builder moves the moment to the current CM.
    The infeasible nodes (dy = 0) hold exactly their fill source, the node at dy = 0.3."""
    np.testing.assert_array_equal(mini_table.feasible[:, 1, :], True)
    np.testing.assert_array_equal(mini_table.feasible[:, 0, :], False)
    node = {"dx_m": 0.2, "dy_m": 0.3, "yaw_deg": -4.0}
    reference = independent_loads(mini, node)
    for name, loads in table_loads(mini_table, node).items():
        scale = np.linalg.norm(reference[name][:3])
        np.testing.assert_allclose(loads[:3], reference[name][:3], rtol=0, atol=1e-9 * scale)
        np.testing.assert_allclose(loads[3:], reference[name][3:], rtol=0, atol=1e-9 * scale * 4.0)
        np.testing.assert_array_equal(mini_table.force[name][:, 0], mini_table.force[name][:, 1])
        assert mini_table.infeasible_support(node).size == 0


@pytest.mark.slow
def test_table_between_grid_points_within_the_interpolation_error(mini, mini_table):
    """Reference: an independent solve at the midpoint yaw = -3° between the nodes -4°
    and -2° (dx = 0, dy = 0.3 on grid lines: the interpolant is linear in yaw there).

    Linear interpolation errs at a midpoint by -(h²/8) f''(ξ). f'' is measured by the
    second difference D2 = f(-4°) - 2 f(-2°) + f(0°) (one more independent solve, at
    0°): D2 ≈ h² f'', so the smooth part of the error is D2/8; we allow twice that for
    f'' varying over the two intervals. Each pose is meshed afresh, so every solve also
    carries mesh noise that no interpolation removes: its size is measured by the
    mirror images, whose loads differ by noise only (|F_right - mirror(F_left)|, the
    largest over the four poses); the midpoint error may hold the noise of the midpoint
    and of the nodes, hence twice that. tolerance = |D2|/4 + 2 noise, per component."""
    line = [{"dx_m": 0.0, "dy_m": 0.3, "yaw_deg": yaw} for yaw in (-4.0, -2.0, 0.0, -3.0)]
    solved = [table_loads(mini_table, p) for p in line[:2]] + [independent_loads(mini, p)
                                                               for p in line[2:]]
    interpolated = table_loads(mini_table, line[3])
    mirror = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])  # y -> -y of force and moment
    noise = np.max([np.abs(s["booster_right"] - mirror * s["booster_left"]) for s in solved],
                   axis=0)
    for name in BOOSTERS:
        f = [s[name] for s in solved]
        tolerance = np.abs(f[0] - 2 * f[1] + f[2]) / 4 + 2 * noise
        error = np.abs(interpolated[name] - f[3])
        for component, k in IN_PLANE.items():
            assert error[k] <= tolerance[k], (name, component, error[k], tolerance[k])


def test_feasibility_mask_against_hand_computed_distances():
    """The standard geometry (core r = 0.75 m; booster r = 0.5 m on y = 1.30 m, base
    5 m aft of its CM; gap 0.05 m). Hand-computed clearances:
    - yaw 0, dy = 0.1: parallel cylinders, 1.40 - 0.5 - 0.75 = 0.150 m, feasible;
      dy = 0: the 0.050 m gap, feasible; dy = -0.045: 0.005 m, under the 1 cm margin.
    - yaw -5° (nose-out, the tail swings in), dy = 0: the base centre sits at
      CM + 5 (cos 5°, -sin 5°) = (17.481, 0.8642), its inward rim point 0.5 m further
      along (-sin 5°, -cos 5°) at (17.437, 0.3661), inside the core's cylinder by
      0.75 - 0.3661 = 0.3839 m: overlapping, infeasible. The same at dx = 1 (the base,
      at x = 18.44, is still beside the core's cylinder, which ends at 19).
    Tolerance 1 mm: the clearance search's accuracy (interface/clearance.py)."""
    scenario = load_scenario(CONFIG / "standard.toml")
    grid = {"dx_m": np.array([0.0, 1.0]), "dy_m": np.array([-0.045, 0.0, 0.1]),
            "yaw_deg": np.array([-5.0, 0.0])}
    clearance, feasible = feasibility_mask(scenario, grid)
    expected_yaw0 = np.array([0.005, 0.05, 0.15])
    rim_y = 1.3 + 5 * np.sin(np.radians(-5.0)) - 0.5 * np.cos(np.radians(5.0))
    for i in range(2):
        np.testing.assert_allclose(clearance[i, :, 1], expected_yaw0, atol=1e-3)
        np.testing.assert_array_equal(feasible[i, :, 1], [False, True, True])
        assert clearance[i, 1, 0] == pytest.approx(-(0.75 - rim_y), abs=1e-3)
        assert not feasible[i, 1, 0]


@pytest.fixture(scope="module")
def table_and_no_air_runs(tmp_path_factory):
    """config/standard-aerotable.toml, and the no-air standard case as in
    tests/test_standard_no_aero_run.py (config/standard.toml with --no-aero)."""
    out = tmp_path_factory.mktemp("aerotable")
    table = Launcher(CONFIG / "standard-aerotable.toml", out / "table", show_progress=False).run()
    no_air = Launcher(CONFIG / "standard.toml", out / "noair", no_aero=True,
                      show_progress=False).run()
    return table, no_air


@pytest.mark.slow
def test_table_run_moves_the_boosters_the_way_its_loads_push(table_and_no_air_runs):
    """Reference: momentum. The two runs differ by the aerodynamic loads, so at 1.1 s
    each booster's lateral velocity differs by the lateral aerodynamic impulse over its
    mass, J_y / m (J_y the time integral of the recorded Fy_world), and its yaw rate by
    J_Mz / Izz. Only through the changed pose do the other forces differ: before J2
    releases (0.16 s) the aft joint carries part of the early load (~300 N x 0.16 s,
    about 2 % of J_y here), and the springs (done by 0.3 s) push along directions that
    differ by under a degree. Hence: the same sign, and agreement within 10 %."""
    table, no_air = table_and_no_air_runs
    assert table.status == "completed", table.error
    assert no_air.status == "completed", no_air.error
    dt = 1e-3
    for name in BOOSTERS:
        body = load_scenario(CONFIG / "standard.toml")["bodies"][name]
        mass, izz = body["mass"], body["inertia_body"][2][2]
        loads = [r.message for r in read_messages(table.run_dir / "run.mcap", [f"loads/{name}"])]
        dv_aero = sum(m["force_world"][1] for m in loads) * dt / mass
        dr_aero = sum(m["moment_world"][2] for m in loads) * dt / izz
        air, none = table.summary["bodies"][name], no_air.summary["bodies"][name]
        dvy = air["velocity"][1] - none["velocity"][1]
        dr = air["angular_velocity"][2] - none["angular_velocity"][2]
        assert abs(dv_aero) > 0.1  # m/s: a real push, not noise
        assert np.sign(dvy) == np.sign(dv_aero) and dvy == pytest.approx(dv_aero, rel=0.1)
        assert np.sign(dr) == np.sign(dr_aero) and dr == pytest.approx(dr_aero, rel=0.1)


@pytest.mark.slow
def test_a_build_run_again_takes_every_point_from_its_journal(mini, mini_table, mini_journal):
    """The same build again (as after a kill) solves nothing: every feasible point comes
    from the journal the first build wrote, and the table is the same to the bit."""
    again = build_table(mini, GRID, PRESET, workers=1, progress=lambda _line: None, journal=mini_journal)
    assert again.provenance["points_from_journal"] == int(mini_table.feasible.sum()) > 0
    for name in BOOSTERS:
        np.testing.assert_array_equal(again.force[name], mini_table.force[name])
        np.testing.assert_array_equal(again.moment[name], mini_table.moment[name])


@pytest.mark.slow
def test_a_refusal_in_the_journal_is_kept_on_request_else_solved_again(mini, mini_table, mini_journal,
                                                                      tmp_path):
    """A journal whose last word on a feasible point is a solver refusal: with
    retry_refused=False that point stays refused (its reason in the provenance, its node
    filled by the fill rule) and nothing is solved; by default it is solved again, and
    that solve gives the first build's loads to the bit."""
    idx = next(tuple(int(i) for i in node) for node in np.argwhere(mini_table.feasible))
    journal = tmp_path / "refused.points.jsonl"
    journal.write_text(mini_journal.read_text() + json.dumps(
        {"idx": list(idx), "out": {"refused": "solver: stopped on cap (written by the test)"}}) + "\n")
    kept = build_table(mini, GRID, PRESET, workers=1, progress=lambda _line: None,
                       journal=journal, retry_refused=False)
    refused = kept.provenance["feasibility"]["refused"]
    assert [r["reason"] for r in refused] == ["solver: stopped on cap (written by the test)"]
    assert not kept.feasible[idx] and kept.feasible.sum() == mini_table.feasible.sum() - 1
    assert kept.provenance["points_from_journal"] == int(mini_table.feasible.sum())

    again = build_table(mini, GRID, PRESET, workers=1, progress=lambda _line: None, journal=journal)
    assert again.provenance["feasibility"]["refused"] == [] and again.feasible[idx]
    for name in BOOSTERS:
        np.testing.assert_array_equal(again.force[name][idx], mini_table.force[name][idx])
