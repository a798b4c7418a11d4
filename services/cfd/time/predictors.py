"""Where the sub-iterations of a dual-time step start, by name (`[cfd] dual_predictor`).

  previous     U^n
  extrapolate  the conserved amounts V U continued linearly in time from t^{n-1}, t^n
The end point is the same (the sub-iterations solve R* = 0); only the start differs.
Measured on the standard case (draft, second order, 30 steps of a 300 m/s² separation,
booster side force against 40 sub-iterations): with 10 sub-iterations the extrapolation
cuts the largest error from 63 N to 49 N, but with 5 or fewer it amplifies the
unconverged part (1100 N); hence U^n by default.
"""

from __future__ import annotations

import numpy as np


def keep_previous(U, Un, Unm1, ale, gamma: float) -> None:
    """U = U^n: U already holds it."""


def extrapolate(U, Un, Unm1, ale, gamma: float) -> None:
    """U = (2 V^n U^n - V^{n-1} U^{n-1}) / V^{n+1}; cells where that would make rho or p
    non-positive keep U^n."""
    v_old, v_new = ale.volume_old[:, None], ale.volume_new[:, None]
    v_older = ale.volume_older[:, None] if ale.volume_older is not None else v_old
    guess = (2.0 * v_old * Un - v_older * Unm1) / v_new
    rho = guess[:, 0]
    kinetic = 0.5 * np.einsum("cx,cx->c", guess[:, 1:4], guess[:, 1:4]) / np.where(rho > 0.0, rho, 1.0)
    p = (gamma - 1.0) * (guess[:, 4] - kinetic)
    ok = (rho > 0.0) & (p > 0.0)
    U[ok] = guess[ok]


PREDICTORS = {"previous": keep_previous, "extrapolate": extrapolate}
