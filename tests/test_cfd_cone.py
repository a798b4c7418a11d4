"""Sharp cone at Mach 1.6, 15° half-angle, against the Taylor–Maccoll solution.

Reference: Taylor & Maccoll (1933) conical flow, computed here: for a trial shock angle
beta the oblique-shock relations give the state behind the shock, the TM ODE
  dVr/dθ = Vθ,
  dVθ/dθ = [Vθ² Vr - k (1 - Vr² - Vθ²)(2 Vr + Vθ cot θ)] / [k (1 - Vr² - Vθ²) - Vθ²],
  k = (γ - 1)/2, V scaled by the limiting speed,
is integrated (solve_ivp) from θ = beta inward to Vθ = 0, which is the cone surface;
beta is found (brentq) so that this happens at 15°. The surface pressure follows from
the isentropic flow between shock and cone. The mesh is a quarter domain (symmetry
planes y = 0 and z = 0) of tetrahedra from gmsh around the cone.
"""

import gmsh
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from jettison.services.cfd.euler.gas import FreeStream
from jettison.services.cfd.euler.loads import wall_pressure
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.raw import Patch, RawMesh
from jettison.services.cfd.settings import OperatorSettings, SteadySettings
from jettison.services.cfd.time.steady import SteadySolver

MACH, HALF_ANGLE, GAMMA = 1.6, np.radians(15.0), 1.4
LENGTH, BOX = 1.0, 1.2  # cone length, lateral box size (m, nondimensional here)


def _cone_surface_angle(beta, mach, gamma):
    """Cone angle at which the TM solution from shock angle beta reaches Vθ = 0."""
    k = 0.5 * (gamma - 1.0)
    mn1 = mach * np.sin(beta)
    mn2 = np.sqrt((1.0 + k * mn1**2) / (gamma * mn1**2 - k))
    delta = np.arctan(2.0 / np.tan(beta) * (mn1**2 - 1.0) / (mach**2 * (gamma + np.cos(2 * beta)) + 2.0))
    m2 = mn2 / np.sin(beta - delta)
    v = 1.0 / np.sqrt(1.0 + 1.0 / (k * m2**2))
    y0 = [v * np.cos(beta - delta), -v * np.sin(beta - delta)]

    def rhs(theta, y):
        vr, vt = y
        a2 = k * (1.0 - vr**2 - vt**2)
        return [vt, (vt**2 * vr - a2 * (2.0 * vr + vt / np.tan(theta))) / (a2 - vt**2)]

    surface = lambda theta, y: y[1]  # noqa: E731
    surface.terminal = True
    sol = solve_ivp(rhs, (beta, 1e-3), y0, events=surface, rtol=1e-11, atol=1e-12)
    if not sol.t_events[0].size:
        return 0.0, None
    return float(sol.t_events[0][0]), (sol.y_events[0][0], m2, mn1)


def taylor_maccoll(mach, cone, gamma):
    """Shock angle and cone-surface pressure ratio p_c / p_inf."""
    mu = np.arcsin(1.0 / mach)
    beta = brentq(lambda b: _cone_surface_angle(b, mach, gamma)[0] - cone, mu + 1e-4, np.radians(70.0),
                  xtol=1e-12)
    _, (y, m2, mn1) = _cone_surface_angle(beta, mach, gamma)
    k = 0.5 * (gamma - 1.0)
    p2 = 1.0 + 2.0 * gamma / (gamma + 1.0) * (mn1**2 - 1.0)
    mc2 = (y[0] ** 2 / (1.0 - y[0] ** 2)) / k
    e = gamma / (gamma - 1.0)
    return beta, p2 * ((1.0 + k * m2**2) / (1.0 + k * mc2)) ** e


def cone_mesh(h_wall, h_far):
    """Quarter domain [-0.2, L] × [0, B]² minus the cone, gmsh tetrahedra as a RawMesh."""
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.model.add("cone")
        occ = gmsh.model.occ
        box = occ.addBox(-0.2, 0.0, 0.0, LENGTH + 0.2, BOX, BOX)
        cone = occ.addCone(0.0, 0.0, 0.0, LENGTH, 0.0, 0.0, 0.0, LENGTH * np.tan(HALF_ANGLE))
        fluid, _ = occ.cut([(3, box)], [(3, cone)])
        occ.synchronize()
        surfaces = [t for _, t in gmsh.model.getBoundary(fluid, oriented=False)]
        kinds = {}
        for s in surfaces:
            x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(2, s)
            on_y0, on_z0 = max(abs(y0), abs(y1)) < 1e-6, max(abs(z0), abs(z1)) < 1e-6
            if on_y0 or on_z0:
                kinds[s] = "symmetry_y" if on_y0 else "symmetry_z"
            elif x1 < LENGTH + 1e-6 and x0 > -1e-6 and max(y1, z1) < 0.3:
                kinds[s] = "cone"
            else:
                kinds[s] = "farfield"
        dist = gmsh.model.mesh.field.add("Distance")
        gmsh.model.mesh.field.setNumbers(dist, "SurfacesList", [s for s, k in kinds.items() if k == "cone"])
        thr = gmsh.model.mesh.field.add("Threshold")
        gmsh.model.mesh.field.setNumber(thr, "InField", dist)
        for key, value in (("SizeMin", h_wall), ("SizeMax", h_far), ("DistMin", 0.02), ("DistMax", 0.6)):
            gmsh.model.mesh.field.setNumber(thr, key, value)
        gmsh.model.mesh.field.setAsBackgroundMesh(thr)
        for key in ("MeshSizeExtendFromBoundary", "MeshSizeFromPoints", "MeshSizeFromCurvature"):
            gmsh.option.setNumber(f"Mesh.{key}", 0)
        gmsh.model.mesh.generate(3)
        tags, coords, _ = gmsh.model.mesh.getNodes()
        index = np.zeros(int(tags.max()) + 1, np.int64)
        index[tags.astype(np.int64)] = np.arange(tags.size)
        nodes = coords.reshape(-1, 3)
        _, tet_nodes = gmsh.model.mesh.getElementsByType(4)
        tets = index[tet_nodes.astype(np.int64)].reshape(-1, 4)
        names = ["cone", "farfield", "symmetry_y", "symmetry_z"]
        faces, patch = [], []
        for s, kind in kinds.items():
            _, tri = gmsh.model.mesh.getElementsByType(2, s)
            faces.append(index[tri.astype(np.int64)].reshape(-1, 3))
            patch.append(np.full(faces[-1].shape[0], names.index(kind), np.int32))
    finally:
        gmsh.finalize()
    p = nodes[tets]
    vol = np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p[:, 3] - p[:, 0])
    tets[vol < 0] = tets[vol < 0][:, [1, 0, 2, 3]]
    patches = [Patch("cone", "wall", "cone"), Patch("farfield", "farfield"),
               Patch("symmetry_y", "symmetry"), Patch("symmetry_z", "symmetry")]
    return RawMesh(nodes, tets, np.concatenate(faces), np.concatenate(patch), patches, ("y", "z"))


def cone_surface_pressure(h_wall, h_far, venkat_k=0.05):
    """Converged mean p/p_inf on the cone between 0.3 L and 0.9 L, and the cell count."""
    mesh = build_fv_mesh(cone_mesh(h_wall, h_far))
    fs = FreeStream(1.0, np.array([MACH * np.sqrt(GAMMA), 0.0, 0.0]), 1.0, GAMMA, 1.0)
    op = SpatialOperator(mesh, fs, OperatorSettings(venkat_k=venkat_k))
    U = np.tile(fs.conservative(), (mesh.n_cells, 1))
    result = SteadySolver(op, SteadySettings(iterations=400, residual_drop=5.0, cfl=50.0)).solve(U)
    p = wall_pressure(mesh, op.face_flux)
    walls = np.nonzero(mesh.face_kind == 0)[0]
    x = mesh.face_centroid[walls, 0]
    sel = walls[(x > 0.3 * LENGTH) & (x < 0.9 * LENGTH)]
    mean = float(np.sum(p[sel] * mesh.face_area[sel]) / np.sum(mesh.face_area[sel]))
    return mean, mesh.n_cells, result


def test_taylor_maccoll_reference_values():
    """Published checks (Anderson, Modern Compressible Flow, cone charts): M = 2 with a
    20° cone has a 37.8° shock; M = 1.6 with 15°: about 42° and C_p ≈ 0.23."""
    beta, _ = taylor_maccoll(2.0, np.radians(20.0), GAMMA)
    assert abs(np.degrees(beta) - 37.8) < 0.3
    beta, ratio = taylor_maccoll(MACH, HALF_ANGLE, GAMMA)
    cp = (ratio - 1.0) / (0.5 * GAMMA * MACH**2)
    assert abs(np.degrees(beta) - 42.0) < 0.5 and abs(cp - 0.23) < 0.01


@pytest.mark.slow
def test_cone_surface_pressure_converges_to_taylor_maccoll():
    """Second-order HLLC + Venkatakrishnan on two gmsh meshes (wall edge 0.06 and 0.04
    of the cone length; about 2.5k and 7k tets): the mean surface pressure over
    0.3 L < x < 0.9 L lies within 2 % (coarse) and 1.5 % (fine) of Taylor–Maccoll
    (measured +1.0 % and +0.7 %), and the error falls with refinement. The error is
    the smeared conical shock (3-6 cells across the shock layer here) and the facetted
    cone, both O(h). The residual must have dropped 2 orders at least (the surface
    pressure is then settled far below these errors; the plateau is limiter chatter)."""
    _, exact = taylor_maccoll(MACH, HALF_ANGLE, GAMMA)
    errors = []
    for h_wall, h_far in ((0.06, 0.2), (0.04, 0.14)):
        mean, cells, result = cone_surface_pressure(h_wall, h_far)
        assert result.residual_drop >= 2.0, result.residual_drop
        errors.append(abs(mean - exact) / exact)
        print(f"cone h_wall {h_wall}: {cells} cells, p/p_inf {mean:.4f} vs TM {exact:.4f}, "
              f"error {errors[-1]:.2%}, {result.iterations} iterations")
    assert errors[0] < 0.02 and errors[1] < 0.015 and errors[1] < errors[0], errors
