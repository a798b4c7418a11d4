"""Study grids and keys: the cases a sweep makes, checked against the product / zip they
must be and against the loader (each case file must resolve to the values it names)."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from jettison.scenario import ScenarioError, load_scenario
from jettison.study import cases as casemod
from jettison.study import keys, study
from jettison.study.grid import Axis, make_grid, parse_set, read_study

ROOT = Path(__file__).parents[1]
STANDARD = ROOT / "config" / "standard.toml"


@pytest.fixture(scope="module")
def base():
    return load_scenario(STANDARD)


def test_factorial_is_every_combination_once_last_axis_fastest():
    axes = [Axis("a", (1, 2, 3)), Axis("b", ("x", "y")), Axis("c", (0.5, 1.5))]
    points = make_grid(axes, False, "t").points()
    expected = [dict(a=a, b=b, c=c) for a, b, c in itertools.product((1, 2, 3), ("x", "y"), (0.5, 1.5))]
    assert points == expected and len(points) == 12


def test_zip_pairs_values_and_refuses_unequal_lengths():
    points = make_grid([Axis("a", (1, 2, 3)), Axis("b", (4, 5, 6))], True, "t").points()
    assert points == [{"a": 1, "b": 4}, {"a": 2, "b": 5}, {"a": 3, "b": 6}]
    with pytest.raises(ScenarioError, match="same number of values"):
        make_grid([Axis("a", (1, 2)), Axis("b", (4, 5, 6))], True, "--set")


def test_set_values_are_toml_and_brackets_keep_their_commas():
    axis = parse_set("bodies.booster_right.cm_world=[12.5, 1.3, 0.0],[12.0, 1.3, 0.0]")
    assert axis.values == ([12.5, 1.3, 0.0], [12.0, 1.3, 0.0])
    assert parse_set("spring_defaults.power=0,1.5,3").values == (0, 1.5, 3)
    assert parse_set('joints.J2.release.kind="never",time').values == ("never", "time")
    with pytest.raises(ScenarioError, match="KEY=V1,V2"):
        parse_set("spring_defaults.power")


def test_globs_and_plus_name_the_mirrored_keys(base):
    assert [str(p) for p in keys.resolve("bodies.booster_*.mass", base, "t")] == \
        ["bodies.booster_left.mass", "bodies.booster_right.mass"]
    # Only the joints that release on an angle have the key: the glob matches those alone.
    assert [str(p) for p in keys.resolve("joints.*.release.angle_deg", base, "t")] == \
        ["joints.J2.release.angle_deg", "joints.J4.release.angle_deg"]
    both = keys.resolve("joints.J1.release.t+joints.J3.release.t", base, "t")
    assert [(str(p), p.base) for p in both] == [("joints.J1.release.t", 0.001),
                                                ("joints.J3.release.t", 0.001)]
    assert keys.resolve("springs.S3.anchor_world[1]", base, "t")[0].base == -0.1762


def test_key_errors_name_the_key(base):
    with pytest.raises(ScenarioError, match="matches no key"):
        keys.resolve("bodies.booster_*.massive", base, "study.toml")
    with pytest.raises(ScenarioError, match="is a table"):
        keys.resolve("bodies.booster_right", base, "study.toml")
    with pytest.raises(ScenarioError, match="not a key segment"):
        keys.resolve("bodies..mass", base, "study.toml")


def test_indices_into_one_array_compose_and_keep_the_rest(base):
    overrides = keys.Overrides(base)
    for text, value in (("bodies.booster_right.cm_world[0]", 12.0), ("bodies.booster_right.cm_world[2]", 0.1),
                        ("bodies.booster_right.inertia_body[2][2]", 20000.0)):
        overrides.set(keys.resolve(text, base, "t")[0], value)
    right = overrides.table["bodies"]["booster_right"]
    assert right["cm_world"] == [12.0, 1.30, 0.1]
    assert right["inertia_body"] == [[477.0, 0.0, 0.0], [0.0, 19077.0, 0.0], [0.0, 0.0, 20000.0]]
    assert base["bodies"]["booster_right"]["cm_world"] == [12.5, 1.30, 0.0]  # the base is untouched


def test_sweep_cases_load_to_the_values_they_name(tmp_path, base):
    """Every case file goes through the loader and resolves to its grid point: the spring
    power reaches every spring (the defaults merge), mirrored masses both boosters."""
    grid = make_grid([parse_set("spring_defaults.power=0,3"), parse_set("bodies.booster_*.mass=2000,650")],
                     False, "--set")
    cases = casemod.grid_cases([grid], base, "--set")
    paths = casemod.write_cases(cases, tmp_path, STANDARD, "t", no_aero=False)
    assert [c.inputs for c in cases] == grid.points()
    for case, path in zip(cases, paths, strict=True):
        loaded = load_scenario(path)
        assert {s["power"] for s in loaded["springs"].values()} == {case.inputs["spring_defaults.power"]}
        assert {loaded["bodies"][b]["mass"] for b in ("booster_left", "booster_right")} == \
            {case.inputs["bodies.booster_*.mass"]}
        assert loaded["bodies"]["core"] == base["bodies"]["core"]


def test_a_value_the_scenario_refuses_stops_before_anything_runs(tmp_path):
    """The second case's mass is refused, naming its file, key and value; the first never ran."""
    sweep = study.sweep(STANDARD, ["bodies.booster_*.mass=2000,-5"], False, True)
    with pytest.raises(ScenarioError, match=r"cases/0001/scenario.toml: bodies.booster_\w+.mass = -5"):
        study.run(sweep, tmp_path)
    assert not (tmp_path / "cases" / "0000" / "summary.json").exists()
    assert not (tmp_path / "cases" / "0000" / "logs").exists()


def test_a_case_that_leaves_the_symmetry_plane_stops_before_anything_runs(tmp_path):
    """Both boosters thrown out of the plane z = 0 break the mirror symmetry that the
    standard case's half-domain CFD needs: refused naming the case's file, key and value
    before any case runs; without the air (no CFD) the same sweep is accepted."""
    throw = "bodies.booster_*.velocity_world=[0.0, 0.0, 0.0],[0.0, 0.0, 0.01]"
    coupled = study.sweep(STANDARD, [throw], False, False)
    with pytest.raises(ScenarioError, match=r"cases/0001/scenario.toml: bodies.booster_\w+.velocity_world = "
                                            r"\[0.0, 0.0, 0.01\].*z = 0"):
        study.run(coupled, tmp_path / "coupled")
    assert not (tmp_path / "coupled" / "cases" / "0000" / "logs").exists()
    no_air = study.sweep(STANDARD, [throw], False, True)
    casemod.write_cases(no_air.cases, tmp_path / "no_air", STANDARD, "t", no_aero=True)


def test_paper_parametric_study_is_the_papers_seven_cases(tmp_path):
    """The paper's one-at-a-time study: alpha 0, 1, 1.5, 3; then 3 and 5 deg; then 650 kg
    with the inertia of config/standard-mass650.toml (the paper's variant files)."""
    spec = read_study(ROOT / "config" / "studies" / "paper-parametric.toml")
    assert spec.scenario == ROOT / "config" / "standard-aerotable.toml"
    sweep = study.sweep(spec.path, [], False, False)
    paths = study.prepare(sweep, tmp_path)
    loaded = [load_scenario(p) for p in paths]
    assert len(loaded) == 7
    assert [s["springs"]["S1"]["power"] for s in loaded[:4]] == [0.0, 1.0, 1.5, 3.0]
    assert [s["joints"]["J4"]["release"]["angle_deg"] for s in loaded[4:6]] == [3.0, 5.0]
    mass650 = load_scenario(ROOT / "config" / "standard-mass650.toml")
    for body in ("booster_left", "booster_right"):
        assert loaded[6]["bodies"][body] == mass650["bodies"][body]
    # The variant files of the paper agree with the sweep's cases.
    for n, variant in ((0, "alpha0"), (2, "alpha1.5"), (3, "alpha3"), (4, "angle3"), (5, "angle5")):
        expect = load_scenario(ROOT / "config" / f"standard-{variant}.toml")
        assert loaded[n]["springs"] == expect["springs"] and loaded[n]["joints"] == expect["joints"]
