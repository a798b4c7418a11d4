"""The CFD stops a run whose t = 0 steady flow diverged, before its first step.

22 December: the quarter domain on medium ended its t0 flow at the 2000-iteration cap
1.2 orders above its start, stepped from it for 15 minutes and died on non-finite loads.
References: the solver's own record of a flow that went non-finite (a state with a
negative pressure in one cell: its residual is NaN, SteadySolver stops "diverged"),
and that medium run's record; a flow that converged, or ran to its cap below its start,
goes on as before.
"""

from __future__ import annotations

import numpy as np
import pytest

from jettison.interface.participant import ParticipantError
from jettison.services.cfd.euler.gas import FreeStream
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.boxmesh import box_mesh
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.raw import Patch
from jettison.services.cfd.participant import refuse_diverged
from jettison.services.cfd.settings import SteadySettings
from jettison.services.cfd.time.steady import SteadySolver, steady_record

SIDES = ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")


def _solve_from(U: np.ndarray, mesh, fs) -> dict:
    settings = SteadySettings(iterations=20, loads_tolerance=0.0)
    result = SteadySolver(SpatialOperator(mesh, fs), settings).solve(U)
    return steady_record(result)


def test_a_flow_that_went_non_finite_is_refused_naming_the_key():
    raw = box_mesh((4, 4, 4), (1.0, 1.0, 1.0), patches={s: Patch(s, "farfield") for s in SIDES},
                   jitter=0.2, seed=5)
    mesh = build_fv_mesh(raw)
    fs = FreeStream(1.6, np.array([1.0, 0.0, 0.0]), 4728.9, 1.4, 287.053)
    U = np.tile(fs.conservative(), (mesh.n_cells, 1))
    U[7, 4] = -1.0  # energy below the kinetic: negative pressure
    record = _solve_from(U, mesh, fs)
    assert record["stopped_on"] == "diverged"
    with pytest.raises(ParticipantError, match=r"t = 0 steady flow diverged.*\[cfd\] iterations = 20"):
        refuse_diverged(record, 20)


def test_the_cap_above_the_start_is_refused_and_below_it_goes_on():
    medium_quarter = {"iterations": 2000, "residual_drop": -1.199, "stopped_on": "cap", "loads_change": None}
    with pytest.raises(ParticipantError, match="diverged"):
        refuse_diverged(medium_quarter, 2000)
    for record in ({**medium_quarter, "residual_drop": 0.4},  # short of its target: goes on, as before
                   {"iterations": 175, "residual_drop": 4.84, "stopped_on": "loads", "loads_change": 5.6e-4}):
        refuse_diverged(record, 2000)
