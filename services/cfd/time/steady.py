"""Steady solves: local time stepping, implicit LU-SGS (default) or explicit SSP-RK3.

Each iteration: R = R(U); local dt_i = CFL V_i / S_i with S_i = sum_f lambda_f A_f;
LU-SGS with D_i = S_i (1/CFL + omega/2) gives dU; U += dU. CFL ramps geometrically
from cfl_start to cfl. Convergence is measured on the RMS of the density residual
R_rho / V (kg/(m³ s)); `residual_drop` is log10 of its first over its current value.
Once the drop passes `freeze_limiter_drop` the limiter values are frozen, so that
limiter chatter does not stall convergence at shocks.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..residual import SpatialOperator
from .explicit import ssp_rk3_step
from .lusgs import lusgs_sweeps, streamwise_order


@dataclass
class SteadySettings:
    scheme: str = "lusgs"  # or "explicit"
    cfl: float = 100.0
    cfl_start: float = 2.0
    cfl_growth: float = 1.2
    max_iterations: int = 500
    residual_drop: float = 6.0  # orders of magnitude
    omega: float = 1.0
    freeze_limiter_drop: float = 3.0
    report_every: int = 10


@dataclass
class SteadyResult:
    iterations: int
    residual_drop: float
    history: list[float] = field(default_factory=list)


def density_residual_norm(R: np.ndarray, volume: np.ndarray) -> float:
    """RMS over cells of R_rho / V, kg/(m³ s)."""
    return float(np.sqrt(np.mean((R[:, 0] / volume) ** 2)))


def _keep_positive(U: np.ndarray, dU: np.ndarray, gamma: float) -> bool:
    """U += dU, halving dU in cells where rho or p would go non-positive. True if clipped."""
    clipped = False
    for _ in range(10):
        new = U + dU
        kinetic = 0.5 * np.sum(new[:, 1:4] ** 2, axis=1) / np.maximum(new[:, 0], 1e-300)
        bad = (new[:, 0] <= 0.0) | ((gamma - 1.0) * (new[:, 4] - kinetic) <= 0.0)
        if not np.any(bad):
            U[:] = new
            return clipped
        clipped = True
        dU[bad] *= 0.5
    dU[bad] = 0.0
    U += dU
    return True


class SteadySolver:
    """Drives a SpatialOperator to a steady state."""

    def __init__(self, op: SpatialOperator, settings: SteadySettings):
        if settings.scheme not in ("lusgs", "explicit"):
            raise ValueError(f"[cfd] scheme = {settings.scheme!r}; choose 'lusgs' or 'explicit'")
        self.op = op
        self.settings = settings
        self.order, self.rank = streamwise_order(op.mesh.cell_centroid, _direction(op))
        m = op.mesh.n_cells
        self.R = np.zeros((m, 5))
        self.dU = np.zeros((m, 5))

    def implicit_update(self, U: np.ndarray, R: np.ndarray, diagonal: np.ndarray) -> bool:
        """dU from LU-SGS for residual R and diagonal D, then U += dU; True if dU was clipped."""
        op, s = self.op, self.settings
        m = op.mesh
        lusgs_sweeps(self.order, self.rank, U, R, diagonal, m.cell_neighbours, m.cell_faces,
                     m.cell_face_sign, m.face_normal, m.face_area, op.face_lambda, op.face_vgn,
                     s.omega, op.gamma, self.dU)
        return _keep_positive(U, self.dU, op.gamma)

    def iterate(self, U: np.ndarray, cfl: float) -> float:
        """One pseudo-time iteration in place; returns the residual norm before the update."""
        op, s = self.op, self.settings
        if s.scheme == "explicit":
            ssp_rk3_step(op, U, min(cfl, 1.0) / op.spectral, self.R)
            op.residual(U, self.R)
            return density_residual_norm(self.R, op.mesh.cell_volume)
        op.residual(U, self.R)
        norm = density_residual_norm(self.R, op.mesh.cell_volume)
        self.implicit_update(U, self.R, op.spectral * (1.0 / cfl + 0.5 * s.omega))
        return norm

    def solve(self, U: np.ndarray, progress=None) -> SteadyResult:
        s = self.settings
        result = SteadyResult(0, 0.0)
        cfl = s.cfl_start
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
            self.op.freeze_limiter = drop >= s.freeze_limiter_drop
            cfl = min(cfl * s.cfl_growth, s.cfl)
        return result

    def _norm(self, U: np.ndarray) -> float:
        self.op.residual(U, self.R)
        return density_residual_norm(self.R, self.op.mesh.cell_volume)


def _direction(op: SpatialOperator) -> np.ndarray:
    v = op.free_stream.velocity_world
    n = np.linalg.norm(v)
    return v / n if n > 0.0 else np.array([1.0, 0.0, 0.0])
