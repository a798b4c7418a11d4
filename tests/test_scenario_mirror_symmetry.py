"""A CFD symmetry plane must be a symmetry of the whole scenario, checked before anything runs.

References: the dynamics itself (a scenario the check accepts stays its own mirror image
under DART, to round-off, the check's mapping of vectors and pseudo-vectors included),
and the scenario files (a refusal names the file that set the key, the key and its value).
"""

from __future__ import annotations

import copy
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest

from jettison.scenario import ScenarioError, load_scenario
from jettison.scenario.mirror import check_mirror_symmetry, mirrored
from jettison.service import runnable
from jettison.services.dynamics.solver import DynamicsSolver, run_to_end

STANDARD = Path(__file__).resolve().parents[1] / "config" / "standard.toml"


def standard(planes: list[str]) -> dict:
    scenario = load_scenario(STANDARD)
    scenario["cfd"]["symmetry"] = planes
    return scenario


def test_the_standard_case_is_its_own_mirror_image_about_both_planes():
    check_mirror_symmetry(standard(["y", "z"]))


def _break(scenario: dict, path: str, value) -> None:
    *tables, last = path.split(".")
    target = scenario
    for part in tables:
        target = target[int(part)] if isinstance(target, list) else target[part]
    target[int(last) if isinstance(target, list) else last] = value


@pytest.mark.parametrize("plane, path, value, key", [
    ("y", "springs.S5.force_max", 5100.0, "springs.S5.force_max"),
    ("y", "bodies.booster_left.mass", 2001.0, "bodies.booster_left.mass"),
    ("y", "joints.J4.release.angle_deg", 1.2, "joints.J4.release.angle_deg"),
    ("y", "environment.gravity_world.1", 0.1, "environment.gravity_world"),
    ("y", "flow.direction_world.1", 0.01, "flow.direction_world"),
    # a yaw rate of the right booster needs the opposite yaw rate on the left one
    ("y", "bodies.booster_right.angular_velocity_body.2", 0.1, "bodies.booster_left.angular_velocity_body"),
    # the Monte Carlo example's misalignment moves an anchor off the z = 0 symmetry
    ("z", "springs.S1.anchor_world.2", 0.26, "springs.S1.anchor_world"),
    ("z", "bodies.booster_right.velocity_world.2", 0.01, "bodies.booster_right.velocity_world"),
])
def test_a_broken_symmetry_is_refused_naming_the_key(plane, path, value, key):
    scenario = standard([plane])
    _break(scenario, path, value)
    with pytest.raises(ScenarioError, match=rf"standard.toml: {key} = .*{plane} = 0") as refused:
        check_mirror_symmetry(scenario)
    assert refused.value.key == key


def test_the_refusal_names_the_file_that_set_the_key(tmp_path):
    variant = tmp_path / "stronger-left-spring.toml"
    variant.write_text(f'extends = "{STANDARD}"\n[cfd]\nsymmetry = ["y", "z"]\n'
                       "[springs.S5]\nforce_max = 5100.0\n")
    with pytest.raises(ScenarioError, match=r"stronger-left-spring.toml: springs.S5.force_max = 5100.0"):
        runnable(load_scenario(variant), no_aero=False)


def test_a_run_without_the_cfd_is_not_held_to_its_planes(tmp_path):
    """--no-aero and the aero-table scenarios leave the CFD out: their planes are moot."""
    variant = tmp_path / "asymmetric.toml"
    variant.write_text(f'extends = "{STANDARD}"\n[springs.S1]\nanchor_world = [9.0, -0.1762, 0.26]\n')
    scenario = load_scenario(variant)
    runnable(scenario, no_aero=True)
    with pytest.raises(ScenarioError, match="springs.S1.anchor_world"):
        runnable(scenario, no_aero=False)


def _mirror_state(state: dict, axis: int) -> dict:
    """A body's state mirrored about the plane: positions and velocities as M x, the
    attitude as M R M (quaternion (w, -Mx) up to sign), the body rates as -M ω."""
    w, *vector = state["orientation_wxyz"]
    return {"position_world": mirrored(state["position_world"], axis),
            "velocity_world": mirrored(state["velocity_world"], axis),
            "orientation_wxyz": np.array([w, *(-mirrored(vector, axis))]),
            "angular_velocity_body": -mirrored(state["angular_velocity_body"], axis)}


def test_what_the_check_accepts_the_dynamics_keeps_mirrored():
    """The right booster thrown with an arbitrary velocity and body rates, the left one
    with their images by the check's rules: after 0.3 s of DART (releases, springs) the
    left booster's state is the mirror of the right's to round-off; giving the left
    booster the rates mirrored as a polar vector instead is refused."""
    scenario = standard(["y"])
    scenario["run"]["t_end"] = 0.3
    right = scenario["bodies"]["booster_right"]
    right["velocity_world"] = [0.3, 0.2, -0.1]
    right["angular_velocity_body"] = [0.05, -0.02, 0.04]
    left = scenario["bodies"]["booster_left"]
    left["velocity_world"] = mirrored(right["velocity_world"], 1).tolist()
    polar = copy.deepcopy(scenario)
    as_polar = mirrored(right["angular_velocity_body"], 1).tolist()
    polar["bodies"]["booster_left"]["angular_velocity_body"] = as_polar
    with pytest.raises(ScenarioError, match="bodies.booster_left.angular_velocity_body"):
        check_mirror_symmetry(polar)
    left["angular_velocity_body"] = (-mirrored(right["angular_velocity_body"], 1)).tolist()
    check_mirror_symmetry(scenario)
    result, _ = run_to_end(DynamicsSolver(scenario), scenario)
    got = asdict(result.bodies["booster_left"])
    expected = _mirror_state(asdict(result.bodies["booster_right"]), 1)
    moved = np.linalg.norm(np.subtract(got["position_world"], left["cm_world"]))
    assert moved > 0.1  # the booster has left its joints and springs behind
    for key, value in expected.items():
        assert np.allclose(got[key], value, rtol=0.0, atol=1e-9), key
