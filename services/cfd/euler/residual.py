"""The finite-volume residual R(U): sum over a cell's faces of the upwind flux times area.

  V_c dU_c/dt = -R_c,  R_c = sum_f s_cf F(W_L, W_R; n_f, v_g,f) A_f,
with s_cf = ±1 (outward from c). Second order: W_L = W_o + phi_o (grad W_o · (x_f - x_o))
and likewise W_R, with least-squares gradients of the primitive variables and a limiter
phi. Fluxes are computed once per face (face loop), then each cell gathers its four
faces (cell loop); both loops run in parallel without write races.
Also returned per face: the spectral radius lambda_f = |q| + a of the mean state,
for the local time step and the LU-SGS diagonal.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..flux.dispatch import flux_id, riemann_flux
from ..gradients.stencil import GradientStencil
from ..limiters.cell import cell_limiter, limiter_id, venkatakrishnan_eps2
from ..mesh.finite_volume import WALL, FVMesh
from ..settings import OperatorSettings
from .boundary import ghost_state, wall_pressure
from .gas import FreeStream, conservative_to_primitive


@njit(cache=True, parallel=True)
def boundary_ghosts(W, face_owner, face_normal, face_kind, face_vgn, n_interior, winf, gamma, ghost):
    """First-order ghost states of all boundary faces (for gradients and limiters)."""
    for b in prange(ghost.shape[0]):
        f = n_interior + b
        o = face_owner[f]
        g = ghost_state(face_kind[f], W[o, 0], W[o, 1], W[o, 2], W[o, 3], W[o, 4],
                        face_normal[f, 0], face_normal[f, 1], face_normal[f, 2], face_vgn[f], winf, gamma)
        for v in range(5):
            ghost[b, v] = g[v]


@njit(cache=True, inline="always")
def _reconstruct(W, grad, phi, c, xf0, xf1, xf2, xc, order):
    """Limited linear reconstruction of cell c's primitive state at a face point (5-tuple).

    Falls back to the cell value where the reconstruction would make rho or p <= 0.
    """
    if order == 1:
        return W[c, 0], W[c, 1], W[c, 2], W[c, 3], W[c, 4]
    dx = xf0 - xc[c, 0]
    dy = xf1 - xc[c, 1]
    dz = xf2 - xc[c, 2]
    r = W[c, 0] + phi[c, 0] * (grad[c, 0, 0] * dx + grad[c, 0, 1] * dy + grad[c, 0, 2] * dz)
    u = W[c, 1] + phi[c, 1] * (grad[c, 1, 0] * dx + grad[c, 1, 1] * dy + grad[c, 1, 2] * dz)
    v = W[c, 2] + phi[c, 2] * (grad[c, 2, 0] * dx + grad[c, 2, 1] * dy + grad[c, 2, 2] * dz)
    w = W[c, 3] + phi[c, 3] * (grad[c, 3, 0] * dx + grad[c, 3, 1] * dy + grad[c, 3, 2] * dz)
    p = W[c, 4] + phi[c, 4] * (grad[c, 4, 0] * dx + grad[c, 4, 1] * dy + grad[c, 4, 2] * dz)
    if r <= 0.0 or p <= 0.0:
        return W[c, 0], W[c, 1], W[c, 2], W[c, 3], W[c, 4]
    return r, u, v, w, p


@njit(cache=True, inline="always")
def _spectral_radius(l0, l1, l2, l3, l4, r0, r1, r2, r3, r4, nx, ny, nz, vgn, gamma):
    r = 0.5 * (l0 + r0)
    q = 0.5 * ((l1 + r1) * nx + (l2 + r2) * ny + (l3 + r3) * nz) - vgn
    p = 0.5 * (l4 + r4)
    return abs(q) + (gamma * p / r) ** 0.5


@njit(cache=True, parallel=True)
def face_fluxes(fid, order, W, grad, phi, ghost, xc, face_owner, face_neighbour, face_normal,
                face_area, face_centroid, face_kind, face_vgn, n_interior, winf, gamma,
                face_flux, face_lambda, first_face=0):
    """face_flux[f] = F(W_L, W_R) A_f (owner -> neighbour), face_lambda[f] = |q| + a, for
    the faces from first_face on (0: all; n_interior: the boundary faces)."""
    for i in prange(face_owner.shape[0] - first_face):
        f = first_face + i
        o = face_owner[f]
        nx, ny, nz = face_normal[f, 0], face_normal[f, 1], face_normal[f, 2]
        vgn = face_vgn[f]
        xf0, xf1, xf2 = face_centroid[f, 0], face_centroid[f, 1], face_centroid[f, 2]
        wl = _reconstruct(W, grad, phi, o, xf0, xf1, xf2, xc, order)
        if f < n_interior:
            n = face_neighbour[f]
            wr = _reconstruct(W, grad, phi, n, xf0, xf1, xf2, xc, order)
            m0, m1, m2, m3, m4 = W[n, 0], W[n, 1], W[n, 2], W[n, 3], W[n, 4]
        else:
            g = ghost_state(face_kind[f], wl[0], wl[1], wl[2], wl[3], wl[4], nx, ny, nz, vgn, winf, gamma)
            wr = g
            b = f - n_interior
            m0, m1, m2, m3, m4 = ghost[b, 0], ghost[b, 1], ghost[b, 2], ghost[b, 3], ghost[b, 4]
        a = face_area[f]
        if f >= n_interior and face_kind[f] == WALL:
            # Walls: exactly no mass through, energy flux p* v_g (symmetry planes take the
            # Riemann flux against the mirror ghost below: boundary.py says why).
            pstar = wall_pressure(wl[0], wl[1], wl[2], wl[3], wl[4], nx, ny, nz, vgn, gamma) * a
            face_flux[f, 0] = 0.0
            face_flux[f, 1] = pstar * nx
            face_flux[f, 2] = pstar * ny
            face_flux[f, 3] = pstar * nz
            face_flux[f, 4] = pstar * vgn
        else:
            fl = riemann_flux(fid, wl[0], wl[1], wl[2], wl[3], wl[4], wr[0], wr[1], wr[2], wr[3], wr[4],
                              nx, ny, nz, vgn, gamma)
            for v in range(5):
                face_flux[f, v] = fl[v] * a
        face_lambda[f] = _spectral_radius(W[o, 0], W[o, 1], W[o, 2], W[o, 3], W[o, 4],
                                          m0, m1, m2, m3, m4, nx, ny, nz, vgn, gamma)


@njit(cache=True, parallel=True)
def gather_residual(face_flux, face_lambda, face_area, cell_faces, cell_face_sign, R, spectral):
    """R_c = sum_k s_ck face_flux[f_ck];  spectral_c = sum_k lambda_f A_f."""
    for c in prange(R.shape[0]):
        s = 0.0
        for v in range(5):
            R[c, v] = 0.0
        for k in range(4):
            f = cell_faces[c, k]
            sign = cell_face_sign[c, k]
            for v in range(5):
                R[c, v] += sign * face_flux[f, v]
            s += face_lambda[f] * face_area[f]
        spectral[c] = s


class SpatialOperator:
    """R(U) on an FVMesh for a free stream and the [cfd] operator settings.

    Holds the geometry arrays the kernels need and the work arrays they fill:
    W (primitive), grad, phi (limiter), ghost (boundary), face_flux, face_lambda and,
    after each call, `spectral` (sum of lambda A per cell). How an evaluation
    reconstructs (order, frozen limiter, lagged gradients) is an argument of each
    call, so that no caller can leave the operator in another caller's mode.
    """

    def __init__(self, mesh: FVMesh, free_stream: FreeStream,
                 settings: OperatorSettings | None = None):
        settings = settings or OperatorSettings()  # None: the declared defaults
        self.settings = settings
        self.free_stream = free_stream
        self.gamma = free_stream.gamma
        self.winf = free_stream.primitive()
        self.flux_id = flux_id(settings.flux)
        self.limiter_id = limiter_id(settings.limiter)
        self.order = settings.order
        self.stencil = GradientStencil(mesh, settings.gradient_stencil)
        self._on_mesh(mesh)
        m, nf = mesh.n_cells, mesh.n_faces
        nb = nf - mesh.n_interior
        self.face_vgn = np.zeros(nf)  # normal grid speed per face, m/s (walls move with their body)
        self.W = np.zeros((m, 5))
        self.grad = np.zeros((m, 5, 3))
        self.phi = np.ones((m, 5))
        self.lo = np.zeros((m, 5))
        self.hi = np.zeros((m, 5))
        self.ghost = np.zeros((nb, 5))
        self.face_flux = np.zeros((nf, 5))
        self.face_lambda = np.zeros(nf)
        self.spectral = np.zeros(m)
        speed = max(free_stream.speed, free_stream.sound_speed)
        self.scale2 = np.array([free_stream.density, speed, speed, speed, free_stream.pressure]) ** 2

    def _on_mesh(self, mesh: FVMesh) -> None:
        self.mesh = mesh
        s = self.settings
        self.eps2_cell = venkatakrishnan_eps2(mesh.cell_volume, s.venkat_k, s.limiter_length)

    def move_to(self, mesh: FVMesh, face_vgn: np.ndarray) -> None:
        """Put the operator on `mesh` (same cells and faces, moved nodes) with the normal
        grid speed of each face (m/s): the geometry-derived arrays (least-squares
        weights, Venkatakrishnan eps² per cell) are recomputed."""
        self._on_mesh(mesh)
        self.stencil.update_geometry(mesh)
        self.face_vgn[:] = face_vgn

    def set_face_velocity(self, face_velocity_world: np.ndarray) -> None:
        """Grid velocity per face (F, 3), m/s world; walls move with their body."""
        self.face_vgn[:] = np.einsum("fx,fx->f", face_velocity_world, self.mesh.face_normal)

    def residual(self, U: np.ndarray, R: np.ndarray, *, order: int | None = None,
                 freeze_limiter: bool = False, lagged_gradients: bool = False) -> None:
        """Fill R (M, 5) with R(U); also W, face_flux, face_lambda and spectral.

        order: 1 or 2 for this evaluation (None: the configured order; the steady
        solve's start-up runs at 1). freeze_limiter: new gradients, the limiter phi of
        the last evaluation that computed it (time/steady.py, once the limiter is done).
        lagged_gradients: grad and phi of the last evaluation (time/dual.py's
        gradient_every); the fixed point R(U) = 0 is the same."""
        m = self.mesh
        order = self.order if order is None else order
        self._primitives_and_ghosts(U)
        if order == 2 and not lagged_gradients:
            if freeze_limiter:
                self.stencil.gradients(self.W, self.ghost, self.grad)
            else:
                self.stencil.gradients(self.W, self.ghost, self.grad, self.lo, self.hi)
                cell_limiter(self.limiter_id, self.W, self.lo, self.hi, self.grad, m.cell_faces,
                             m.cell_centroid, m.face_centroid, self.eps2_cell, self.scale2, self.phi)
        self._face_fluxes(order, 0)
        gather_residual(self.face_flux, self.face_lambda, m.face_area, m.cell_faces,
                        m.cell_face_sign, R, self.spectral)

    def boundary_fluxes(self, U: np.ndarray) -> None:
        """W of U, and face_flux on the boundary faces only, with the gradients and limiter
        of the last evaluation: what the loads and the surface pressure read, the same
        bits as a residual evaluation with lagged gradients would give them, at a few
        percent of its cost (time/dual.py, after a step's last update). The interior
        faces keep the fluxes of that last evaluation; R and spectral are not made."""
        self._primitives_and_ghosts(U)
        self._face_fluxes(self.order, self.mesh.n_interior)

    def _primitives_and_ghosts(self, U: np.ndarray) -> None:
        m = self.mesh
        conservative_to_primitive(U, self.gamma, self.W)
        boundary_ghosts(self.W, m.face_owner, m.face_normal, m.face_kind, self.face_vgn,
                        m.n_interior, self.winf, self.gamma, self.ghost)

    def _face_fluxes(self, order: int, first_face: int) -> None:
        m = self.mesh
        face_fluxes(self.flux_id, order, self.W, self.grad, self.phi, self.ghost,
                    m.cell_centroid, m.face_owner, m.face_neighbour, m.face_normal, m.face_area,
                    m.face_centroid, m.face_kind, self.face_vgn, m.n_interior, self.winf,
                    self.gamma, self.face_flux, self.face_lambda, first_face)
