"""Galilean invariance of the coupled CFD: a body moving at constant velocity w through
a free stream u_inf carries the load of the same body held still in u_inf - w.

Reference: the steady flow around the body at rest in the equivalent stream u_inf - w
(same mesh, same solver). Its Galilean transform (velocity + w; energy accordingly)
is the exact flow around the moving body, so starting the moving run from it, the
loads must stay at the steady ones while the body moves 12.5 cm (5 steps of 1 ms at
|w| = 25 m/s) and the mesh deforms around it: both through ALE dual time and through
the quasi-steady mode. The moving walls' grid speed is what carries the sideslip:
the same flow with the walls at rest (the state before the first step) gives a side
force of the opposite sign, and the body at rest in u_inf has none (axisymmetric).
Tolerance: 1 % of |F| for the force and a 2 cm centre-of-pressure shift (|F| x 0.02 m)
for the moment: a body translated relative to its mesh sees its discrete answer
change by at most the discretisation error of the first-order draft mesh, of order a
per cent of the load (the standard case's left/right booster asymmetry is 1-2 %).
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from jettison.scenario import load_scenario
from jettison.services.cfd.coupled.flow import CoupledFlow
from jettison.services.cfd.coupled.settings import CoupledSettings
from jettison.services.cfd.gas import free_stream_from_flow
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.participant import initial_poses

SCENARIO = Path(__file__).parent / "data" / "cfd_single_booster.toml"
W = np.array([-20.0, 15.0, 0.0])  # m/s, world: the body flies into the stream and sideways
DT, STEPS = 1e-3, 5


def equivalent_flow(scenario: dict, w: np.ndarray) -> dict:
    """[flow] of the stream u_inf - w seen from a body moving at w."""
    fs = free_stream_from_flow(scenario["flow"])
    u = fs.velocity_world - w
    return {**scenario["flow"], "mach": float(np.linalg.norm(u) / fs.sound_speed),
            "direction_world": (u / np.linalg.norm(u)).tolist()}


def galilean_shift(U: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Conservative state seen from a frame moving at -w: u -> u + w."""
    out = U.copy()
    out[:, 4] += U[:, 1:4] @ w + 0.5 * U[:, 0] * (w @ w)
    out[:, 1:4] += U[:, :1] * w
    return out


@pytest.fixture(scope="module")
def case():
    scenario = load_scenario(SCENARIO)
    poses = initial_poses(scenario)
    raw = generate_mesh(scenario, "draft", poses)
    equivalent = copy.deepcopy(scenario)
    equivalent["flow"] = equivalent_flow(scenario, W)
    steady = CoupledFlow(equivalent, lambda p: raw, poses, DT, CoupledSettings())
    assert steady.converge_steady()["residual_drop"] >= 4.0
    cm = poses["booster"][0]
    return scenario, raw, poses, steady.U.copy(), steady.loads({"booster": cm})["booster"]


@pytest.mark.parametrize("coupling", ["dual_time", "quasi_steady"])
def test_moving_body_carries_the_equivalent_steady_load(case, coupling):
    scenario, raw, poses, U_steady, reference = case
    force_ref, moment_ref = np.asarray(reference["force"]), np.asarray(reference["moment"])
    scale = np.linalg.norm(force_ref)
    assert abs(force_ref[1]) > 0.2 * scale  # the sideslip load is large: a real check
    moving = CoupledFlow(scenario, lambda p: raw, poses, DT, CoupledSettings(coupling=coupling))
    moving.U[:] = galilean_shift(U_steady, W)
    moving.refresh()
    cm0, q = poses["booster"]
    at_rest = moving.loads({"booster": cm0})["booster"]["force"]
    assert at_rest[1] * force_ref[1] < 0.0  # walls at rest: the wrong answer
    for n in range(1, STEPS + 1):
        cm = cm0 + W * n * DT
        assert moving.advance({"booster": (cm, q)}, DT) == []
        assert moving.finish_step() == []
        load = moving.loads({"booster": cm})["booster"]
        np.testing.assert_allclose(load["force"], force_ref, atol=0.01 * scale, err_msg=f"step {n}")
        np.testing.assert_allclose(load["moment"], moment_ref, atol=0.02 * scale, err_msg=f"step {n}")
