"""Scenario loading (extends, defaults) and the lockstep schedule, without processes."""

from __future__ import annotations

from pathlib import Path

import pytest

from jettison.scenario import ScenarioError, load_scenario
from jettison.services.coordinator.schedule import Ledger, StepTimes, stages_of

CONFIG = Path(__file__).parents[1] / "config"


def test_variants_override_only_what_they_name():
    base = load_scenario(CONFIG / "standard.toml")
    angle = load_scenario(CONFIG / "standard-angle3.toml")
    assert angle["joints"]["J2"]["release"]["angle_deg"] == 3.0
    assert angle["joints"]["J4"]["release"]["angle_deg"] == 3.0
    assert angle["joints"]["J1"] == base["joints"]["J1"]
    assert angle["bodies"] == base["bodies"]
    alpha = load_scenario(CONFIG / "standard-alpha3.toml")
    assert all(s["power"] == 3.0 for s in alpha["springs"].values())
    assert alpha["springs"]["S1"]["stiffness"] == 27000.0


def test_mass_variant_scales_inertia_with_mass():
    base, light = (load_scenario(CONFIG / f) for f in ("standard.toml", "standard-mass650.toml"))
    for side in ("booster_right", "booster_left"):
        ratio = light["bodies"][side]["mass"] / base["bodies"][side]["mass"]
        assert ratio == pytest.approx(650 / 2000)
        for i in range(3):
            assert light["bodies"][side]["inertia_body"][i][i] == pytest.approx(
                ratio * base["bodies"][side]["inertia_body"][i][i], rel=1e-12)


def test_error_names_the_file_that_set_the_key(tmp_path):
    child = tmp_path / "child.toml"
    child.write_text(f"extends = '{CONFIG / 'standard.toml'}'\n[bodies.core]\nmass = -1.0\n")
    with pytest.raises(ScenarioError) as err:
        load_scenario(child)
    assert err.value.file == str(child) and err.value.key == "bodies.core.mass"
    assert err.value.value == -1.0


def test_extends_cycle_is_refused(tmp_path):
    (tmp_path / "a.toml").write_text("extends = 'b.toml'\n")
    (tmp_path / "b.toml").write_text("extends = 'a.toml'\n")
    with pytest.raises(ScenarioError, match="cycle"):
        load_scenario(tmp_path / "a.toml")


def test_step_times_reach_t_end_exactly():
    times = StepTimes(0.0, 1.1, 1e-3)
    assert times.count == 1100
    assert times.t(times.count - 1) + times.dt_of(times.count - 1) == pytest.approx(1.1, abs=1e-12)
    partial = StepTimes(0.0, 1.0, 0.3)
    assert partial.count == 4 and partial.dt_of(3) == pytest.approx(0.1)


def test_ledger_expects_the_last_step_of_each_key():
    ledger = Ledger()
    ledger.record({"state/a": 1}, 0)
    ledger.record({"loads/a": 1}, 0)
    ledger.record({"state/a": 1}, 1)
    assert ledger.expect() == {"state/a": 1, "loads/a": 0}
    assert ledger.counts == {"state/a": 2, "loads/a": 1}


def test_stages_run_in_order():
    assert stages_of({"cfd": 1, "dynamics": 0, "monitor": 1}) == [
        (0, ["dynamics"]), (1, ["cfd", "monitor"])]
