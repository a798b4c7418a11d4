"""A diverging colour map for signed values (Cp): blue below 0, white at 0, red above.

Piecewise linear in RGB between Moreland's "cool to warm" end colours (the map
ParaView uses by default), through white, over [-top, +top]; values beyond are
clipped. numpy only, so that the export needs no plotting library.
"""

from __future__ import annotations

import numpy as np

COOL = np.array([0.230, 0.299, 0.754])
WHITE = np.array([1.0, 1.0, 1.0])
WARM = np.array([0.706, 0.016, 0.150])


def diverging(values: np.ndarray, top: float) -> np.ndarray:
    """RGB (n, 3) in [0, 1] of `values` on [-top, +top] (top <= 0: everything white)."""
    values = np.nan_to_num(np.asarray(values, float))
    u = np.clip(values / top, -1.0, 1.0) if top > 0.0 else np.zeros_like(values)
    below = u < 0.0
    weight = np.abs(u)[:, None]
    end = np.where(below[:, None], COOL, WARM)
    return (1.0 - weight) * WHITE + weight * end
