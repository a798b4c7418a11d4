"""Settings declared once: a value written in a scenario file reaches the typed settings
object unchanged, bad values are refused naming file, key and value, the names a key
allows are those of the variants that exist, every declared key is read by the code,
and loading a scenario imports no solver library.

References: the TOML text each test writes (what the user said), the files of the
variant registries (what exists), and the solver source (what is read)."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import pytest

from jettison.scenario import ScenarioError, builtin_scenario_path, load_scenario
from jettison.services.cfd import settings as cfd
from jettison.services.cfd.settings import CfdSettings

CFD_SOURCE = Path(cfd.__file__).parent
# Values unlike the defaults, valid, one per key: the file says them, the object must hold them.
NON_DEFAULT = {
    "preset": '"draft"', "symmetry": '["y", "z"]', "farfield_upstream": "3.5",
    "farfield_downstream": "7.25", "farfield_lateral": "11.0", "flux": '"roe"',
    "limiter": '"barth_jespersen"', "order": "1", "venkat_k": "0.3", "limiter_length": "2.5",
    "gradient_stencil": '"face"', "scheme": '"explicit"', "cfl": "33.0", "cfl_start": "1.5",
    "cfl_growth": "1.05", "iterations": "77", "residual_drop": "4.5", "lusgs_omega": "1.5",
    "max_change": "0.25", "freeze_limiter_drop": "2.5", "freeze_limiter_stall": "40",
    "freeze_limiter_stall_drop": "1.25", "first_order_iterations": "12", "report_every": "7",
    "dual_cfl": "250.0", "dual_subiterations": "9", "dual_drop": "3.5", "dual_gradient_every": "2",
    "dual_predictor": '"extrapolate"', "coupling": '"quasi_steady"', "quasi_steady_iterations": "4",
    "field_every": "3", "volume_every": "4", "steady_cache": "false",
    "block_cfl": "250.0", "block_cfl_growth": "1.2", "block_sweeps": "3", "block_first_order_drop": "1.5",
    "block_freeze_after": "30", "dual_scheme": '"block"', "base_pressure": '"correlation"',
    "mirror_y": "false", "sweep_blocks": "4", "loads_tolerance": "0.002", "loads_window": "40",
    "loads_every": "4", "loads_min_drop": "1.5", "dual_loads_tolerance": "0.001",
    "dual_min_subiterations": "3",
}


def _scenario_file(tmp_path: Path, cfd_lines: str) -> Path:
    path = tmp_path / "case.toml"
    path.write_text(f'extends = "{builtin_scenario_path("standard")}"\n[cfd]\n{cfd_lines}\n')
    return path


def _toml_value(text: str):
    import tomllib

    return tomllib.loads(f"v = {text}")["v"]


def test_every_cfd_key_in_a_file_reaches_the_typed_settings_unchanged(tmp_path):
    assert set(NON_DEFAULT) == set(cfd.KEYS), "a new [cfd] key needs a value here"
    lines = "\n".join(f"{k} = {v}" for k, v in NON_DEFAULT.items())
    settings = CfdSettings.from_scenario(load_scenario(_scenario_file(tmp_path, lines)))
    read = {}
    for group in (settings.mesh, settings.operator, settings.steady, settings.dual, settings.coupled,
                  settings.loads):
        read.update({f.name: getattr(group, f.name) for f in dataclasses.fields(group)})
    for key, text in NON_DEFAULT.items():
        expected = _toml_value(text)
        expected = tuple(expected) if isinstance(expected, list) else expected
        assert read[key] == expected and type(read[key]) is type(expected), key
    with pytest.raises(dataclasses.FrozenInstanceError):
        settings.steady.cfl = 1.0


def test_absent_keys_take_the_declared_defaults(tmp_path):
    """An empty [cfd] gives the dataclasses' own field defaults: one copy of each."""
    path = tmp_path / "bare.toml"
    path.write_text('[run]\nname = "bare"\nt_end = 1.0\ncoupling_dt = 0.1\n')
    settings = CfdSettings.from_scenario(load_scenario(path))
    assert settings == CfdSettings(cfd.MeshSettings(), cfd.OperatorSettings(), cfd.SteadySettings(),
                                   cfd.DualTimeSettings(), cfd.CoupledSettings(), cfd.LoadsSettings())


@pytest.mark.parametrize("key, text, problem", [
    ("flux", '"ausm"', "must be one of hllc, roe"),
    ("limiter", '"minmod"', "must be one of"),
    ("order", "3", "must be one of 1, 2"),
    ("iterations", "2.5", "must be an integer"),
    ("cfl", "-1.0", "must be > 0"),
    ("cfl_growth", "0.9", "must be >= 1.0"),
    ("dual_subiterations", "0", "must be >= 1"),
    ("dual_predictor", '"cubic"', "must be one of previous, extrapolate"),
    ("steady_cache", '"yes"', "must be true or false"),
    ("symmetry", '["x"]', "'x' is not one of y, z"),
    ("symmetry", '["z", "z"]', "names a plane twice"),
    ("farfield_lateral", "-1.0", "must be > 0"),
    ("dual_subiterationz", "3", "unknown key"),
    ("base_pressure", '"love"', "must be one of computed, correlation"),
])
def test_bad_values_are_refused_naming_file_key_and_value(tmp_path, key, text, problem):
    path = _scenario_file(tmp_path, f"{key} = {text}")
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    assert err.value.file == str(path) and err.value.key == f"cfd.{key}"
    assert err.value.value == _toml_value(text) and problem in err.value.problem


def test_the_allowed_names_are_the_variants_that_exist():
    """Each flux and limiter name has its module flux/<name>.py, limiters/<name>.py whose
    NAME and kernel ID agree with the registry; each predictor is a function."""
    from jettison.services.cfd import flux, limiters
    from jettison.services.cfd.time.predictors import PREDICTORS

    for package, registry in ((flux, flux.FLUXES), (limiters, limiters.LIMITERS)):
        for name, kernel_id in registry.items():
            if name == "none":
                continue
            module = __import__(f"{package.__name__}.{name}", fromlist=["NAME"])
            assert (module.NAME, module.ID) == (name, kernel_id)
    assert cfd.KEYS["flux"].choices == tuple(flux.FLUXES)
    assert cfd.KEYS["limiter"].choices == tuple(limiters.LIMITERS)
    assert cfd.KEYS["dual_predictor"].choices == tuple(PREDICTORS) and all(map(callable, PREDICTORS.values()))


def test_every_declared_cfd_key_is_read_by_the_cfd():
    """A key nobody reads is a lie in the docs: each must appear as `.key` in the CFD's
    code outside its declaration."""
    source = "\n".join(p.read_text() for p in CFD_SOURCE.rglob("*.py") if p.name != "settings.py"
                       or p.parent != CFD_SOURCE)
    unread = [key for key in cfd.KEYS if f".{key}" not in source and f'"{key}"' not in source]
    assert not unread


def test_loading_a_scenario_imports_no_solver_library():
    code = ("import json, sys\nfrom jettison.scenario import load_scenario, builtin_scenario_path\n"
            "load_scenario(builtin_scenario_path('standard'))\nprint(json.dumps(sorted(sys.modules)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    heavy = [m for m in json.loads(out) if m.split(".")[0] in ("numba", "gmsh", "dartpy", "llvmlite")]
    assert not heavy, heavy[:5]
