"""The coupled CFD's [cfd] keys: declared for the scenario spec, read with their defaults.

Reference: the spec's own validator (jettison/scenario/validate.py) with the CFD table
extended by COUPLED_KEYS, as schema.py is to do; and the documented defaults."""

import pytest

from jettison.scenario.schema import CFD, SECTIONS, scenario_spec
from jettison.scenario.spec import Context, ScenarioError, Table
from jettison.scenario.validate import validate_table
from jettison.services.cfd.coupled.scenario_keys import COUPLED_KEYS
from jettison.services.cfd.coupled.settings import CoupledSettings, coupled_settings
from jettison.services.cfd.errors import CfdInputError


def _validate_cfd(cfd: dict) -> dict:
    table = Table({**CFD.keys, **COUPLED_KEYS}, optional=True)
    spec = scenario_spec({**SECTIONS, "cfd": table})
    scenario = {"run": {"name": "k", "t_end": 1.0, "coupling_dt": 0.1}, "cfd": cfd}
    return validate_table(scenario, spec, Context("test"))["cfd"]


def test_declared_keys_validate_and_bad_values_are_refused():
    cfd = _validate_cfd({"coupling": "quasi_steady", "field_every": 10, "dual_subiterations": 4,
                         "steady_cache": False})
    assert cfd["coupling"] == "quasi_steady" and cfd["dual_drop"] is None
    for bad in ({"coupling": "bogus"}, {"dual_subiterations": 0}, {"dual_predictor": "x"}):
        with pytest.raises(ScenarioError):
            _validate_cfd(bad)


def test_defaults_and_options_fallback():
    assert coupled_settings({}) == CoupledSettings()
    s = coupled_settings({"coupling": None, "field_every": 5}, {"coupling": "quasi_steady", "field_every": 9})
    assert s.coupling == "quasi_steady" and s.field_every == 5  # [cfd] wins over options
    with pytest.raises(CfdInputError, match="coupling"):
        coupled_settings({"coupling": "implicit"})
    with pytest.raises(CfdInputError, match="steady_cache"):
        coupled_settings({"steady_cache": "yes"})
