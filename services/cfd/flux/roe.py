"""Roe's approximate Riemann solver with Harten's entropy fix, moving-face form.

F = (F_L + F_R)/2 - (1/2) sum_k |lambda_k| alpha_k r_k on Roe averages, q = u·n - v_g.
Eigenvalues q~ - a~, q~ (x3), q~ + a~; Harten's fix replaces |lambda| by
(lambda^2 + delta^2) / (2 delta) where |lambda| < delta = ENTROPY_FIX × (|q~| + a~),
which keeps expansion shocks out of sonic rarefactions.
"""

from numba import njit

from . import FLUXES

NAME = "roe"
ID = FLUXES[NAME]
ENTROPY_FIX = 0.1


@njit(cache=True, inline="always")
def _harten(lam, delta):
    a = abs(lam)
    if a < delta:
        return 0.5 * (lam * lam + delta * delta) / delta
    return a


@njit(cache=True)
def roe(rl, ul, vl, wl, pl, rr, ur, vr, wr, pr, nx, ny, nz, vgn, gamma):
    """Roe flux per unit area through the face, (5,) tuple."""
    ql = ul * nx + vl * ny + wl * nz - vgn
    qr = ur * nx + vr * ny + wr * nz - vgn
    el = pl / (gamma - 1.0) + 0.5 * rl * (ul * ul + vl * vl + wl * wl)
    er = pr / (gamma - 1.0) + 0.5 * rr * (ur * ur + vr * vr + wr * wr)
    hl = (el + pl) / rl
    hr = (er + pr) / rr
    sl_, sr_ = rl**0.5, rr**0.5
    inv = 1.0 / (sl_ + sr_)
    rt = sl_ * sr_
    ut = (sl_ * ul + sr_ * ur) * inv
    vt = (sl_ * vl + sr_ * vr) * inv
    wt = (sl_ * wl + sr_ * wr) * inv
    ht = (sl_ * hl + sr_ * hr) * inv
    k2 = ut * ut + vt * vt + wt * wt
    at = ((gamma - 1.0) * max(ht - 0.5 * k2, 1e-300)) ** 0.5
    qt = ut * nx + vt * ny + wt * nz - vgn
    unt = qt + vgn  # absolute normal velocity of the Roe state
    dp = pr - pl
    dr = rr - rl
    dq = qr - ql
    du, dv, dw = ur - ul, vr - vl, wr - wl
    delta = ENTROPY_FIX * (abs(qt) + at)
    l1 = _harten(qt - at, delta)
    l2 = _harten(qt, delta)
    l5 = _harten(qt + at, delta)
    a1 = (dp - rt * at * dq) / (2.0 * at * at)
    a5 = (dp + rt * at * dq) / (2.0 * at * at)
    a2 = dr - dp / (at * at)
    # Shear wave strengths: the tangential velocity jump.
    dut = du - dq * nx
    dvt = dv - dq * ny
    dwt = dw - dq * nz
    d0 = l1 * a1 + l2 * a2 + l5 * a5
    d1 = l1 * a1 * (ut - at * nx) + l2 * (a2 * ut + rt * dut) + l5 * a5 * (ut + at * nx)
    d2 = l1 * a1 * (vt - at * ny) + l2 * (a2 * vt + rt * dvt) + l5 * a5 * (vt + at * ny)
    d3 = l1 * a1 * (wt - at * nz) + l2 * (a2 * wt + rt * dwt) + l5 * a5 * (wt + at * nz)
    d4 = (l1 * a1 * (ht - at * unt) + l2 * (a2 * 0.5 * k2 + rt * (ut * dut + vt * dvt + wt * dwt))
          + l5 * a5 * (ht + at * unt))
    f0 = 0.5 * (rl * ql + rr * qr - d0)
    f1 = 0.5 * (rl * ul * ql + pl * nx + rr * ur * qr + pr * nx - d1)
    f2 = 0.5 * (rl * vl * ql + pl * ny + rr * vr * qr + pr * ny - d2)
    f3 = 0.5 * (rl * wl * ql + pl * nz + rr * wr * qr + pr * nz - d3)
    f4 = 0.5 * (el * ql + pl * (ql + vgn) + er * qr + pr * (qr + vgn) - d4)
    return f0, f1, f2, f3, f4
