"""Barth–Jespersen limiter (Barth & Jespersen 1989): phi_f = min(1, D1/D2).

D2 = grad phi · (x_f - x_c); D1 = phi_max - phi_c where D2 > 0, phi_min - phi_c where
D2 < 0: the reconstruction never leaves the range of the neighbours (strictly
monotone, but non-smooth, which can stall steady convergence).
"""

from numba import njit

from . import LIMITERS

NAME = "barth_jespersen"
ID = LIMITERS[NAME]


@njit(cache=True, inline="always")
def barth_jespersen(d1, d2, eps2):
    return min(1.0, d1 / d2)
