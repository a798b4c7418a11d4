"""The coupled flow's remesh-before-step path: a deformed mesh that is already bad is
never used for a step; the mesh is regenerated at the poses of t^n, the flow moved
onto it conservatively, and the step taken on the new mesh from a fresh time history.

With `lookahead_steps = 0` the watch predicts no motion, so it cannot warn a step
ahead (REMESH_AFTER): the first mesh below the quality limit is refused as it stands
(REMESH_BEFORE), which is the path a sudden change of motion takes in a run.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from jettison.scenario import load_scenario
from jettison.services.cfd.coupled.flow import CoupledFlow
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.motion.watch import WatchSettings
from jettison.services.cfd.participant import initial_poses
from jettison.services.cfd.settings import CfdSettings

SCENARIO = Path(__file__).parent / "data" / "cfd_single_booster.toml"
DT = 1e-3
VELOCITY = np.array([0.0, 60.0, 0.0])  # m/s, world: 6 cm a step, sideways in the z = 0 plane
EPS = np.finfo(float).eps


def _volumes(nodes, tets):
    """Tet volumes (b - a) . ((c - a) x (d - a)) / 6, m³, written here, not the solver's."""
    a, b, c, d = (nodes[tets[:, k]] for k in range(4))
    return np.einsum("ij,ij->i", b - a, np.cross(c - a, d - a)) / 6.0


def _spy_on_remesh(moving):
    """Wrap moving.remesh to keep what it was given and what it made: per side the node
    positions, the cells (in U's row order), U and the far-field box."""
    seen = []
    remesh = moving.remesh

    def spied(U, **options):
        old = (moving.ale.nodes.copy(), moving.mesh.tets.copy(), U.copy(), moving.farfield)
        U_new, report = remesh(U, **options)
        seen.append((old, (moving.mesh.nodes.copy(), moving.mesh.tets.copy(), U_new.copy(), moving.farfield)))
        return U_new, report

    moving.remesh = spied
    return seen


def test_a_mesh_gone_bad_is_regenerated_before_the_step():
    scenario = load_scenario(SCENARIO)
    poses = initial_poses(scenario)
    meshed_at = []

    def mesher(p, box):
        meshed_at.append(np.array(p["booster"][0]))
        return generate_mesh(scenario, "draft", p, box)

    watch = WatchSettings(min_quality_ratio=0.8, lookahead_steps=0.0)
    settings = CfdSettings.from_scenario(scenario)
    settings = dataclasses.replace(settings, dual=dataclasses.replace(settings.dual, dual_subiterations=3))
    flow = CoupledFlow(scenario, mesher, poses, DT, settings, watch)
    transfers = _spy_on_remesh(flow.moving)
    cm0, q = poses["booster"]
    remeshes, n = [], 0
    while not remeshes and n < 40:
        n += 1
        remeshes = flow.advance({"booster": (cm0 + VELOCITY * n * DT, q)}, DT)
        assert not flow.finish_step()  # without look-ahead, never a remesh after the step
    assert remeshes and remeshes[0]["when"] == "before step", "the mesh never went bad"
    assert n > 2  # it degraded over several steps, not at once
    # Regenerated at t^n (the last good poses), then deformed to t^{n+1}.
    np.testing.assert_allclose(meshed_at[-1], cm0 + VELOCITY * (n - 1) * DT, atol=1e-12)
    np.testing.assert_allclose(flow.moving.poses["booster"][0], cm0 + VELOCITY * n * DT, atol=1e-12)
    # The new mesh starts a new time history: BDF1, no U^{n-1} from other cells.
    assert flow.stepper.ale.scheme == "bdf1"
    assert np.all(np.isfinite(flow.U))
    _check_conservative(transfers, remeshes[0])


def _check_conservative(transfers, record):
    """Reference: conservation of mass, momentum and energy. The totals sum_i V_i U_i on
    the old mesh (at its deformed nodes) and on the new one must agree to the round-off
    of such sums, relative to sum_i V_i |U_i|: a recursive sum of n terms errs by up to
    n eps of that scale (Higham, Accuracy and Stability, sec. 4.2), pairwise ones less.
    A far-field box that grew would add a region counted as added, not conserved
    (remesh/transfer.py; tests/test_cfd_remesh_transfer.py checks that account); here
    the body drifts centimetres in a box reaching 12 m to each side, so the box must stay as it
    was and the old totals are the whole target. Without the conservation correction
    the totals differ by 1e-7 to 1e-3 of that scale on this mesh."""
    assert len(transfers) == 1
    (nodes_old, tets_old, U_old, box_old), (nodes_new, tets_new, U_new, box_new) = transfers[0]
    assert box_new is not None
    np.testing.assert_array_equal(box_new.lower, box_old.lower)
    np.testing.assert_array_equal(box_new.upper, box_old.upper)
    assert len(tets_new) != len(tets_old)  # another mesh: conservation is not trivial
    V_old, V_new = _volumes(nodes_old, tets_old), _volumes(nodes_new, tets_new)
    assert V_old.min() > 0.0 and V_new.min() > 0.0
    scale = V_old @ np.abs(U_old)
    error = (V_new @ U_new - V_old @ U_old) / scale
    tolerance = max(len(tets_old), len(tets_new)) * EPS
    assert np.all(np.abs(error) <= tolerance), (error, tolerance)
    assert abs(record["mass_error"] - error[0]) <= tolerance  # and the run's record says so
