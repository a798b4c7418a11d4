"""The first-order flux Jacobian: 5x5 blocks per face, in conservative variables.

For the first-order residual R1_c = sum_f s_cf F(U_o, U_n; n_f, v_g,f) A_f (cell values
on both sides, residual.py with order = 1) each face gives two blocks
  J_L,f = A_f dF/dU_o,   J_R,f = A_f dF/dU_n,
so that dR1_o/dU_o += J_L, dR1_o/dU_n = J_R, dR1_n/dU_n -= J_R, dR1_n/dU_o = -J_L.
A boundary face's flux depends on its owner only, through the ghost state (far field,
symmetry) or the exact wall pressure (walls): J_L is the derivative of that whole
boundary flux, so the boundary conditions are linearised with the flux, and J_R is 0.

The derivatives are one-sided finite differences of the configured Riemann flux
(hllc, roe) itself, column by column: the Jacobian of exactly the flux the residual
uses (HLLC's analytic one is long; an approximate Roe one with a frozen |A| is not
HLLC's), to about 1e-7 relative, which is what an implicit operator needs. Each step
is FD_STEP times the cell's own size of that variable (rho; rho (|u| + a) for the
momenta; E), and goes the way that raises the pressure (momenta against their sign),
so that a perturbed state stays physical even in a near-vacuum base wake, where a
free-stream-sized step would make p < 0. Eleven flux evaluations per face; the face
loop runs in parallel, allocation-free.
"""

from __future__ import annotations

from numba import njit, prange

from ..flux.dispatch import riemann_flux
from ..mesh.finite_volume import WALL
from .boundary import ghost_state, wall_pressure

FD_STEP = 1e-7  # relative step: above sqrt(eps) = 1.5e-8, so that flux round-off stays below it


@njit(cache=True, inline="always")
def _primitive(r, mx, my, mz, e, gamma):
    u, v, w = mx / r, my / r, mz / r
    return r, u, v, w, (gamma - 1.0) * (e - 0.5 * r * (u * u + v * v + w * w))


@njit(cache=True, inline="always")
def first_order_face_flux(fid, kind, interior, wl, wr, nx, ny, nz, vgn, winf, gamma):
    """Flux per unit area through one face at first order, as residual.face_fluxes has it:
    interior faces the Riemann flux between the cell values, boundary faces that of
    the owner against its ghost (far field, symmetry) or the exact wall pressure (walls)."""
    if interior:
        return riemann_flux(fid, wl[0], wl[1], wl[2], wl[3], wl[4], wr[0], wr[1], wr[2], wr[3], wr[4],
                            nx, ny, nz, vgn, gamma)
    if kind == WALL:
        ps = wall_pressure(wl[0], wl[1], wl[2], wl[3], wl[4], nx, ny, nz, vgn, gamma)
        return 0.0, ps * nx, ps * ny, ps * nz, ps * vgn
    g = ghost_state(kind, wl[0], wl[1], wl[2], wl[3], wl[4], nx, ny, nz, vgn, winf, gamma)
    return riemann_flux(fid, wl[0], wl[1], wl[2], wl[3], wl[4], g[0], g[1], g[2], g[3], g[4],
                        nx, ny, nz, vgn, gamma)


@njit(cache=True, inline="always")
def _perturbed(U, c, k, h, gamma):
    """Primitive state of cell c with conservative variable k raised by h."""
    return _primitive(U[c, 0] + (h if k == 0 else 0.0), U[c, 1] + (h if k == 1 else 0.0),
                      U[c, 2] + (h if k == 2 else 0.0), U[c, 3] + (h if k == 3 else 0.0),
                      U[c, 4] + (h if k == 4 else 0.0), gamma)


@njit(cache=True, inline="always")
def _step(U, c, k, gamma):
    """The finite-difference step of conservative variable k of cell c (module doc)."""
    r = U[c, 0]
    if k == 0:
        return FD_STEP * r
    if k == 4:
        return FD_STEP * U[c, 4]
    u2 = (U[c, 1] ** 2 + U[c, 2] ** 2 + U[c, 3] ** 2) / (r * r)
    p = (gamma - 1.0) * (U[c, 4] - 0.5 * r * u2)
    size = FD_STEP * r * (u2**0.5 + (gamma * max(p, 0.0) / r) ** 0.5)
    return -size if U[c, k] > 0.0 else size


@njit(cache=True, parallel=True)
def face_jacobians(fid, U, face_owner, face_neighbour, face_normal, face_area, face_kind, face_vgn,
                   n_interior, winf, gamma, jac):
    """jac[f, 0] = A_f dF/dU_owner, jac[f, 1] = A_f dF/dU_neighbour (0 on boundary faces),
    (F, 2, 5, 5) with jac[f, side, row, column]."""
    for f in prange(face_owner.shape[0]):
        o = face_owner[f]
        interior = f < n_interior
        n = face_neighbour[f] if interior else o
        nx, ny, nz = face_normal[f, 0], face_normal[f, 1], face_normal[f, 2]
        vgn, a = face_vgn[f], face_area[f]
        kind = face_kind[f]
        wo = _primitive(U[o, 0], U[o, 1], U[o, 2], U[o, 3], U[o, 4], gamma)
        wn = _primitive(U[n, 0], U[n, 1], U[n, 2], U[n, 3], U[n, 4], gamma)
        f0 = first_order_face_flux(fid, kind, interior, wo, wn, nx, ny, nz, vgn, winf, gamma)
        for k in range(5):
            h = _step(U, o, k, gamma)
            fo = first_order_face_flux(fid, kind, interior, _perturbed(U, o, k, h, gamma), wn,
                                       nx, ny, nz, vgn, winf, gamma)
            for v in range(5):
                jac[f, 0, v, k] = (fo[v] - f0[v]) * (a / h)
            if interior:
                h = _step(U, n, k, gamma)
                fn = first_order_face_flux(fid, kind, interior, wo, _perturbed(U, n, k, h, gamma),
                                           nx, ny, nz, vgn, winf, gamma)
                for v in range(5):
                    jac[f, 1, v, k] = (fn[v] - f0[v]) * (a / h)
            else:
                for v in range(5):
                    jac[f, 1, v, k] = 0.0

