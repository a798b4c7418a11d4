"""Explicit SSP-RK3 (Shu & Osher 1988) with a local or global time step.

  U1 = U0 - tau R(U0);  U2 = 3/4 U0 + 1/4 (U1 - tau R(U1));  U3 = 1/3 U0 + 2/3 (U2 - tau R(U2)),
tau = dt / V per cell. Time-accurate with one global dt = CFL min_c V_c / sum_f lambda_f A_f;
as a steady smoother with the local dt_c = CFL V_c / sum_f lambda_f A_f.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..euler.residual import SpatialOperator

Residual = Callable[[np.ndarray, np.ndarray], None]  # residual(U, R) fills R with R(U)


def ssp_rk3_step(residual: Residual, U: np.ndarray, tau: np.ndarray | float, R: np.ndarray) -> None:
    """Advance U in place by one SSP-RK3 step with tau = dt/V (per cell or scalar)."""
    tau = np.asarray(tau)[..., None] if np.ndim(tau) else tau
    U0 = U.copy()
    residual(U, R)
    U -= tau * R
    residual(U, R)
    U[:] = 0.75 * U0 + 0.25 * (U - tau * R)
    residual(U, R)
    U[:] = U0 / 3.0 + 2.0 / 3.0 * (U - tau * R)


def stable_time_step(op: SpatialOperator, U: np.ndarray, cfl: float, R: np.ndarray) -> float:
    """Global dt = CFL min_c V_c / sum_f lambda_f A_f, s (evaluates R once for lambda)."""
    op.residual(U, R)
    return float(cfl * np.min(op.mesh.cell_volume / op.spectral))


def advance_explicit(op: SpatialOperator, U: np.ndarray, t_end: float, cfl: float = 0.5) -> int:
    """Time-accurate march of U (in place) from t = 0 to t_end; returns the step count."""
    R = np.zeros_like(U)
    t, steps = 0.0, 0
    while t < t_end * (1.0 - 1e-12):
        dt = min(stable_time_step(op, U, cfl, R), t_end - t)
        ssp_rk3_step(op.residual, U, dt / op.mesh.cell_volume, R)
        t += dt
        steps += 1
    return steps
