"""HLLC approximate Riemann solver (Toro, Spruce & Speares 1994), moving-face form.

Left/right primitive states (rho, u, v, w, p), unit normal n (left -> right), normal
grid speed v_g. With q = u·n - v_g, wave speeds (Einfeldt, from Roe averages)
  S_L = min(q_L - a_L, q~ - a~),  S_R = max(q_R + a_R, q~ + a~),
  S* = (p_R - p_L + rho_L q_L (S_L - q_L) - rho_R q_R (S_R - q_R))
       / (rho_L (S_L - q_L) - rho_R (S_R - q_R)),
star states U*_K = rho_K (S_K - q_K)/(S_K - S*) (1, u_K + (S* - q_K) n,
E_K/rho_K + (S* - q_K)(S* + v_g + p_K / (rho_K (S_K - q_K)))), and the flux is
F_L, F_L + S_L (U*_L - U_L), F_R + S_R (U*_R - U_R) or F_R by the sign of S_L, S*, S_R.
Mirror states (a slip wall) give S* = 0 exactly: no mass through the wall.
"""

from numba import njit

from . import FLUXES

NAME = "hllc"
ID = FLUXES[NAME]


@njit(cache=True, inline="always")
def _side(r, u, v, w, p, q, e, s, sm, nx, ny, nz, vgn):
    """F_K + S_K (U*_K - U_K) for one side K."""
    factor = r * (s - q) / (s - sm)
    d = sm - q
    star_e = factor * (e / r + d * (sm + vgn + p / (r * (s - q))))
    f0 = r * q + s * (factor - r)
    f1 = r * u * q + p * nx + s * (factor * (u + d * nx) - r * u)
    f2 = r * v * q + p * ny + s * (factor * (v + d * ny) - r * v)
    f3 = r * w * q + p * nz + s * (factor * (w + d * nz) - r * w)
    f4 = e * q + p * (q + vgn) + s * (star_e - e)
    return f0, f1, f2, f3, f4


@njit(cache=True)
def hllc(rl, ul, vl, wl, pl, rr, ur, vr, wr, pr, nx, ny, nz, vgn, gamma):
    """HLLC flux per unit area through the face, (5,) tuple."""
    ql = ul * nx + vl * ny + wl * nz - vgn
    qr = ur * nx + vr * ny + wr * nz - vgn
    al = (gamma * pl / rl) ** 0.5
    ar = (gamma * pr / rr) ** 0.5
    el = pl / (gamma - 1.0) + 0.5 * rl * (ul * ul + vl * vl + wl * wl)
    er = pr / (gamma - 1.0) + 0.5 * rr * (ur * ur + vr * vr + wr * wr)
    # Roe averages for the Einfeldt wave-speed estimates.
    sl_, sr_ = rl**0.5, rr**0.5
    inv = 1.0 / (sl_ + sr_)
    ut = (sl_ * ul + sr_ * ur) * inv
    vt = (sl_ * vl + sr_ * vr) * inv
    wt = (sl_ * wl + sr_ * wr) * inv
    ht = (sl_ * (el + pl) / rl + sr_ * (er + pr) / rr) * inv
    at = ((gamma - 1.0) * max(ht - 0.5 * (ut * ut + vt * vt + wt * wt), 1e-300)) ** 0.5
    qt = ut * nx + vt * ny + wt * nz - vgn
    s_l = min(ql - al, qt - at)
    s_r = max(qr + ar, qt + at)
    sm = (pr - pl + rl * ql * (s_l - ql) - rr * qr * (s_r - qr)) / (rl * (s_l - ql) - rr * (s_r - qr))
    if s_l >= 0.0:
        return (rl * ql, rl * ul * ql + pl * nx, rl * vl * ql + pl * ny, rl * wl * ql + pl * nz,
                el * ql + pl * (ql + vgn))
    if s_r <= 0.0:
        return (rr * qr, rr * ur * qr + pr * nx, rr * vr * qr + pr * ny, rr * wr * qr + pr * nz,
                er * qr + pr * (qr + vgn))
    if sm >= 0.0:
        return _side(rl, ul, vl, wl, pl, ql, el, s_l, sm, nx, ny, nz, vgn)
    return _side(rr, ur, vr, wr, pr, qr, er, s_r, sm, nx, ny, nz, vgn)
