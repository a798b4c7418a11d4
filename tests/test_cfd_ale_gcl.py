"""Free-stream preservation on a deforming mesh: the ALE dual-time stepper keeps the GCL.

Reference: a uniform flow is an exact solution of the Euler equations in any moving
frame of cells. Discretely it stays uniform only if the time term uses each level's
own volume and the face grid speeds sweep exactly the volume changes (the discrete
geometric conservation law, motion/gcl.py); then, per cell,
  (3 V^{n+1} - 4 V^n + V^{n-1}) U / (2 dt) - U sum_k s_k vgn_k A_k = 0
identically, and R* = 0 to round-off. The box has far-field sides (fixed nodes) and
its interior nodes move on a smooth, time-dependent, non-affine field that vanishes
on the boundary. Tolerance: 1e-11 of each variable's free-stream scale, i.e. round-off
of a few hundred products and sums of O(1) numbers over several steps (a GCL error
would be of the order of the relative volume change per step, here ~1e-2).
"""

import numpy as np
import pytest

from jettison.services.cfd.euler.gas import free_stream_from_flow
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.boxmesh import box_mesh
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.raw import Patch
from jettison.services.cfd.motion.gcl import AleGeometry
from jettison.services.cfd.motion.geometry import moved_fv_mesh
from jettison.services.cfd.remesh.transfer import transfer_solution
from jettison.services.cfd.settings import DualTimeSettings, OperatorSettings
from jettison.services.cfd.time.ale_dual import AleDualTimeStepper
from jettison.services.cfd.time.dual import DualTimeStepper

FLOW = {"mach": 1.6, "pressure": 4728.9, "temperature": 217.65, "gamma": 1.4,
        "gas_constant": 287.053, "direction_world": [1.0, 0.3, -0.2]}
SIDES = ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")
DT = 1e-3
# Four sub-iterations to a 3-order drop, gradients every sub-iteration: the GCL holds for any.
SUBITERATIONS = DualTimeSettings(dual_subiterations=4, dual_drop=3.0, dual_cfl=50.0, dual_gradient_every=1)
TOLERANCE = 1e-11


def _box(n, seed):
    raw = box_mesh((n, n, n), patches={s: Patch(s, "farfield") for s in SIDES}, jitter=0.15, seed=seed)
    return build_fv_mesh(raw)


def _displaced(nodes0, t):
    """Smooth interior motion, zero on the unit box's faces; peak ~0.04 m (cells ~0.14 m)."""
    x, y, z = nodes0[:, 0], nodes0[:, 1], nodes0[:, 2]
    bump = np.sin(np.pi * x) * np.sin(np.pi * y) * np.sin(np.pi * z)
    a = 0.04 * np.sin(2.0 * np.pi * t / 0.01)
    field = np.stack([np.sin(2.0 * y + 1.0), np.cos(3.0 * z), np.sin(2.5 * x * y)], axis=1)
    return nodes0 + a * bump[:, None] * field


def _stepper(mesh, fs, U):
    op = SpatialOperator(mesh, fs, OperatorSettings(order=2))
    return AleDualTimeStepper(op, SUBITERATIONS, DT, U)


def _deviation(U, fs):
    scale = np.array([fs.density, *(fs.density * fs.speed,) * 3, fs.conservative()[4]])
    return float(np.max(np.abs(U - fs.conservative()) / scale))


@pytest.fixture(scope="module")
def fs():
    return free_stream_from_flow(FLOW)


def _run_steps(mesh, fs, U, t0, steps):
    """`steps` ALE dual-time steps from t0 on `mesh` (its nodes at t0 are the reference)."""
    ale = AleGeometry(mesh)
    stepper = _stepper(mesh, fs, U)
    schemes, change = [], 0.0
    for n in range(1, steps + 1):
        step = ale.advance(_displaced(mesh.nodes, t0 + n * DT) - _displaced(mesh.nodes, t0) + mesh.nodes,
                           DT, "bdf2")
        change = max(change, float(np.max(np.abs(step.volume_new / step.volume_old - 1.0))))
        stepper.step(U, step)
        schemes.append(step.scheme)
    return ale, schemes, change


def test_uniform_flow_stays_uniform_bdf1_bdf2_and_across_a_remesh(fs):
    mesh = _box(7, seed=3)
    U = np.tile(fs.conservative(), (mesh.n_cells, 1))
    ale, schemes, change = _run_steps(mesh, fs, U, 0.0, 4)
    assert schemes == ["bdf1", "bdf2", "bdf2", "bdf2"]
    assert change > 5e-3  # the cells really change volume from step to step
    assert _deviation(U, fs) < TOLERANCE
    # Remesh: a different mesh of the same box; the transfer of a uniform state is exact.
    old = moved_fv_mesh(mesh, ale.nodes, ale.face_nodes)
    new = _box(6, seed=5)
    U_new, report = transfer_solution(old, U, new, gamma=fs.gamma)
    assert _deviation(U_new, fs) < TOLERANCE
    assert np.max(np.abs(report.relative_error_after)) < TOLERANCE
    _, schemes, _ = _run_steps(new, fs, U_new, 4 * DT, 3)
    assert schemes == ["bdf1", "bdf2", "bdf2"]  # a new ALE history after the remesh
    assert _deviation(U_new, fs) < TOLERANCE


def test_one_volume_for_all_levels_breaks_uniformity(fs):
    """The check can fail: the static-mesh stepper (one volume for every level) on the
    same moving geometry and grid speeds leaves the uniform state by ~ the relative
    volume change per step (here > 1e-4), far above round-off."""
    mesh = _box(7, seed=3)
    U = np.tile(fs.conservative(), (mesh.n_cells, 1))
    ale = AleGeometry(mesh)
    op = SpatialOperator(mesh, fs, OperatorSettings(order=2))
    static = DualTimeStepper(op, SUBITERATIONS, DT, U)
    for n in range(1, 3):
        step = ale.advance(_displaced(mesh.nodes, n * DT), DT, "bdf1")
        op.move_to(step.mesh, step.face_vgn)
        static.previous = None  # BDF1 both steps, as the geometry was made for
        static.step(U)
    assert _deviation(U, fs) > 1e-4
