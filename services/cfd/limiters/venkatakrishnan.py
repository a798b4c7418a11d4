"""Venkatakrishnan's smooth limiter (Venkatakrishnan 1995).

With D2 = grad phi · (x_f - x_c) and D1 = phi_max - phi_c (D2 > 0) or phi_min - phi_c
(D2 < 0):  phi_f = [(D1^2 + eps^2) D2 + 2 D2^2 D1] / [D2 (D1^2 + 2 D2^2 + D1 D2 + eps^2)],
eps^2 = (K h / L_ref)^3 scale^2 (h = cell volume^(1/3), scale the variable's free-stream
size): a smooth min(1, D1/D2) that leaves small smooth oscillations unlimited.
"""

from numba import njit

from . import LIMITERS

NAME = "venkatakrishnan"
ID = LIMITERS[NAME]


@njit(cache=True, inline="always")
def venkatakrishnan(d1, d2, eps2):
    num = (d1 * d1 + eps2) * d2 + 2.0 * d2 * d2 * d1
    den = d2 * (d1 * d1 + 2.0 * d2 * d2 + d1 * d2 + eps2)
    return num / den
