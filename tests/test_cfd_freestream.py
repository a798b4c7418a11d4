"""Free-stream preservation and discrete conservation on irregular tetrahedral meshes."""

import numpy as np

from jettison.services.cfd.euler.gas import free_stream_from_flow, primitive_to_conservative
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.boxmesh import box_mesh, carve
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.raw import Patch
from jettison.services.cfd.settings import OperatorSettings, SteadySettings
from jettison.services.cfd.time.steady import SteadySolver

FLOW = {"mach": 1.6, "pressure": 4728.9, "temperature": 217.65, "gamma": 1.4,
        "gas_constant": 287.053, "direction_world": [1.0, 0.3, -0.2]}
SIDES = ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")


def _jittered_box(kind="farfield", n=8):
    raw = box_mesh((n, n, n), patches={s: Patch(s, kind) for s in SIDES}, jitter=0.2, seed=3)
    return build_fv_mesh(raw)


def test_geometry_closes_and_fills_the_box():
    """Each cell's outward area vectors sum to zero (closed polyhedron) and the volumes
    add up to the box's: both exact identities, so round-off is the tolerance."""
    mesh = _jittered_box()
    closure = np.zeros((mesh.n_cells, 3))
    for k in range(4):
        f = mesh.cell_faces[:, k]
        closure += (mesh.cell_face_sign[:, k] * mesh.face_area[f])[:, None] * mesh.face_normal[f]
    assert np.abs(closure).max() < 1e-15
    assert abs(mesh.cell_volume.sum() - 1.0) < 1e-13


def test_free_stream_is_preserved_to_round_off():
    """Uniform flow is an exact solution: with closed cells (sum of n A = 0) every
    consistent flux gives R = 0, and the far field returns the free stream. Reference:
    R = 0 and U unchanged, to round-off (1e-12 of each variable's scale) after 20 implicit
    iterations, second order with limiter, on a jittered mesh with an oblique stream."""
    mesh = _jittered_box()
    fs = free_stream_from_flow(FLOW)
    for flux in ("hllc", "roe"):
        op = SpatialOperator(mesh, fs, OperatorSettings(flux=flux))
        U = np.tile(fs.conservative(), (mesh.n_cells, 1))
        SteadySolver(op, SteadySettings(iterations=20)).solve(U)
        # Per-variable scale: |U_inf| plus rho_inf |V_inf| (the momentum size) for each.
        scale = np.abs(fs.conservative()) + fs.density * fs.speed
        assert np.all(np.abs(U - fs.conservative()).max(axis=0) < 1e-12 * scale)
        R = np.zeros_like(U)
        op.residual(U, R)
        flux_scale = fs.density * fs.speed**2 * mesh.face_area.max()
        assert np.abs(R[:, :4]).max() < 1e-12 * flux_scale


def test_update_conserves_mass_momentum_energy_up_to_boundary_fluxes():
    """Discrete conservation: sum_c V_c U_c changes in one update by -dt times the sum
    of boundary-face fluxes only (interior fluxes cancel pairwise, exactly in the
    owner/neighbour form); with walls, no mass or energy crosses them. Reference: these
    identities, to round-off, for a random non-uniform state around a carved wall body."""
    raw = box_mesh((8, 8, 8), patches={s: Patch(s, "farfield") for s in SIDES}, jitter=0.2)
    mesh0 = build_fv_mesh(raw)
    inside = np.zeros(mesh0.n_cells, bool)
    inside[mesh0.raw_tet] = np.all(np.abs(mesh0.cell_centroid - 0.5) < 0.26, axis=1)
    mesh = build_fv_mesh(carve(raw, inside, Patch("body", "wall", "body")))
    fs = free_stream_from_flow(FLOW)
    rng = np.random.default_rng(1)
    W = np.tile(fs.primitive(), (mesh.n_cells, 1)) * (1.0 + 0.2 * rng.uniform(-1, 1, (mesh.n_cells, 5)))
    U = np.zeros_like(W)
    primitive_to_conservative(W, fs.gamma, U)
    op = SpatialOperator(mesh, fs)
    R = np.zeros_like(U)
    op.residual(U, R)
    dt = 1e-6
    U1 = U - dt * R / mesh.cell_volume[:, None]
    change = ((U1 - U) * mesh.cell_volume[:, None]).sum(axis=0)
    boundary = op.face_flux[mesh.n_interior:].sum(axis=0)
    scale = np.abs(op.face_flux).sum(axis=0) * dt
    assert np.all(np.abs(change + dt * boundary) < 1e-12 * scale)
    wall = mesh.face_kind == 0
    assert np.all(op.face_flux[wall][:, [0, 4]] == 0.0)
