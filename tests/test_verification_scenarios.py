"""The verification studies' scenarios (config/verification/, docs/verification.md) load,
and each differs from the standard case only in what its study varies: a study that
changed anything else would not measure what docs/verification.md says it does."""

from __future__ import annotations

from pathlib import Path

import pytest

from jettison.scenario import load_scenario

CONFIG = Path(__file__).parents[1] / "config"
VARIED = {("run", "name"), ("run", "coupling_dt"), ("cfd", "preset"), ("dynamics", "load_predictor")}


def differences(a: dict, b: dict) -> set[tuple[str, str]]:
    """(table, key) of the top-level tables' entries that differ; (name, "") for a
    top-level value that is not a table."""
    found = set()
    for name in (a.keys() | b.keys()) - {"meta"}:  # meta: which file set what
        x, y = a.get(name), b.get(name)
        if isinstance(x, dict) and isinstance(y, dict):
            found |= {(name, key) for key in x.keys() | y.keys() if x.get(key) != y.get(key)}
        elif x != y:
            found.add((name, ""))
    return found


@pytest.mark.parametrize("path", sorted((CONFIG / "verification").glob("coupling-dt-*.toml")),
                         ids=lambda p: p.stem)
def test_a_coupling_step_scenario_varies_only_the_step_and_the_predictor(path):
    standard, study = load_scenario(CONFIG / "standard.toml"), load_scenario(path)
    assert differences(standard, study) <= VARIED
    assert study["cfd"]["preset"] == "draft"
    dt_ms = float(path.stem.split("-")[2])
    assert study["run"]["coupling_dt"] == pytest.approx(dt_ms * 1e-3, rel=1e-12)
    expected = "midpoint" if path.stem.endswith("midpoint") else "hold"
    assert study["dynamics"]["load_predictor"] == expected


SOLVER_ONLY = {("run", "name"), ("cfd", "preset"), ("cfd", "dual_loads_tolerance"), ("cfd", "sweep_blocks")}


@pytest.mark.parametrize("path", sorted((CONFIG / "verification").glob("sensitivity-*.toml")),
                         ids=lambda p: p.stem)
def test_a_sensitivity_scenario_varies_one_solver_setting_on_draft(path):
    standard, study = load_scenario(CONFIG / "standard.toml"), load_scenario(path)
    changed = differences(standard, study)
    assert changed <= SOLVER_ONLY and len(changed - {("run", "name"), ("cfd", "preset")}) == 1
    assert study["cfd"]["preset"] == "draft"


@pytest.mark.parametrize("name", ["mesh-draft", "mesh-medium"])
def test_a_mesh_study_scenario_varies_only_the_preset(name):
    study = load_scenario(CONFIG / "verification" / f"{name}.toml")
    standard = load_scenario(CONFIG / "standard.toml")
    assert differences(standard, study) == {("run", "name"), ("cfd", "preset")}


@pytest.mark.parametrize("variant", ["alpha3", "mass650"])
def test_a_table_check_scenario_is_its_variant_on_the_tables_mesh(variant):
    """docs/verification.md's table check: the variant of config/ coupled on draft, the
    mesh of the shipped table, and nothing else changed."""
    study = load_scenario(CONFIG / "verification" / f"draft-{variant}.toml")
    base = load_scenario(CONFIG / f"standard-{variant}.toml")
    assert differences(base, study) == {("run", "name"), ("cfd", "preset")}
    assert study["cfd"]["preset"] == "draft"



def test_the_half_domain_scenario_varies_only_the_domain_and_its_sweeps():
    """docs/numerics.md's comparison of the standard quarter domain with the half domain."""
    study = load_scenario(CONFIG / "verification" / "half-domain.toml")
    standard = load_scenario(CONFIG / "standard.toml")
    assert differences(standard, study) == {("run", "name"), ("cfd", "symmetry"), ("cfd", "sweep_blocks")}
    assert (standard["cfd"]["symmetry"], study["cfd"]["symmetry"]) == (["y", "z"], ["z"])
