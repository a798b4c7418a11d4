"""summary.json's "uncertainty": quoted for the studied setup only, from the study's GCI.

Expectations: the study's own numbers (a band is value * (1 -/+ GCI)), and that any change
of the physics (a spring's power, the flow) or a preset the study did not run gives null,
while what does not change the answer (the run's name, what the CFD writes) keeps it.
"""

from __future__ import annotations

import copy

import pytest

from jettison.scenario import builtin_scenario_path, load_scenario
from jettison.verification.gci import three_mesh
from jettison.verification.uncertainty import fingerprint, for_run

STANDARD = load_scenario(builtin_scenario_path("standard"))
CELLS = {"draft": 32_000, "coarse": 131_000, "medium": 302_000}


def a_study() -> dict:
    values = {"draft": 2.40, "coarse": 1.95, "medium": 1.89}
    result = three_mesh((values["medium"], values["coarse"], values["draft"]),
                        (CELLS["medium"], CELLS["coarse"], CELLS["draft"]))
    figure = {"values": values, "order": result.order, "extrapolated": result.extrapolated,
              "gci": {"medium": result.gci_fine, "coarse": result.gci_medium}, "oscillatory": False}
    return {"reference": "docs/verification.md#mesh-convergence", "fingerprint": fingerprint(STANDARD),
            "presets": CELLS, "figures": {"booster_right": {"dVy_m_s": figure}}}


def with_changes(**tables) -> dict:
    scenario = copy.deepcopy(STANDARD)
    for table, changes in tables.items():
        scenario[table].update(changes)
    return scenario


def test_the_studied_setup_gets_its_band():
    study = a_study()
    got = for_run(STANDARD, study)["bodies"]["booster_right"]["dVy_m_s"]
    gci = study["figures"]["booster_right"]["dVy_m_s"]["gci"]["coarse"]
    assert got["value"] == 1.95 and got["gci"] == gci
    assert got["band"] == pytest.approx([1.95 * (1 - gci), 1.95 * (1 + gci)])
    distance = abs(1.95 - got["extrapolated"]) / got["extrapolated"]
    assert got["error_vs_extrapolated"] == pytest.approx(distance)


def test_a_preset_of_the_study_without_a_gci_gets_its_distance_only():
    got = for_run(with_changes(cfd={"preset": "draft"}), a_study())
    entry = got["bodies"]["booster_right"]["dVy_m_s"]
    assert got["preset"] == "draft" and entry["gci"] is None and entry["band"] is None
    assert entry["error_vs_extrapolated"] > 0.2


@pytest.mark.parametrize("changes", [{"cfd": {"preset": "fine"}}, {"flow": {"mach": 2.0}},
                                     {"run": {"coupling_dt": 5e-4}}], ids=["preset", "flow", "step"])
def test_an_unstudied_setup_gets_null(changes):
    assert for_run(with_changes(**changes), a_study()) is None


def test_what_does_not_change_the_answer_keeps_the_band():
    same = with_changes(run={"name": "mine", "checkpoint_every": 7}, cfd={"volume_every": 10})
    assert for_run(same, a_study()) is not None


def test_a_run_recorded_before_a_key_existed_has_the_setup_of_its_default():
    """A key declared later (here [cfd] sweep_blocks) is absent from an older run's
    scenario.json; its default keeps what the code did before, so that run is the same
    setup as today's with the default, and not the same as one with another value."""
    older = copy.deepcopy(STANDARD)
    del older["cfd"]["sweep_blocks"]
    assert fingerprint(older) == fingerprint(with_changes(cfd={"sweep_blocks": 1}))  # the default
    assert fingerprint(older) != fingerprint(with_changes(cfd={"sweep_blocks": 8}))
    assert fingerprint(older) == fingerprint(STANDARD)  # which sweeps sequentially since 25 December


def test_the_shipped_study_covers_the_standard_case():
    """config/verification/uncertainty.json is the study of today's config/standard.toml:
    a change to the standard case's physics or numerics (22 December: its sweep blocks)
    without a new study would leave every default run's summary.json without a band."""
    got = for_run(STANDARD)
    assert got is not None and got["preset"] == "coarse"
    entry = got["bodies"]["booster_right"]["dVy_m_s"]
    low, high = entry["gci_range_from_scatter"]
    assert low <= entry["gci"] <= high
