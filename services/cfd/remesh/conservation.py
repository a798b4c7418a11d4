"""Global conservation at a remesh: a bounded, local correction of the transferred totals.

The transferred averages u_i on the new cells (volumes V_i) carry totals Q_new =
sum_i V_i u_i that differ from the old Q_old = sum_j V_j^old u_j^old by the
quadrature error (the old reconstruction is discontinuous across old cells, which
the new cells straddle) and by the small difference of the two domains (curved walls
are faceted differently). Per conserved variable the defect dQ = Q_old - Q_new is
put back where there is room for it inside the local bounds [lo_i, hi_i] (the range
of the old values the cell's quadrature points were taken from):
    room_i = V_i (hi_i - u_i)  if dQ > 0,   V_i (u_i - lo_i)  if dQ < 0,
    u_i += dQ room_i / (V_i sum_k room_k).
Why this one: it restores Q_old exactly (sum_i V_i du_i = dQ), it never leaves the
local bounds (V_i |du_i| <= room_i while |dQ| <= sum room), so no new extrema and no
negative density or energy, and it acts only where the field varies, which is where
the interpolation error came from: a uniform free stream is left untouched (a
multiplicative or a volume-weighted additive correction would shift every cell,
and a multiplicative one fails for momenta whose totals are near zero).
Only if the room is too small (a nearly uniform field in a domain whose volume
changed) is the remainder spread as a constant over the domain, du = dQ_rest / sum V:
that keeps the totals exact and changes a uniform field by the relative volume change.
"""

from __future__ import annotations

import numpy as np

from .sums import ordered_sum


def correct_totals(U: np.ndarray, volume: np.ndarray, totals_target: np.ndarray,
                   lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(corrected U (M, nv), bounded (nv,) bool: True where no constant spread was needed)."""
    U = U.copy()
    bounded = np.ones(U.shape[1], bool)
    for v in range(U.shape[1]):
        defect = totals_target[v] - ordered_sum(volume * U[:, v])
        if defect == 0.0:
            continue
        gap = (hi[:, v] - U[:, v]) if defect > 0.0 else (U[:, v] - lo[:, v])
        room = volume * np.maximum(gap, 0.0)
        total_room = ordered_sum(room)
        used = min(abs(defect), total_room)
        if total_room > 0.0:
            U[:, v] += np.sign(defect) * used * room / (total_room * volume)
        rest = defect - np.sign(defect) * used
        if rest != 0.0 and abs(rest) > 1e-15 * abs(defect):
            bounded[v] = False
            U[:, v] += rest / ordered_sum(volume)
    return U, bounded
