"""Bad models are rejected before anything runs, with the key and the value named.

Reference: each file under tests/data/dynamics_bad_*.toml breaks exactly one rule;
the error must name the dotted key and the offending value.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from jettison.scenario import ScenarioError, load_scenario
from jettison.services.dynamics.release import make_release

DATA = Path(__file__).parent / "data"


@pytest.mark.parametrize("name, key, value", [
    ("bad_joint_body", "joints.hold.bodies", "nosuchbody"),
    ("bad_stroke", "springs.forward.stroke", "-0.1"),
    ("bad_inertia_zero", "bodies.probe.inertia_body", "0.0"),
    ("bad_inertia_indefinite", "bodies.probe.inertia_body", "15.0"),
])
def test_bad_model_is_rejected_naming_key_and_value(name, key, value):
    with pytest.raises(ScenarioError) as err:
        load_scenario(DATA / f"dynamics_{name}.toml")
    message = str(err.value)
    assert key in message and value in message, message
    assert isinstance(err.value, ValueError)


def test_unknown_release_kind_names_the_value():
    with pytest.raises(ValueError, match="'explode'"):
        make_release({"kind": "explode"})
