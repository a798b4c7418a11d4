"""Steady solves: local time stepping, implicit LU-SGS (default) or explicit SSP-RK3.

Each iteration: R = R(U); local dt_i = CFL V_i / S_i with S_i = sum_f lambda_f A_f;
LU-SGS with D_i = S_i (1/CFL + omega/2) gives dU; U += a dU, with a <= 1 per cell so
that rho and p change by at most `max_change` (relative) and stay positive. CFL ramps geometrically
from cfl_start to cfl. Convergence is measured on the RMS of the density residual
R_rho / V (kg/(m³ s)); `residual_drop` is log10 of its first over its current value.
Once the drop passes `freeze_limiter_drop`, or the residual has stalled (less than
0.1 order gained in `freeze_limiter_stall` iterations), the limiter values are frozen,
so that limiter chatter does not stall convergence at shocks. The first
`first_order_iterations` run at first order (a robust start for strong transients).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from ..residual import SpatialOperator
from .explicit import ssp_rk3_step
from .lusgs import lusgs_sweeps, streamwise_order


@dataclass
class SteadySettings:
    scheme: str = "lusgs"  # or "explicit"
    cfl: float = 20.0
    cfl_start: float = 2.0
    cfl_growth: float = 1.1
    max_iterations: int = 1000
    residual_drop: float = 6.0  # orders of magnitude
    omega: float = 1.0
    freeze_limiter_drop: float = 3.0
    freeze_limiter_stall: int = 0  # iterations without 0.1-order progress; 0: never
    freeze_limiter_stall_drop: float = 1.5  # ... counted only past this drop
    first_order_iterations: int = 0  # start-up iterations at first order
    max_change: float = 0.5  # largest relative change of rho and p per update
    report_every: int = 10


@dataclass
class SteadyResult:
    iterations: int
    residual_drop: float
    history: list[float] = field(default_factory=list)


def density_residual_norm(R: np.ndarray, volume: np.ndarray) -> float:
    """RMS over cells of R_rho / V, kg/(m³ s)."""
    return float(np.sqrt(np.mean((R[:, 0] / volume) ** 2)))


@njit(cache=True)
def _pressure(r, mx, my, mz, e, gamma):
    return (gamma - 1.0) * (e - 0.5 * (mx * mx + my * my + mz * mz) / r)


@njit(cache=True, parallel=True)
def relaxed_update(U, dU, gamma, max_change):
    """U += a dU per cell with a <= 1 such that rho and p change by at most
    max_change of their values and stay positive; returns the number of cells limited."""
    limited = np.zeros(U.shape[0], np.int64)
    for c in prange(U.shape[0]):
        r0 = U[c, 0]
        p0 = _pressure(U[c, 0], U[c, 1], U[c, 2], U[c, 3], U[c, 4], gamma)
        a = 1.0
        for _ in range(30):
            r1 = U[c, 0] + a * dU[c, 0]
            p1 = -1.0
            if r1 > 0.0:
                p1 = _pressure(r1, U[c, 1] + a * dU[c, 1], U[c, 2] + a * dU[c, 2],
                               U[c, 3] + a * dU[c, 3], U[c, 4] + a * dU[c, 4], gamma)
            if p1 > 0.0 and abs(r1 - r0) <= max_change * r0 and abs(p1 - p0) <= max_change * p0:
                break
            a *= 0.5
        else:
            a = 0.0
        if a < 1.0:
            limited[c] = 1
        if a > 0.0:
            for v in range(5):
                U[c, v] += a * dU[c, v]
    return limited.sum()


class SteadySolver:
    """Drives a SpatialOperator to a steady state."""

    def __init__(self, op: SpatialOperator, settings: SteadySettings):
        if settings.scheme not in ("lusgs", "explicit"):
            raise ValueError(f"[cfd] scheme = {settings.scheme!r}; choose 'lusgs' or 'explicit'")
        self.op = op
        self.settings = settings
        self.cell_order, self.rank = streamwise_order(op.mesh.cell_centroid, _direction(op))
        m = op.mesh.n_cells
        self.R = np.zeros((m, 5))
        self.dU = np.zeros((m, 5))
        self.spatial_order = op.order
        self.clipped = False
        self.may_freeze = True
        self.norm_at_freeze = np.inf

    def implicit_update(self, U: np.ndarray, R: np.ndarray, diagonal: np.ndarray) -> bool:
        """dU from LU-SGS for residual R and diagonal D, then U += a dU; True if more than
        0.1 % of the cells had to be limited (the caller then lowers the CFL)."""
        op, s = self.op, self.settings
        m = op.mesh
        lusgs_sweeps(self.cell_order, self.rank, U, R, diagonal, m.cell_neighbours, m.cell_faces,
                     m.cell_face_sign, m.face_normal, m.face_area, op.face_lambda, op.face_vgn,
                     s.omega, op.gamma, self.dU)
        return relaxed_update(U, self.dU, op.gamma, s.max_change) > 1e-3 * U.shape[0]

    def iterate(self, U: np.ndarray, cfl: float) -> float:
        """One pseudo-time iteration in place; returns the residual norm before the update."""
        op, s = self.op, self.settings
        if s.scheme == "explicit":
            ssp_rk3_step(op, U, min(cfl, 1.0) / op.spectral, self.R)
            op.residual(U, self.R)
            return density_residual_norm(self.R, op.mesh.cell_volume)
        op.residual(U, self.R)
        norm = density_residual_norm(self.R, op.mesh.cell_volume)
        self.clipped = self.implicit_update(U, self.R, op.spectral * (1.0 / cfl + 0.5 * s.omega))
        return norm

    def solve(self, U: np.ndarray, progress=None) -> SteadyResult:
        s = self.settings
        result = SteadyResult(0, 0.0)
        cfl = s.cfl_start
        self.op.order = 1 if s.first_order_iterations > 0 else self.spatial_order
        if s.scheme == "explicit":
            self.op.residual(U, self.R)
        norm0 = None
        for it in range(s.max_iterations + 1):
            norm = self.iterate(U, cfl) if it < s.max_iterations else self._norm(U)
            norm0 = norm0 or max(norm, 1e-300)
            drop = float(np.log10(norm0 / max(norm, 1e-300)))
            result.history.append(norm)
            result.iterations, result.residual_drop = it, drop
            if progress is not None and (it % s.report_every == 0 or drop >= s.residual_drop):
                progress(f"iter {it:5d}  cfl {cfl:9.2f}  res_rho {norm:.4e}  drop {drop:5.2f}")
            if drop >= s.residual_drop or not np.isfinite(norm):
                break
            self._update_limiter_freeze(result, s, norm)
            self.op.order = 1 if it + 1 < s.first_order_iterations else self.spatial_order
            # Back off where the update had to be clipped to stay physical.
            cfl = max(s.cfl_start, 0.5 * cfl) if self.clipped else min(cfl * s.cfl_growth, s.cfl)
        return result

    def _update_limiter_freeze(self, result: SteadyResult, s: SteadySettings, norm: float) -> None:
        """Freeze the limiter once it is done (below); thaw it for good if the residual
        then grows tenfold over its value at freezing (the frozen limiter let an
        oscillation grow)."""
        op = self.op
        if op.freeze_limiter and norm > 10.0 * self.norm_at_freeze:
            op.freeze_limiter, self.may_freeze = False, False
        elif not op.freeze_limiter and self.may_freeze and self._limiter_done(result, s):
            op.freeze_limiter, self.norm_at_freeze = True, norm

    @staticmethod
    def _limiter_done(result: SteadyResult, s: SteadySettings) -> bool:
        """Freeze at `freeze_limiter_drop`, or past `freeze_limiter_stall_drop` when the
        last `freeze_limiter_stall` iterations gained less than 0.1 order (chatter)."""
        if result.residual_drop >= s.freeze_limiter_drop:
            return True
        n = s.freeze_limiter_stall
        h = result.history
        if n == 0 or len(h) <= n or result.residual_drop < s.freeze_limiter_stall_drop:
            return False
        return bool(np.log10(h[-n - 1] / max(h[-1], 1e-300)) < 0.1)

    def _norm(self, U: np.ndarray) -> float:
        self.op.residual(U, self.R)
        return density_residual_norm(self.R, self.op.mesh.cell_volume)


def _direction(op: SpatialOperator) -> np.ndarray:
    v = op.free_stream.velocity_world
    n = np.linalg.norm(v)
    return v / n if n > 0.0 else np.array([1.0, 0.0, 0.0])
