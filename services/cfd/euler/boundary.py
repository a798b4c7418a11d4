"""Boundary conditions as ghost states on the far side of each boundary face.

The flux through a boundary face is the Riemann flux between the (reconstructed)
interior state and the ghost state, so every boundary speaks the same upwind language.
Normals point out of the fluid; v_g is the face's normal grid speed.

- wall (slip, moving): the mirror state relative to the wall, u_g = u - 2 (u·n - v_g) n,
  same rho and p. The Riemann problem is then symmetric, its contact speed is the
  wall's: no mass crosses, the momentum flux is p* n, the energy flux p* v_g. p* is
  the exact solution of that problem (`wall_pressure`), not an approximate Riemann
  solver's estimate: HLLC's linearised p* = p - rho a |q| goes negative in the strong
  expansion round a flat base, where the exact rarefaction value stays positive.
- symmetry: the same mirror with v_g = 0, but the flux is the configured Riemann
  solver's (HLLC, Roe) against that ghost, not the exact p*: it is then the flux the
  full domain has on the interior face between a cell and its mirror image, so that a
  reduced domain solves the full domain's first-order scheme, not another one. With the
  exact p* on y = 0 the quarter domain's t = 0 flow on medium stalled at first order
  (1.1-1.6 orders, then diverged) where the half domain's converges; with the mirror's
  Riemann flux it stops on its loads at 200 iterations (docs/numerics.md, "The quarter
  domain"). The plane lies in a base wake only where the full domain's interior faces
  would, and those take the Riemann flux there too.
- farfield: characteristic (Riemann-invariant) state. Supersonic inflow takes the free
  stream, supersonic outflow the interior; subsonic uses R+ = q_i + 2 a_i/(gamma-1)
  from inside, R- = q_inf - 2 a_inf/(gamma-1) from outside, q_b = (R+ + R-)/2,
  a_b = (gamma-1)(R+ - R-)/4, with entropy and tangential velocity from the upwind side.
"""

from numba import njit

from ..mesh.finite_volume import FARFIELD, SYMMETRY, WALL

BOUNDARY_KINDS = {"wall": WALL, "farfield": FARFIELD, "symmetry": SYMMETRY}


@njit(cache=True, inline="always")
def _farfield(r, u, v, w, p, nx, ny, nz, vgn, winf, gamma):
    ai = (gamma * p / r) ** 0.5
    qi = u * nx + v * ny + w * nz - vgn
    if qi >= ai:
        return r, u, v, w, p
    ri, ui, vi, wi, pinf = winf[0], winf[1], winf[2], winf[3], winf[4]
    if qi <= -ai:
        return ri, ui, vi, wi, pinf
    ainf = (gamma * pinf / ri) ** 0.5
    qinf = ui * nx + vi * ny + wi * nz - vgn
    rplus = qi + 2.0 * ai / (gamma - 1.0)
    rminus = qinf - 2.0 * ainf / (gamma - 1.0)
    qb = 0.5 * (rplus + rminus)
    ab = 0.25 * (gamma - 1.0) * (rplus - rminus)
    if qb > 0.0:
        s, ur, vr, wr = p / r**gamma, u, v, w
    else:
        s, ur, vr, wr = pinf / ri**gamma, ui, vi, wi
    rb = (ab * ab / (gamma * s)) ** (1.0 / (gamma - 1.0))
    pb = rb * ab * ab / gamma
    dq = qb + vgn - (ur * nx + vr * ny + wr * nz)
    return rb, ur + dq * nx, vr + dq * ny, wr + dq * nz, pb


@njit(cache=True, inline="always")
def wall_pressure(r, u, v, w, p, nx, ny, nz, vgn, gamma):
    """Exact p* of the Riemann problem between a state and its mirror in a wall moving
    at normal speed vgn: the state meets the wall at q = u·n - vgn (n out of the fluid).

    q >= 0 (into the wall): a reflected shock, (p* - p)^2 A = q^2 (p* + B) with
    A = 2/((gamma+1) rho), B = (gamma-1) p/(gamma+1), solved in closed form.
    q < 0 (away from it): a rarefaction, p* = p (1 + (gamma-1) q / (2a))^(2 gamma/(gamma-1)),
    zero (vacuum) once -q reaches 2a/(gamma-1) (Toro 2009, sections 4.2-4.3).
    """
    q = u * nx + v * ny + w * nz - vgn
    if q >= 0.0:
        a_coef = 2.0 / ((gamma + 1.0) * r)
        b_coef = (gamma - 1.0) / (gamma + 1.0) * p
        q2 = q * q
        return p + (q2 + (q2 * q2 + 4.0 * a_coef * q2 * (p + b_coef)) ** 0.5) / (2.0 * a_coef)
    a = (gamma * p / r) ** 0.5
    base = 1.0 + 0.5 * (gamma - 1.0) * q / a
    if base <= 0.0:
        return 0.0
    return p * base ** (2.0 * gamma / (gamma - 1.0))


@njit(cache=True, inline="always")
def ghost_state(kind, r, u, v, w, p, nx, ny, nz, vgn, winf, gamma):
    """Ghost primitive state (rho, u, v, w, p) across a boundary face of `kind`."""
    if kind == FARFIELD:
        return _farfield(r, u, v, w, p, nx, ny, nz, vgn, winf, gamma)
    if kind == SYMMETRY:
        vgn = 0.0
    q2 = 2.0 * (u * nx + v * ny + w * nz - vgn)
    return r, u - q2 * nx, v - q2 * ny, w - q2 * nz, p
