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
from jettison.services.cfd.euler.gas import free_stream_from_flow
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.participant import initial_poses
from jettison.services.cfd.settings import CfdSettings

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
    steady = CoupledFlow(equivalent, lambda p, box: raw, poses, DT, CfdSettings.from_scenario(equivalent))
    assert steady.converge_steady()["residual_drop"] >= 4.0
    cm = poses["booster"][0]
    return scenario, raw, poses, steady.U.copy(), steady.loads({"booster": cm})["booster"]


@pytest.mark.parametrize("coupling", ["dual_time", "quasi_steady"])
def test_moving_body_carries_the_equivalent_steady_load(case, coupling):
    scenario, raw, poses, U_steady, reference = case
    force_ref, moment_ref = np.asarray(reference["force"]), np.asarray(reference["moment"])
    scale = np.linalg.norm(force_ref)
    assert abs(force_ref[1]) > 0.2 * scale  # the sideslip load is large: a real check
    settings = CfdSettings.from_scenario(scenario).replace(coupling=coupling)
    moving = CoupledFlow(scenario, lambda p, box: raw, poses, DT, settings)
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


def test_remesh_mid_run_conserves_and_stays_within_the_mesh_to_mesh_spread(case):
    """A strict quality watch (remesh when the worst cell's quality falls 3 % below its
    initial value) makes the mesh regenerate after a few steps of the same motion.
    References: the transfer conserves mass, momentum and energy (the correction of
    remesh/transfer.py; round-off, 1e-12 of the totals); after the remesh the loads
    belong to another mesh, whose own steady answer (equivalent stream, new mesh at the
    remesh pose) differs from the first by the draft's discretisation error. Three steps
    after the remesh the load must lie within that mesh-to-mesh spread plus the 1 %
    (force) and 2 cm (moment) of the test above, of the new mesh's steady answer."""
    from jettison.services.cfd.motion.watch import WatchSettings

    scenario, raw, poses, U_steady, reference = case
    mesher = lambda p, box: raw if p is poses else generate_mesh(scenario, "draft", p, box)  # noqa: E731
    moving = CoupledFlow(scenario, mesher, poses, DT, CfdSettings.from_scenario(scenario),
                         watch=WatchSettings(min_quality_ratio=0.97))
    moving.U[:] = galilean_shift(U_steady, W)
    moving.refresh()
    cm0, q = poses["booster"]
    remeshes, steps_after = [], 0
    for n in range(1, 16):
        cm = cm0 + W * n * DT
        remeshes += moving.advance({"booster": (cm, q)}, DT)
        load = moving.loads({"booster": cm})["booster"]
        done = moving.finish_step()
        if done and not remeshes:
            remesh_pose, new_raw = (cm, q), moving.moving.raw
        remeshes += done
        steps_after += bool(remeshes) and not done
        if steps_after == 3:
            break
    assert len(remeshes) == 1 and steps_after == 3, remeshes
    record = remeshes[0]
    assert record["when"] == "after step"
    for key in ("mass_error", "momentum_error", "energy_error"):
        assert abs(record[key]) < 1e-12, record
    equivalent = copy.deepcopy(scenario)
    equivalent["flow"] = equivalent_flow(scenario, W)
    steady_new = CoupledFlow(equivalent, lambda p, box: new_raw, {"booster": remesh_pose}, DT,
                             CfdSettings.from_scenario(equivalent))
    steady_new.converge_steady()
    new_ref = steady_new.loads({"booster": remesh_pose[0]})["booster"]
    spread_f = np.abs(np.subtract(new_ref["force"], reference["force"]))
    spread_m = np.abs(np.subtract(new_ref["moment"], reference["moment"]))
    scale = np.linalg.norm(reference["force"])
    assert np.all(np.abs(np.subtract(load["force"], new_ref["force"])) <= spread_f + 0.01 * scale)
    assert np.all(np.abs(np.subtract(load["moment"], new_ref["moment"])) <= spread_m + 0.02 * scale)
