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
(normals, areas, centroids, least-squares weights, limiter eps², grid speeds), then
runs DualTimeStepper's sub-iterations from a predictor: U^n (default) or the linear
extrapolation of V U from t^{n-1} and t^n.
The end point is the same (the sub-iterations solve R* = 0). Measured on the standard case (draft, second
order, 30 steps of a 300 m/s² separation, booster side force against 40
sub-iterations): with 10 sub-iterations the extrapolation cuts the largest error
from 63 N to 49 N, but with 5 or fewer it amplifies the unconverged part (1100 N);
hence U^n by default.
"""

from __future__ import annotations

import numpy as np

from ..limiters import venkatakrishnan_eps2
from ..motion.gcl import AleStep
from ..preprocess import FVMesh
from ..residual import SpatialOperator
from .dual import DualTimeSettings, DualTimeStepper, StepStats

# Start of the sub-iterations: U^n ("previous") or the linear extrapolation in time of
# V U from t^{n-1}, t^n ("extrapolate"; U^n on the first step of a mesh).
PREDICTORS = ("previous", "extrapolate")


def update_geometry(op: SpatialOperator, mesh: FVMesh, venkat_k: float, limiter_length: float) -> None:
    """Put `op` on `mesh` (same cells and faces, moved nodes): the geometry-derived arrays
    (least-squares weights, Venkatakrishnan eps² per cell) are recomputed."""
    op.mesh = mesh
    op.stencil.update_geometry(mesh)
    op.eps2_cell = venkatakrishnan_eps2(mesh.cell_volume, venkat_k, limiter_length)


class AleDualTimeStepper(DualTimeStepper):
    """BDF1/BDF2 dual time with the volumes of each time level (see the module doc).

    venkat_k, limiter_length: the operator's limiter settings, needed to recompute eps²
    as the cells change size. A new mesh (remesh) needs a new stepper: the history of
    U and V lives on the old cells.
    """

    def __init__(self, op: SpatialOperator, settings: DualTimeSettings, U: np.ndarray,
                 venkat_k: float = 0.05, limiter_length: float = 1.0, predictor: str = "previous"):
        if predictor not in PREDICTORS:
            raise ValueError(f"[cfd] dual_predictor = {predictor!r}; choose one of {list(PREDICTORS)}")
        super().__init__(op, settings, U)
        self.predictor = predictor
        self.venkat_k, self.limiter_length = venkat_k, limiter_length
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
        update_geometry(self.op, ale_step.mesh, self.venkat_k, self.limiter_length)
        self.op.face_vgn[:] = ale_step.face_vgn
        if ale_step.scheme == "bdf1":
            self.previous = None
        return super().step(U)

    def _predict(self, U: np.ndarray, Un: np.ndarray) -> None:
        if self.predictor == "extrapolate" and self.previous is not None:
            _extrapolate(U, Un, self.previous, self.ale, self.op.gamma)


def _extrapolate(U, Un, Unm1, ale: AleStep, gamma: float) -> None:
    """U = (2 V^n U^n - V^{n-1} U^{n-1}) / V^{n+1}: the conserved amounts V U continued
    linearly in time; cells where that would make rho or p non-positive keep U^n."""
    v_old, v_new = ale.volume_old[:, None], ale.volume_new[:, None]
    v_older = ale.volume_older[:, None] if ale.volume_older is not None else v_old
    guess = (2.0 * v_old * Un - v_older * Unm1) / v_new
    rho = guess[:, 0]
    kinetic = 0.5 * np.einsum("cx,cx->c", guess[:, 1:4], guess[:, 1:4]) / np.where(rho > 0.0, rho, 1.0)
    p = (gamma - 1.0) * (guess[:, 4] - kinetic)
    ok = (rho > 0.0) & (p > 0.0)
    U[ok] = guess[ok]
