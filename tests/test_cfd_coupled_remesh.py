"""The coupled flow's remesh-before-step path: a deformed mesh that is already bad is
never used for a step; the mesh is regenerated at the poses of t^n, the flow moved
onto it conservatively, and the step taken on the new mesh from a fresh time history.

With `lookahead_steps = 0` the watch predicts no motion, so it cannot warn a step
ahead (REMESH_AFTER): the first mesh below the quality limit is refused as it stands
(REMESH_BEFORE), which is the path a sudden change of motion takes in a run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from jettison.scenario import load_scenario
from jettison.services.cfd.coupled.flow import CoupledFlow
from jettison.services.cfd.coupled.settings import CoupledSettings
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.motion.watch import WatchSettings
from jettison.services.cfd.participant import initial_poses

SCENARIO = Path(__file__).parent / "data" / "cfd_single_booster.toml"
DT = 1e-3
VELOCITY = np.array([0.0, 60.0, 0.0])  # m/s, world: 6 cm a step, sideways in the z = 0 plane


def test_a_mesh_gone_bad_is_regenerated_before_the_step():
    scenario = load_scenario(SCENARIO)
    poses = initial_poses(scenario)
    meshed_at = []

    def mesher(p, box):
        meshed_at.append(np.array(p["booster"][0]))
        return generate_mesh(scenario, "draft", p, box)

    watch = WatchSettings(min_quality_ratio=0.8, lookahead_steps=0.0)
    flow = CoupledFlow(scenario, mesher, poses, DT, CoupledSettings(dual_subiterations=3), watch)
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
    # The transfer is conservative (to round-off; the record is the transfer's own measure)
    # and the new mesh starts a new time history: BDF1, no U^{n-1} from other cells.
    assert abs(remeshes[0]["mass_error"]) < 1e-12
    assert flow.stepper.ale.scheme == "bdf1"
    assert np.all(np.isfinite(flow.U))
