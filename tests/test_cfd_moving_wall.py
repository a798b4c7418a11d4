"""The slip wall with a wall velocity: Galilean invariance of the wall flux.

Reference: in the wall's frame a moving slip wall is a fixed one. For a gas state W
at a wall moving with normal speed v_g, the wall pressure must equal the fixed-wall
pressure of the same gas seen from the wall (velocity u - v_g n), the mass flux must
vanish and the energy flux must be the wall's work p* v_g A. For a gas at rest against
a wall receding at v_g (an expansion) p* < p, for an approaching wall p* > p; HLLC's
mirror problem gives p* = p + rho c |q| (acoustic) to first order in q = u·n - v_g.
"""

import numpy as np

from jettison.services.cfd.euler.gas import FreeStream, primitive_to_conservative
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.boxmesh import box_mesh
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.raw import Patch
from jettison.services.cfd.settings import OperatorSettings

SIDES = ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")


def _wall_fluxes(velocity, wall_velocity):
    """Wall pressure, mass and energy flux on all faces for a uniform gas, first order."""
    mesh = build_fv_mesh(box_mesh((3, 3, 3), patches={s: Patch(s, "wall", "box") for s in SIDES}))
    fs = FreeStream(1.2, np.zeros(3), 1.0e5, 1.4, 287.0)
    op = SpatialOperator(mesh, fs, OperatorSettings(order=1))
    op.set_face_velocity(np.tile(wall_velocity, (mesh.n_faces, 1)))
    W = np.tile([1.2, *velocity, 1.0e5], (mesh.n_cells, 1))
    U = np.zeros_like(W)
    primitive_to_conservative(W, fs.gamma, U)
    op.residual(U, np.zeros_like(U))
    walls = np.nonzero(mesh.face_kind == 0)[0]
    flux, n, area = op.face_flux[walls], mesh.face_normal[walls], mesh.face_area[walls]
    pressure = np.einsum("fx,fx->f", flux[:, 1:4], n) / area
    return mesh, walls, pressure, flux, op.face_vgn[walls]


def test_moving_wall_equals_fixed_wall_in_its_frame():
    v_wall = np.array([30.0, -20.0, 10.0])
    u_gas = np.array([50.0, 5.0, -15.0])
    _, _, p_moving, flux, vgn = _wall_fluxes(u_gas, v_wall)
    _, _, p_fixed, _, _ = _wall_fluxes(u_gas - v_wall, np.zeros(3))
    assert np.allclose(p_moving, p_fixed, rtol=1e-12)
    assert np.all(flux[:, 0] == 0.0)
    area = np.linalg.norm(flux[:, 1:4], axis=1) / np.abs(p_moving)
    assert np.allclose(flux[:, 4], p_moving * vgn * area, rtol=1e-12)


def test_wall_pressure_follows_the_relative_normal_speed():
    """Approaching walls compress, receding ones expand: p* = p + rho c q + O(rho q^2)
    (the exact two-shock/two-rarefaction value has (gamma+1)/4 rho q^2 next; HLLC's
    wave-speed estimates change that coefficient, so the bound is 2 rho q^2)."""
    mesh, walls, p, _, vgn = _wall_fluxes(np.zeros(3), np.array([5.0, 0.0, 0.0]))
    c = np.sqrt(1.4 * 1.0e5 / 1.2)
    q = -vgn  # gas at rest: q = u·n - v_g
    moving = np.abs(q) > 0.0
    assert np.all((p[moving] > 1.0e5) == (q[moving] > 0.0))
    assert np.all(np.abs(p[moving] - (1.0e5 + 1.2 * c * q[moving])) < 2.0 * 1.2 * q[moving] ** 2)
    assert np.allclose(p[~moving], 1.0e5, rtol=1e-13)
