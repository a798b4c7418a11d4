"""ALE geometry: the discrete geometric conservation law and the face grid speeds.

References: V^{n+1} - V^n = sum of the cell's signed swept volumes is an identity of
linear node motion (motion/gcl.py docstring), so it must hold to round-off; a rigid
translation moves every point at v, so vgn = v . n exactly; a rigid rotation keeps
every cell's volume, and its exact normal speed (omega x r) . n is constant in time.
"""

import numpy as np
import pytest

from jettison.services.cfd.mesh.boxmesh import box_mesh
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.motion.gcl import AleGeometry, cell_swept_sum, gcl_defect

# Round-off: sums of a few products of O(h) lengths, compared with O(h^3) volumes.
ROUND_OFF = 1e-12


@pytest.fixture(scope="module")
def mesh():
    return build_fv_mesh(box_mesh((6, 5, 4), lengths=(1.2, 1.0, 0.8), jitter=0.2, seed=3))


def smooth_motion(x, amplitude, phase):
    """A smooth non-affine displacement field (m), small enough to keep cells valid."""
    return amplitude * np.stack([np.sin(2.0 * x[:, 1] + phase), np.cos(3.0 * x[:, 2] - phase),
                                 np.sin(2.5 * x[:, 0] * x[:, 1] + phase)], axis=1)


@pytest.mark.parametrize("flux_geometry", ["end", "mid"])
def test_gcl_identity_under_smooth_deformation(mesh, flux_geometry):
    """Per cell, V^{n+1} - V^n equals the signed sum of its faces' swept volumes (round-off),
    and so does vgn A dt with the areas of the geometry the fluxes use (t^{n+1} or t^{n+1/2})."""
    ale = AleGeometry(mesh, flux_geometry=flux_geometry)
    x0 = mesh.nodes
    x1 = x0 + smooth_motion(x0, 0.02, 0.3)
    step = ale.advance(x1, dt=1e-3, scheme="bdf1")
    defect = gcl_defect(mesh, mesh.cell_volume, step.volume_new, step.swept)
    change = np.abs(step.volume_new - mesh.cell_volume)
    assert change.max() > 1e-3 * mesh.cell_volume.max()  # the motion does change volumes
    assert np.abs(defect).max() <= ROUND_OFF * mesh.cell_volume.max()
    # The vgn the solver gets reproduces the same swept volumes with its own areas.
    rate = cell_swept_sum(step.face_vgn * step.mesh.face_area * 1e-3, mesh.cell_faces, mesh.cell_face_sign)
    assert np.abs(rate - (step.volume_new - mesh.cell_volume)).max() <= ROUND_OFF * mesh.cell_volume.max()


def test_bdf2_gcl_uniform_flow(mesh):
    """BDF2: sum_k s vgn A dt = (3 V^{n+1} - 4 V^n + V^{n-1}) / 2 per cell (round-off)."""
    dt = 2e-3
    ale = AleGeometry(mesh)
    volumes = [mesh.cell_volume]
    steps = []
    for n in range(1, 4):
        step = ale.advance(mesh.nodes + smooth_motion(mesh.nodes, 0.01 * n, 0.2 * n), dt, "bdf2")
        volumes.append(step.volume_new)
        steps.append(step)
    assert steps[0].scheme == "bdf1" and steps[-1].scheme == "bdf2"
    for n in (1, 2):
        s = steps[n]
        assert np.array_equal(s.volume_old, volumes[n]) and np.array_equal(s.volume_older, volumes[n - 1])
        lhs = cell_swept_sum(s.face_vgn * s.mesh.face_area * dt, mesh.cell_faces, mesh.cell_face_sign)
        rhs = 0.5 * (3.0 * s.volume_new - 4.0 * s.volume_old + s.volume_older)
        assert np.abs(lhs - rhs).max() <= ROUND_OFF * mesh.cell_volume.max()


def test_rigid_translation_gives_v_dot_n(mesh):
    """Every face of a translating mesh has vgn = v . n to round-off."""
    v = np.array([3.0, -1.5, 0.7])  # m/s
    dt = 1e-3
    step = AleGeometry(mesh).advance(mesh.nodes + v * dt, dt, "bdf1")
    expected = step.mesh.face_normal @ v
    assert np.abs(step.face_vgn - expected).max() <= 1e-9 * np.linalg.norm(v)


def _rotation(axis, angle):
    k = np.array(axis, float) / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx


def test_rigid_rotation_face_speeds(mesh):
    """Rotation at omega about a point c: per cell zero net swept volume (round-off), and
    vgn -> (omega x (x_f - c)) . n at first order in the step angle theta = |omega| dt.

    The linear node path is the chord of the arc: the displacement differs from
    dt omega x r by (theta/2) |omega| r dt at most, and the face normal turns by theta
    over the step, so |vgn - exact| <= theta |omega| r_max; halving dt halves it.
    """
    omega = np.array([0.3, -0.5, 1.2])  # rad/s
    centre = np.array([0.4, 0.6, 0.2])
    r_max = np.linalg.norm(mesh.nodes - centre, axis=1).max()
    errors = []
    for dt in (1e-2, 5e-3):
        theta = np.linalg.norm(omega) * dt
        rot = _rotation(omega, theta)
        x1 = (mesh.nodes - centre) @ rot.T + centre
        step = AleGeometry(mesh).advance(x1, dt, "bdf1")
        net = cell_swept_sum(step.swept, mesh.cell_faces, mesh.cell_face_sign)
        assert np.abs(net).max() <= ROUND_OFF * mesh.cell_volume.max()
        # Exact normal speed, constant along the rigid rotation: evaluate it at t^n.
        exact = np.einsum("fx,fx->f", np.cross(omega, mesh.face_centroid - centre), mesh.face_normal)
        error = np.abs(step.face_vgn - exact).max()
        assert error <= theta * np.linalg.norm(omega) * r_max
        errors.append(error)
    assert errors[0] / errors[1] > 1.8  # first order in theta


def test_solver_keeps_a_uniform_flow_on_the_moving_mesh():
    """With the solver's own residual (HLLC, moving-face form) and our vgn, a uniform
    supersonic stream satisfies the BDF1 ALE update exactly:
        V^{n+1} U - V^n U + dt R(U) = 0 in every cell (round-off),
    because the fluxes of F(U).n over a closed cell cancel and -U sum s vgn A dt is the
    volume change. This checks that our vgn sign and area match euler/residual.py's."""
    from jettison.services.cfd.euler.gas import FreeStream, primitive_to_conservative
    from jettison.services.cfd.euler.residual import SpatialOperator
    from jettison.services.cfd.mesh.raw import Patch
    from jettison.services.cfd.settings import OperatorSettings

    sides = ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")
    raw = box_mesh((6, 5, 5), jitter=0.15, seed=4, patches={s: Patch(s, "farfield") for s in sides})
    mesh = build_fv_mesh(raw)
    fs = FreeStream(1.2, np.array([500.0, 60.0, -30.0]), 1.0e5, 1.4, 287.0)
    boundary = np.zeros(len(mesh.nodes), bool)
    boundary[np.unique(raw.boundary_faces)] = True
    dt = 1e-3
    x1 = mesh.nodes + np.where(boundary[:, None], 0.0, smooth_motion(mesh.nodes, 0.03, 0.5))
    step = AleGeometry(mesh).advance(x1, dt, "bdf1")
    op = SpatialOperator(step.mesh, fs, OperatorSettings(flux="hllc", order=2))
    op.face_vgn[:] = step.face_vgn
    W = np.tile(fs.primitive(), (mesh.n_cells, 1))
    U = np.empty_like(W)
    primitive_to_conservative(W, fs.gamma, U)
    R = np.empty_like(U)
    op.residual(U, R)
    defect = step.volume_new[:, None] * U - mesh.cell_volume[:, None] * U + dt * R
    assert np.abs(step.volume_new - mesh.cell_volume).max() > 1e-3 * mesh.cell_volume.max()
    # Round-off of sums of four face fluxes, relative to the largest face flux (a wrong
    # vgn sign would leave 2 U dV, about 1e-2 of that scale here).
    assert np.abs(defect).max() <= 1e-13 * dt * np.abs(op.face_flux).max()


def test_bad_ale_inputs_are_named(mesh):
    from jettison.services.cfd.errors import CfdInputError

    with pytest.raises(CfdInputError, match="flux_geometry"):
        AleGeometry(mesh, flux_geometry="start")
    ale = AleGeometry(mesh)
    ale.advance(mesh.nodes, 1e-3, "bdf2")
    with pytest.raises(CfdInputError, match="constant dt"):
        ale.advance(mesh.nodes, 2e-3, "bdf2")
    with pytest.raises(CfdInputError, match="dt"):
        ale.advance(mesh.nodes, 0.0, "bdf1")
    with pytest.raises(CfdInputError, match="scheme"):
        ale.advance(mesh.nodes, 1e-3, "rk4")
