"""The aerodynamic-table provider: interpolation exactness, file round trip, in a run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jettison.launcher import Launcher
from jettison.services.aero_table.table import AeroTable

CONFIG = Path(__file__).parents[1] / "config"
AXES = {"dx_m": np.linspace(-1.0, 3.0, 5), "dy_m": np.array([0.0, 0.5, 1.5, 3.0]),
        "yaw_deg": np.linspace(-2.0, 12.0, 8)}


def tabulate(f) -> np.ndarray:
    grid = np.meshgrid(*AXES.values(), indexing="ij")
    return np.stack([f(*grid) * (k + 1) for k in range(3)], axis=-1)


def table_of(f, g) -> AeroTable:
    return AeroTable(dict(AXES), {"b": tabulate(f)}, {"b": tabulate(g)}, {"b": 1.0},
                     {"source": "test"})


def trilinear(x, y, z):
    return 3.0 + 2.0 * x - y + 0.5 * z + 0.7 * x * y - 0.2 * y * z + 0.05 * x * y * z


def test_multilinear_data_is_reproduced_everywhere():
    """A trilinear function is in the interpolant's space: exact off the grid too."""
    table = table_of(trilinear, lambda x, y, z: -trilinear(x, y, z))
    rng = np.random.default_rng(3)
    for _ in range(200):
        p = {k: rng.uniform(v[0], v[-1]) for k, v in AXES.items()}
        force, moment, outside = table.loads("b", p)
        expected = trilinear(*p.values()) * np.array([1.0, 2.0, 3.0])
        np.testing.assert_allclose(force, expected, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(moment, -expected, rtol=1e-12, atol=1e-12)
        assert not outside


def test_interpolation_equals_scipys_on_arbitrary_data_nodes_and_edges_included():
    """A second method: scipy's RegularGridInterpolator on random node values, at random
    points, at nodes and on the grid's faces (where a cell's upper corner has weight 0 or 1)."""
    from scipy.interpolate import RegularGridInterpolator

    rng = np.random.default_rng(11)
    force, moment = rng.normal(size=(5, 4, 8, 3)), rng.normal(size=(5, 4, 8, 3))
    table = AeroTable(dict(AXES), {"b": force}, {"b": moment}, {"b": 1.0}, {"source": "test"})
    scipy_ = RegularGridInterpolator(tuple(AXES.values()), np.concatenate([force, moment], axis=-1))
    points = [{k: rng.uniform(v[0], v[-1]) for k, v in AXES.items()} for _ in range(100)]
    points += [{k: rng.choice(v) for k, v in AXES.items()} for _ in range(30)]
    points += [{k: v[0] if k == "dx_m" else v[-1] for k, v in AXES.items()}]
    for p in points:
        got = np.concatenate(table.loads("b", p)[:2])
        np.testing.assert_allclose(got, scipy_([list(p.values())])[0], rtol=1e-13, atol=1e-13)


def test_smooth_data_between_nodes_within_the_interpolation_bound():
    """Multilinear error <= sum_i h_i² max|∂²f/∂x_i²| / 8 (per-axis linear bound)."""
    f = lambda x, y, z: np.sin(x) * np.cos(0.5 * y) + 0.01 * z**2  # noqa: E731
    table = table_of(f, f)
    h = {k: np.max(np.diff(v)) for k, v in AXES.items()}
    bound = (h["dx_m"] ** 2 * 1.0 + h["dy_m"] ** 2 * 0.25 + h["yaw_deg"] ** 2 * 0.02) / 8
    rng = np.random.default_rng(5)
    worst = 0.0
    for _ in range(300):
        p = {k: rng.uniform(v[0], v[-1]) for k, v in AXES.items()}
        worst = max(worst, abs(table.loads("b", p)[0][0] - f(*p.values())))
    assert worst <= bound


def test_file_round_trip_and_clamping(tmp_path):
    table = table_of(trilinear, trilinear)
    table.save(tmp_path / "t.npz")
    back = AeroTable.load(tmp_path / "t.npz")
    assert back.provenance == {"source": "test"} and back.mirror == {"b": 1.0}
    for node in [(0, 0, 0), (4, 3, 7), (2, 1, 5)]:
        p = {k: AXES[k][i] for k, i in zip(AXES, node, strict=True)}
        np.testing.assert_array_equal(back.loads("b", p)[0], table.force["b"][node])
    force, _, outside = back.loads("b", {"dx_m": 10.0, "dy_m": 1.0, "yaw_deg": 0.0})
    assert outside
    np.testing.assert_allclose(force, back.loads("b", {"dx_m": 3.0, "dy_m": 1.0, "yaw_deg": 0.0})[0])


@pytest.mark.slow
def test_outward_table_loads_push_the_boosters_further(tmp_path):
    """A table whose side force pushes each booster away from the core (+y on the right,
    -y on the left: 2 kN) must leave them further out than the no-air run."""
    push = 2000.0
    right = AeroTable(dict(AXES), {"booster_right": tabulate(lambda x, y, z: 0 * x + 1.0) *
                                   np.array([0.0, push, 0.0])},
                      {"booster_right": tabulate(lambda x, y, z: 0 * x)}, {"booster_right": 1.0}, {})
    left = {"booster_left": right.force["booster_right"] * np.array([1.0, -1.0, 1.0])}
    table = AeroTable(dict(AXES), {**right.force, **left},
                      {**right.moment, "booster_left": right.moment["booster_right"]},
                      {"booster_right": 1.0, "booster_left": -1.0}, {"source": "test"})
    table.save(tmp_path / "push.npz")
    scenario = tmp_path / "push.toml"
    scenario.write_text(
        f"extends = '{CONFIG / 'standard.toml'}'\n[run]\nname = 'push'\nt_end = 0.4\n"
        "[participants.cfd]\nenabled = false\n"
        "[participants.aero]\nservice = 'aero_table'\nstage = 1\nprovides_aero = true\n"
        "options = { table = 'push.npz' }\n")
    with_air = Launcher(scenario, tmp_path / "air", show_progress=False).run()
    no_air = Launcher(scenario, tmp_path / "noair", no_aero=True, show_progress=False).run()
    assert with_air.status == "completed", with_air.error
    for side, sign in (("booster_right", 1.0), ("booster_left", -1.0)):
        dy_air = with_air.summary["bodies"][side]["position"][1]
        dy_none = no_air.summary["bodies"][side]["position"][1]
        assert sign * (dy_air - dy_none) > 0


def test_grid_spec_and_mirrored_poses():
    from jettison.scenario import load_scenario
    from jettison.services.aero_table.build import parse_grid, poses_at

    grid = parse_grid("dx=0:1:3,dy=0:0.5:2,yaw=0:4:3")
    np.testing.assert_array_equal(grid["dy_m"], [0.0, 0.5])
    with pytest.raises(ValueError, match="missing axes"):
        parse_grid("dx=0:1:3")
    listed = parse_grid("dx=0;0.25;1,dy=0:0.5:2,yaw=-3;0")
    np.testing.assert_array_equal(listed["dx_m"], [0.0, 0.25, 1.0])
    np.testing.assert_array_equal(listed["yaw_deg"], [-3.0, 0.0])
    with pytest.raises(ValueError, match="increasing"):
        parse_grid("dx=0;1;0.5,dy=0:0.5:2,yaw=0:4:3")
    scenario = load_scenario(CONFIG / "standard.toml")
    poses = poses_at(scenario, {"dx_m": 0.3, "dy_m": 0.2, "yaw_deg": 2.0})
    (pr, qr), (pl, ql) = poses["booster_right"], poses["booster_left"]
    np.testing.assert_allclose(pr, [12.8, 1.5, 0.0])
    np.testing.assert_allclose(pl, [12.8, -1.5, 0.0])
    # Mirror images: the same yaw magnitude, opposite sense; unit quaternions (w, x, y, z).
    assert qr[3] == pytest.approx(-ql[3]) and qr[0] == pytest.approx(ql[0])
    assert 2 * np.degrees(np.arcsin(qr[3])) == pytest.approx(2.0)


def test_fill_rule_copies_the_first_feasible_node_outward_in_dy():
    """The documented rule of feasibility.fill_infeasible against a plain restatement of
    it on random masks: an infeasible node takes the first feasible value at larger dy
    in its (dx, yaw) column; a column with none outward takes the feasible node nearest
    in grid-index distance (ties: the first in C order). Feasible nodes keep theirs."""
    from jettison.services.aero_table.feasibility import fill_infeasible

    shape = (3, 4, 3)
    values = np.arange(np.prod(shape), dtype=float).reshape(*shape, 1)
    rng = np.random.default_rng(11)
    for _ in range(20):
        feasible = rng.random(shape) < 0.5
        feasible[0, 0, 0] = True
        filled = fill_infeasible(values, feasible)
        good = [n for n in np.ndindex(*shape) if feasible[n]]
        for i, j, k in np.ndindex(*shape):
            outward = [(i, m, k) for m in range(j + 1, shape[1]) if feasible[i, m, k]]
            if feasible[i, j, k]:
                source = (i, j, k)
            elif outward:
                source = outward[0]
            else:
                source = min(good, key=lambda n: (sum((a - b) ** 2 for a, b in
                                                      zip(n, (i, j, k), strict=True)), n))
            assert filled[i, j, k, 0] == values[source][0]
    with pytest.raises(ValueError, match="no feasible"):
        fill_infeasible(values, np.zeros(shape, bool))


def masked_table(infeasible=(0, 0, 0)) -> AeroTable:
    """The trilinear table with one infeasible node, given by its (dx, dy, yaw) index."""
    feasible = np.ones(tuple(len(v) for v in AXES.values()), bool)
    feasible[infeasible] = False
    return AeroTable(dict(AXES), {"b": tabulate(trilinear)}, {"b": tabulate(trilinear)},
                     {"b": 1.0}, {"source": "test"}, feasible)


def test_infeasible_support_is_the_weighted_corners_that_are_infeasible(tmp_path):
    """A node counts when it carries weight in the multilinear formula: inside the
    cell at the grid's corner, yes; on the face opposite that node (its weight exactly
    0), no; in another cell, no. The mask survives the file round trip."""
    table = masked_table()
    table.save(tmp_path / "m.npz")
    table = AeroTable.load(tmp_path / "m.npz")
    assert table.feasible.sum() == table.feasible.size - 1
    inside = {"dx_m": -0.5, "dy_m": 0.2, "yaw_deg": -1.0}
    np.testing.assert_array_equal(table.infeasible_support(inside), [[0, 0, 0]])
    on_face = {"dx_m": 0.0, "dy_m": 0.2, "yaw_deg": -1.0}  # dx at node 1: node 0 weighs 0
    assert len(table.infeasible_support(on_face)) == 0
    assert len(table.infeasible_support({"dx_m": 1.5, "dy_m": 1.0, "yaw_deg": 5.0})) == 0
    outside = {"dx_m": -5.0, "dy_m": -1.0, "yaw_deg": -9.0}  # clamped onto the node itself
    np.testing.assert_array_equal(table.infeasible_support(outside), [[0, 0, 0]])
    # A file from before the mask loads as all feasible.
    np.savez(tmp_path / "old.npz", **{k: v for k, v in np.load(tmp_path / "m.npz").items()
                                      if k != "feasible"})
    assert AeroTable.load(tmp_path / "old.npz").feasible.all()


def test_provider_reports_interpolation_from_an_infeasible_node_once_per_body(tmp_path):
    """The provider's events for a body stepped twice through the infeasible cell, then
    out of the grid: one aero_table_infeasible, one aero_table_clamped, and loads equal
    to the table's interpolant (rotated into world: the core is unrotated here)."""
    from jettison.interface import messages
    from jettison.interface.participant import Inputs, RunContext
    from jettison.services.aero_table.provider import AeroTableProvider

    masked_table((0, 0, 1)).save(tmp_path / "m.npz")  # dx -1, dy 0, yaw 0
    scenario = {"run": {"reference_body": "core"}, "meta": {"files": [str(tmp_path / "s.toml")]},
                "bodies": {"core": {"cm_world": [0.0, 0.0, 0.0]}, "b": {"cm_world": [2.0, 1.0, 0.0]}}}
    provider = AeroTableProvider()
    provider.setup(RunContext(run_id="t", name="aero", scenario=scenario, t_start=0.0, t_end=1.0,
                              dt=1e-3, stage=1, options={"table": "m.npz"}))

    def state(body, position):
        return messages.make("jettison.BodyState", **still_state(body, position))

    seen = []
    for step, x in enumerate([1.5, 1.6, 9.0]):  # dx -0.5, -0.4 (infeasible cell), 7 (outside)
        inputs = Inputs({"state/core": state("core", [0, 0, 0]), "state/b": state("b", [x, 1.2, 0])})
        out = provider.step(step * 1e-3, 1e-3, inputs)
        seen += [(e["kind"], e["name"]) for e in out.get("events/aero_table", [])]
        force, _, _ = provider.table.loads("b", {"dx_m": x - 2.0, "dy_m": 0.2, "yaw_deg": 0.0})
        np.testing.assert_allclose(out["loads/b"]["force_world"], force, rtol=1e-12)
    assert seen == [("aero_table_infeasible", "b"), ("aero_table_clamped", "b")]


def still_state(body, position_world) -> dict:
    from tools_runs import still_state as synthetic

    return synthetic(body, position_world)


def test_table_path_is_relative_to_the_file_that_names_it(tmp_path):
    """A file elsewhere that extends standard-aerotable.toml (a study's case) still finds
    config/tables/standard-coarse.npz, which the base names relative to itself."""
    from jettison.interface.participant import RunContext
    from jettison.scenario import load_scenario
    from jettison.services.aero_table.provider import table_path

    config = Path(__file__).parents[1] / "config"
    case = tmp_path / "case.toml"
    case.write_text(f'extends = "{config / "standard-aerotable.toml"}"\n[run]\nt_end = 0.01\n')
    scenario = load_scenario(case)
    run = RunContext(run_id="t", name="aero_table", scenario=scenario, t_start=0.0, t_end=0.01,
                     dt=1e-3, stage=1, options=scenario["participants"]["aero_table"]["options"])
    assert table_path(run) == config / "tables" / "standard-coarse.npz"


def test_the_journal_keeps_what_was_solved_and_only_for_its_own_build(tmp_path):
    """Points written before a kill are read back (a last line cut short is dropped);
    a journal of another build (another key) is not used but started over."""
    from jettison.services.aero_table.journal import PointJournal

    path = tmp_path / "t.points.jsonl"
    first = PointJournal(path, "key-a")
    assert first.start() == {}
    first.add((0, 1, 2), {"loads": {"b": [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]}})
    first.add((1, 1, 2), {"refused": "solver: ZeroDivisionError"})
    with open(path, "a") as f:
        f.write('{"idx": [2, 0, 0], "out": {"lo')  # the kill came here
    again = PointJournal(path, "key-a").start()
    assert again == {(0, 1, 2): {"loads": {"b": [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]}},
                     (1, 1, 2): {"refused": "solver: ZeroDivisionError"}}
    assert PointJournal(path, "key-b").start() == {}
    assert PointJournal(path, "key-a").start() == {}  # key-b's start wrote a new journal


def _diverging_solve(scenario, _raw, progress=None):
    try:
        raise ZeroDivisionError("division by zero")
    except ZeroDivisionError as err:
        scheme = scenario["cfd"]["scheme"]
        raise SystemError(f"face_fluxes ({scheme}) returned a result with an exception set") from err


FAKE_POSE = {"dx_m": 0.0, "dy_m": 0.0, "yaw_deg": 0.0}


def fake_point_scenario(scheme: str) -> dict:
    return {"bodies": {"core": {"cm_world": [0.0, 0.0, 0.0], "fixed": True},
                       "b": {"cm_world": [1.0, 1.0, 0.0], "fixed": False}},
            "run": {"reference_body": "core"}, "cfd": {"scheme": scheme, "iterations": 2000}}


def test_a_pose_whose_solve_fails_twice_is_refused_with_both_errors_not_raised(monkeypatch):
    """One failed steady solve (a pose whose flow diverges) must not end an hour's build:
    solve_point tries the fallback scheme, then reports the pose as refused, naming each
    attempt's error and its cause."""
    import jettison.services.cfd.mesh.generate as generate
    import jettison.services.cfd.steady_case as steady_case
    from jettison.services.aero_table.build import solve_point

    monkeypatch.setattr(generate, "generate_mesh", lambda *_args: object())
    monkeypatch.setattr(steady_case, "solve_steady_on_mesh", _diverging_solve)
    out = solve_point((fake_point_scenario("block"), FAKE_POSE, "draft"))
    assert out == {"refused": "solver: SystemError: face_fluxes (block) returned a result with an exception "
                              "set (ZeroDivisionError: division by zero); with {'scheme': 'lusgs'}: "
                              "solver: SystemError: face_fluxes (lusgs) returned a result with an exception "
                              "set (ZeroDivisionError: division by zero)"}


def test_a_pose_the_fallback_scheme_solves_says_so(monkeypatch):
    """The block scheme fails, LU-SGS converges: the loads are LU-SGS's and the solve
    record names the fallback and why it was needed. The first attempt ending on its cap
    (at most 500 iterations) counts as failed; the last attempt's cap, the scenario's
    own, is accepted as before, its stop in the record."""
    import jettison.services.cfd.mesh.generate as generate
    import jettison.services.cfd.steady_case as steady_case
    from jettison.services.aero_table.build import solve_point

    caps = []

    def converges_with_lusgs_only(scenario, raw, progress=None):
        caps.append((scenario["cfd"]["scheme"], scenario["cfd"]["iterations"]))
        stop = "loads" if scenario["cfd"]["scheme"] == "lusgs" else "cap"
        return {"cells": 10, "iterations": 445 if stop == "loads" else 2000, "residual_drop": 3.3,
                "stopped_on": stop, "wall_s": 1.0,
                "loads": {"b": {"force": [1.0, 2.0, 3.0], "moment": [0.0, 0.0, 4.0]}}}

    monkeypatch.setattr(generate, "generate_mesh", lambda *_args: object())
    monkeypatch.setattr(steady_case, "solve_steady_on_mesh", converges_with_lusgs_only)
    out = solve_point((fake_point_scenario("block"), FAKE_POSE, "draft"))
    assert out["loads"]["b"] == ([1.0, 2.0, 3.0], [0.0, 0.0, 4.0])
    assert out["solve"]["iterations"] == 445 and out["solve"]["fallback"] == {
        "cfd": {"scheme": "lusgs"},
        "first_attempt": "solver: stopped on cap after 2000 iterations, residual down 3.3 orders"}
    # A stall is told within FIRST_ATTEMPT_ITERATIONS; the fallback has the scenario's cap.
    assert caps == [("block", 500), ("lusgs", 2000)]
    # A scenario already on the fallback scheme is not solved twice.
    assert solve_point((fake_point_scenario("lusgs"), FAKE_POSE, "draft"))["solve"].get("fallback") is None

    def always_on_the_cap(scenario, raw, progress=None):
        return converges_with_lusgs_only(scenario, raw) | {"stopped_on": "cap"}

    monkeypatch.setattr(steady_case, "solve_steady_on_mesh", always_on_the_cap)
    on_cap = solve_point((fake_point_scenario("block"), FAKE_POSE, "draft"))["solve"]
    assert on_cap["stopped_on"] == "cap" and on_cap["fallback"]["cfd"] == {"scheme": "lusgs"}
    assert solve_point((fake_point_scenario("lusgs"), FAKE_POSE, "draft"))["solve"]["stopped_on"] == "cap"
