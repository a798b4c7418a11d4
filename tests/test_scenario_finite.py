"""Non-finite numbers never pass the scenario loader, and summary.json is strict JSON.

TOML has `inf` and `nan` as floats; no physics can start from them, so every float,
list of floats and matrix key refuses them, naming file, key and value, before any
process starts. Reference: the TOML text each test writes."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from jettison import summary
from jettison.scenario import ScenarioError, builtin_scenario_path, load_scenario
from jettison.settings.keys import Context, Key, Table
from jettison.settings.validate import validate_table

NON_FINITE = [
    ("bodies.booster_right.mass", "[bodies.booster_right]\nmass = inf\n", "inf"),
    ("bodies.booster_right.velocity_world", "[bodies.booster_right]\nvelocity_world = [0.0, nan, 0.0]\n",
     "nan"),
    ("bodies.core.cm_world", "[bodies.core]\ncm_world = [nan, 1.3, 0.0]\n", "nan"),
    ("bodies.core.inertia_body",
     "[bodies.core]\ninertia_body = [[nan, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n", "nan"),
    ("run.t_end", "[run]\nt_end = inf\n", "inf"),
    ("run.coupling_dt", "[run]\ncoupling_dt = -nan\n", "nan"),
    ("environment.gravity_world", "[environment]\ngravity_world = [-inf, 0.0, 0.0]\n", "-inf"),
    ("cfd.cfl", "[cfd]\ncfl = inf\n", "inf"),
    ("springs.S1.stroke", "[springs.S1]\nstroke = nan\n", "nan"),
]


def _case(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "case.toml"
    path.write_text(f'extends = "{builtin_scenario_path("standard")}"\n{text}')
    return path


@pytest.mark.parametrize("key,text,value", NON_FINITE, ids=[c[0] for c in NON_FINITE])
def test_non_finite_numbers_are_refused_naming_file_key_and_value(tmp_path, key, text, value):
    path = _case(tmp_path, text)
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    message = str(err.value)
    assert err.value.key == key and err.value.file == str(path), message
    assert "must be finite" in message and value in message, message


def test_nan_inertia_is_called_non_finite_with_its_entry_not_asymmetric(tmp_path):
    path = _case(tmp_path, "[bodies.core]\ninertia_body = [[1.0, 0.0, 0.0], [0.0, 1.0, nan], "
                           "[0.0, 0.0, 1.0]]\n")
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    assert err.value.problem == "must be finite ([1][2] is nan)"


def test_a_key_may_declare_that_it_allows_non_finite_numbers():
    spec = Table({"limit": Key("float", finite=False), "other": Key("float")})
    out = validate_table({"limit": math.inf, "other": 1.0}, spec, Context("f.toml"))
    assert out["limit"] == math.inf
    with pytest.raises(ScenarioError, match="other = inf: must be finite"):
        validate_table({"limit": 1.0, "other": math.inf}, spec, Context("f.toml"))


def test_t_end_inf_is_refused_before_any_process_starts(tmp_path):
    path = _case(tmp_path, "[run]\nt_end = inf\n")
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "jettison", "run", str(path), "--no-aero", "--out",
                           str(out)], capture_output=True, text=True, timeout=60,
                          env={**os.environ})
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert f"{path}: run.t_end = inf: must be finite" in proc.stderr
    assert not out.exists(), "a run directory was made: something started"


def _strict(text: str):
    def refuse(constant):
        raise ValueError(f"not JSON: {constant}")

    return json.loads(text, parse_constant=refuse)


def test_summary_json_is_strict_json_with_non_finite_figures_named():
    figures = {"t_end": 1.0, "bodies": {"b": {"position": [1.0, float("nan"), 2.0],
                                              "yaw_deg": float("-inf")}}, "error": ""}
    parsed = _strict(summary.to_json(figures))
    assert parsed["bodies"]["b"]["position"] == [1.0, None, 2.0]
    assert parsed["bodies"]["b"]["yaw_deg"] is None
    assert parsed["non_finite"] == ["bodies.b.position[1]", "bodies.b.yaw_deg"]
    assert "non_finite" not in _strict(summary.to_json({"t_end": 1.1}))


def test_times_are_tidied_and_only_finished_steps_count():
    t = 0.0
    for _ in range(1100):
        t += 1e-3
    assert t != 1.1 and summary.tidy_time(t) == 1.1  # the round-off of 1100 additions goes
    assert summary.tidy_time(1.0000001) == 1.0000001  # a real digit stays
    # Step 3 was commanded and done by one participant only: it failed, it is not counted.
    done = {"dynamics": {-1, 0, 1, 2, 3}, "cfd": {-1, 0, 1, 2}}
    assert summary.steps_finished(done) == 3
    assert summary.steps_finished({}) == 0
