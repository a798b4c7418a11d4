"""Dual time stepping: BDF2 in physical time, LU-SGS sub-iterations in pseudo time.

Each physical step solves the unsteady residual to a stated drop:
  R*(U) = V (3 U - 4 U^n + U^{n-1}) / (2 dt) + R(U) = 0   (BDF2; the first step BDF1:
  R* = V (U - U^n)/dt + R(U)),
by pseudo-time LU-SGS iterations whose diagonal adds the physical-time term:
  D_i = S_i (1/CFL + omega/2) + c V_i / dt,  c = 3/2 (BDF2) or 1 (BDF1);
with dual_scheme = "block" by block-implicit ones (time/block.py), sigma_i = S_i/CFL + c V_i/dt.
Sub-iterations stop when RMS(R*_rho / V) has dropped by `dual_drop` orders
below its value at the first sub-iteration, or after `dual_subiterations`
(`dual_drop`, `dual_subiterations`, `dual_cfl`: [cfd] keys, settings.py).

`dual_gradient_every = k` recomputes the reconstruction gradients and the limiter only on
sub-iterations 1, 1 + k, 1 + 2k, ...; the others reuse them. The vertex-stencil
gradients are about 60 % of a residual evaluation, and the sub-iterations converge to
the same U^{n+1} (at a fixed point the lagged gradients are the current ones); the
first sub-iteration always has fresh gradients of the predicted U.
After the last update the boundary faces' fluxes are evaluated once more, with the
gradients as they are (SpatialOperator.boundary_fluxes; the whole residual would cost
about 40 % of a sub-iteration, for interior fluxes nobody reads): the wall pressure and
the loads are then those of U^{n+1}, not of the state one update earlier.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ..euler.residual import SpatialOperator
from ..settings import DualTimeSettings, SteadySettings
from .block import BlockImplicitUpdate
from .implicit import ImplicitUpdate
from .settled import loads_change
from .steady import density_residual_norm


@njit(cache=True, parallel=True)
def bdf_residual(R, U, Un, Unm1, v_new, v_old, v_older, dt, bdf2, out):
    """out = R + (V^{n+1} U - V^n U^n) / dt (BDF1), or
    R + (3 V^{n+1} U - 4 V^n U^n + V^{n-1} U^{n-1}) / (2 dt) (BDF2), per cell; one
    pass, no temporaries (Unm1, v_older unused for BDF1)."""
    for c in prange(R.shape[0]):
        for k in range(R.shape[1]):
            if bdf2:
                out[c, k] = R[c, k] + (3.0 * v_new[c] * U[c, k] - 4.0 * v_old[c] * Un[c, k]
                                       + v_older[c] * Unm1[c, k]) / (2.0 * dt)
            else:
                out[c, k] = R[c, k] + (v_new[c] * U[c, k] - v_old[c] * Un[c, k]) / dt


@dataclass
class StepStats:
    subiterations: int
    drop: float


class DualTimeStepper:
    """Advances U by BDF2 steps of `dt` (s); remembers U^n and U^{n-1}. The LU-SGS
    update takes omega and max_change from the steady settings, as the t0 solve does."""

    def __init__(self, op: SpatialOperator, settings: DualTimeSettings, dt: float, U: np.ndarray,
                 steady: SteadySettings | None = None):
        steady = steady or SteadySettings()  # None: the declared defaults
        self.op = op
        self.settings, self.dt, self.omega = settings, dt, steady.lusgs_omega
        if settings.dual_scheme == "block":
            self.block = BlockImplicitUpdate(op, steady.block_sweeps, steady.max_change, steady.sweep_blocks)
        else:
            self.update = ImplicitUpdate(op, steady.lusgs_omega, steady.max_change, steady.sweep_blocks)
        self.previous = None  # U^{n-1}
        self.time = 0.0
        # The loads stop (dual_loads_tolerance): a LoadsProbe and the points (the bodies'
        # CMs at t^{n+1}, world) its moments are about, set by the caller for each step.
        self.loads_probe, self.loads_points = None, {}
        self.R = np.zeros_like(U)
        self.Rstar = np.zeros_like(U)

    def _volumes(self):
        """(V^{n+1}, V^n, V^{n-1}) per cell: one fixed volume here."""
        V = self.op.mesh.cell_volume
        return V, V, V

    def _unsteady_residual(self, U, Un, Unm1, R):
        """(R*, c): the unsteady residual, and the physical-time diagonal factor c."""
        v_new, v_old, v_older = self._volumes()
        bdf2 = Unm1 is not None
        bdf_residual(R, U, Un, Unm1 if bdf2 else Un, v_new, v_old, v_older, self.dt, bdf2,
                     self.Rstar)
        return self.Rstar, (1.5 if bdf2 else 1.0)

    def step(self, U: np.ndarray) -> StepStats:
        """U (in place) from U^n to U^{n+1}; returns the sub-iterations used and the drop."""
        Un = U.copy()
        self._predict(U, Un)
        return self._subiterate(U, Un)

    def _predict(self, U: np.ndarray, Un: np.ndarray) -> None:
        """The start of the sub-iterations, in U: U^n here; subclasses may extrapolate."""

    def _loads_settled(self, before, used: int):
        """(loads now, whether the step may end on them): the loads of the residual just
        evaluated against those of the sub-iteration before (time/settled.py's measure),
        once dual_min_subiterations have run; (None, False) when the stop is off."""
        s = self.settings
        if s.dual_loads_tolerance <= 0.0 or self.loads_probe is None:
            return None, False
        now = self.loads_probe(self.loads_points)
        settled = (before is not None and used > s.dual_min_subiterations
                   and loads_change([before, now], self.loads_probe.lengths) <= s.dual_loads_tolerance)
        return now, settled

    def _subiterate(self, U: np.ndarray, Un: np.ndarray) -> StepStats:
        """Pseudo-time LU-SGS iterations on R*(U) = 0 from the predicted U."""
        s, op, R = self.settings, self.op, self.R
        norm0, drop, used, loads = None, 0.0, 0, None
        for used in range(1, s.dual_subiterations + 1):  # noqa: B007 (reported after the loop)
            op.residual(U, R, lagged_gradients=(used - 1) % s.dual_gradient_every != 0)
            Rstar, c = self._unsteady_residual(U, Un, self.previous, R)
            norm = density_residual_norm(Rstar, op.mesh.cell_volume)
            norm0 = norm0 or max(norm, 1e-300)
            drop = float(np.log10(norm0 / max(norm, 1e-300)))
            if drop >= s.dual_drop:
                break
            loads, settled = self._loads_settled(loads, used)
            if settled:
                break
            physical = c * op.mesh.cell_volume / self.dt
            if s.dual_scheme == "block":
                self.block(U, Rstar, op.spectral / s.dual_cfl + physical)
            else:
                self.update(U, Rstar, op.spectral * (1.0 / s.dual_cfl + 0.5 * self.omega) + physical)
        else:  # no break: U was updated after the last residual; wall fluxes of U^{n+1}
            op.boundary_fluxes(U)
        self.previous = Un
        self.time += self.dt
        return StepStats(subiterations=used, drop=drop)
