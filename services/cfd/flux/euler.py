"""The exact Euler flux through a (possibly moving) face, in conservative variables.

F_n(U) = F(U)·n - v_g U with q = u·n - v_g (v_g the face's normal grid speed):
F_n = (rho q, rho u q + p n, E q + p (q + v_g)). Used by the matrix-free LU-SGS.
"""

from numba import njit


@njit(cache=True, inline="always")
def normal_flux(r, mx, my, mz, e, nx, ny, nz, vgn, gamma):
    u = mx / r
    v = my / r
    w = mz / r
    p = (gamma - 1.0) * (e - 0.5 * r * (u * u + v * v + w * w))
    q = u * nx + v * ny + w * nz - vgn
    return (r * q, mx * q + p * nx, my * q + p * ny, mz * q + p * nz, e * q + p * (q + vgn))
