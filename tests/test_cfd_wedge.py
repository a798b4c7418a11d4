"""Supersonic flow over a 10° ramp (compression corner) against oblique-shock theory.

Reference: the theta-beta-M relation
  tan(theta) = 2 cot(beta) (M^2 sin^2 beta - 1) / (M^2 (gamma + cos 2 beta) + 2)
(weak root), and the normal-shock pressure ratio on M sin(beta):
  p2/p1 = 1 + 2 gamma/(gamma + 1) (M^2 sin^2 beta - 1).
M = 2, theta = 10°, gamma = 1.4: beta = 39.31°, p2/p1 = 1.7066.
The ramp is a mapped channel, one hex (six tets) thick with symmetry sides, nodes jittered.
"""

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from jettison.services.cfd.euler.gas import FreeStream
from jettison.services.cfd.euler.loads import wall_pressure
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.boxmesh import box_mesh
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.raw import Patch
from jettison.services.cfd.settings import OperatorSettings, SteadySettings
from jettison.services.cfd.time.steady import SteadySolver

MACH, THETA, GAMMA = 2.0, np.radians(10.0), 1.4
CORNER, LENGTH, HEIGHT = 0.2, 1.0, 0.9
NX, NY = 60, 50


def oblique_shock(mach, theta, gamma):
    """Weak-shock angle beta and pressure ratio p2/p1 from the theta-beta-M relation."""
    def residual(beta):
        m2 = (mach * np.sin(beta)) ** 2
        return 2.0 / np.tan(beta) * (m2 - 1.0) / (mach**2 * (gamma + np.cos(2 * beta)) + 2.0) - np.tan(theta)

    mu = np.arcsin(1.0 / mach)
    beta_max = minimize_scalar(lambda b: -residual(b), bounds=(mu, np.pi / 2), method="bounded").x
    beta = brentq(residual, mu + 1e-9, beta_max)
    return beta, 1.0 + 2.0 * gamma / (gamma + 1.0) * ((mach * np.sin(beta)) ** 2 - 1.0)


def _ramp(points):
    x, y, z = points.T
    floor = np.where(x > CORNER, (x - CORNER) * np.tan(THETA), 0.0)
    return np.column_stack([x, floor + y * (HEIGHT - floor) / HEIGHT, z])


def _solve_ramp():
    patches = {side: Patch(side, "farfield") for side in ("xmin", "xmax", "ymax")}
    patches["ymin"] = Patch("ramp", "wall", "ramp")
    raw = box_mesh((NX, NY, 1), (LENGTH, HEIGHT, LENGTH / NX), patches=patches, mapping=_ramp, jitter=0.1)
    mesh = build_fv_mesh(raw)
    fs = FreeStream(1.0, np.array([MACH * np.sqrt(GAMMA), 0.0, 0.0]), 1.0, GAMMA, 1.0)
    # Unit-size domain: eps^2 = (K h / 1)^3 with K = 5 keeps the limiter off in the
    # smooth post-shock region, so the residual converges without freezing it.
    op = SpatialOperator(mesh, fs, OperatorSettings(flux="hllc", limiter="venkatakrishnan", venkat_k=5.0))
    U = np.tile(fs.conservative(), (mesh.n_cells, 1))
    result = SteadySolver(op, SteadySettings(iterations=800, cfl=100.0)).solve(U)
    return mesh, op, U, result


def test_theta_beta_mach_reference():
    """Anderson, Modern Compressible Flow, oblique-shock chart: M=2, theta=10° -> beta ≈ 39.3°."""
    beta, ratio = oblique_shock(MACH, THETA, GAMMA)
    assert abs(np.degrees(beta) - 39.31) < 0.02 and abs(ratio - 1.7066) < 1e-3


@pytest.mark.slow
def test_ramp_pressure_and_shock_angle():
    """Second-order HLLC + Venkatakrishnan (K = 5), LU-SGS to 6 orders within 800 iterations.

    Ramp pressure (area mean over 0.4 < x < 0.9, clear of the corner's smeared shock
    foot) within 1 % of p2/p1: the post-shock state is uniform, so only the shock's
    smearing near the foot and round-off of the conservative capture remain; a
    first-order or inconsistent wall flux misses by several percent. The shock
    position at y = 0.4 lies within 2 cells of the theoretical line x = x_c + y/tan(beta)
    (a captured shock spreads over 2-3 cells)."""
    beta, ratio = oblique_shock(MACH, THETA, GAMMA)
    mesh, op, U, result = _solve_ramp()
    assert result.residual_drop >= 6.0, result.residual_drop
    p = wall_pressure(mesh, op.face_flux)
    walls = np.nonzero(mesh.face_kind == 0)[0]
    x = mesh.face_centroid[walls, 0]
    sel = walls[(x > 0.4) & (x < 0.9)]
    mean = np.sum(p[sel] * mesh.face_area[sel]) / np.sum(mesh.face_area[sel])
    assert abs(mean / 1.0 - ratio) < 0.01 * ratio, (mean, ratio)
    # Shock position along y = 0.4: where the cell pressure crosses (1 + p2/p1) / 2.
    c = mesh.cell_centroid
    line = np.abs(c[:, 1] - 0.4) < 0.5 * HEIGHT / NY
    order = np.argsort(c[line, 0])
    xs, ps = c[line, 0][order], op.W[line, 4][order]
    first = np.argmax(ps > 0.5 * (1.0 + ratio))
    x_shock = np.interp(0.5 * (1.0 + ratio), ps[first - 1:first + 1], xs[first - 1:first + 1])
    assert abs(x_shock - (CORNER + 0.4 / np.tan(beta))) < 2.0 * LENGTH / NX
