"""Dual time stepping on a moving mesh (ALE): one cell volume per time level.

On a mesh whose cells change volume the semi-discrete law is d(V U)/dt + R(U) = 0,
so the physical-time term of the unsteady residual takes each level's own volume:
  BDF1:  R* = (V^{n+1} U - V^n U^n) / dt + R(U),
  BDF2:  R* = (3 V^{n+1} U - 4 V^n U^n + V^{n-1} U^{n-1}) / (2 dt) + R(U),
with R evaluated on the t^{n+1} geometry and the face grid speeds v_g,n that the
mesh motion made for the same scheme (motion/gcl.py): together they satisfy the
discrete geometric conservation law, so a uniform flow stays uniform to round-off.
The LU-SGS diagonal adds c V^{n+1} / dt (c = 1 BDF1, 3/2 BDF2); the scheme of each
step is the one the ALE geometry was made for (BDF1 on the first step of a mesh).

`AleDualTimeStepper.step(U, ale_step)` moves the operator onto the step's geometry
(SpatialOperator.move_to: normals, areas, centroids, least-squares weights, limiter
eps², grid speeds), then runs DualTimeStepper's sub-iterations from the named
predictor (time/predictors.py).
"""

from __future__ import annotations

import numpy as np

from ..euler.residual import SpatialOperator
from ..motion.gcl import AleStep
from ..settings import DualTimeSettings, SteadySettings
from .dual import DualTimeStepper, StepStats
from .predictors import PREDICTORS


class AleDualTimeStepper(DualTimeStepper):
    """BDF1/BDF2 dual time with the volumes of each time level (see the module doc).
    A new mesh (remesh) needs a new stepper: the history of U and V lives on the old cells."""

    def __init__(self, op: SpatialOperator, settings: DualTimeSettings, dt: float, U: np.ndarray,
                 steady: SteadySettings | None = None):
        super().__init__(op, settings, dt, U, steady)
        self.predict = PREDICTORS[settings.dual_predictor]
        self.ale: AleStep | None = None

    def _volumes(self):
        a = self.ale
        return a.volume_new, a.volume_old, (a.volume_older if a.volume_older is not None else a.volume_old)

    def _unsteady_residual(self, U, Un, Unm1, R):
        return super()._unsteady_residual(U, Un, None if self.ale.scheme == "bdf1" else Unm1, R)

    def step(self, U: np.ndarray, ale_step: AleStep | None = None) -> StepStats:
        """U (in place) from U^n on the t^n mesh to U^{n+1} on ale_step's mesh."""
        if ale_step is None:
            raise ValueError("AleDualTimeStepper.step needs the step's AleStep (MovingMesh.advance().ale)")
        if ale_step.scheme == "bdf2" and self.previous is None:
            raise ValueError("a BDF2 ALE step needs U^{n-1}: this stepper has taken no step on this mesh")
        if not np.allclose(ale_step.mesh.cell_volume, ale_step.volume_new, rtol=1e-12, atol=0.0):
            raise ValueError("AleDualTimeStepper needs flux_geometry 'end' (fluxes on the t^{n+1} mesh)")
        self.ale = ale_step
        self.op.move_to(ale_step.mesh, ale_step.face_vgn)
        if ale_step.scheme == "bdf1":
            self.previous = None
        return super().step(U)

    def _predict(self, U: np.ndarray, Un: np.ndarray) -> None:
        if self.previous is not None:  # U^n on the first step of a mesh
            self.predict(U, Un, self.previous, self.ale, self.op.gamma)
