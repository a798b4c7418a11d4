"""Load integration: force and moment from wall pressure, with symmetry mirrors."""

import numpy as np

from jettison.services.cfd.euler.gas import FreeStream
from jettison.services.cfd.euler.loads import integrate_loads, wall_pressure
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.boxmesh import box_mesh, carve
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.raw import Patch

SIDES = ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")


def _box_with_hole(half=False):
    """Unit box (z from 0 on a half domain) around a jittered box-shaped wall body."""
    patches = {s: Patch(s, "farfield") for s in SIDES}
    lengths = (1.0, 1.0, 1.0)
    if half:
        patches["zmin"] = Patch("zmin", "symmetry")
        lengths = (1.0, 1.0, 0.5)
    raw = box_mesh((8, 8, 8 if not half else 4), lengths, patches=patches, jitter=0.2, seed=5)
    full = build_fv_mesh(raw)
    c = full.cell_centroid
    hole = (np.abs(c[:, 0] - 0.5) < 0.26) & (np.abs(c[:, 1] - 0.5) < 0.26)
    hole &= (c[:, 2] < 0.26) if half else (np.abs(c[:, 2] - 0.5) < 0.26)
    centroid = (c[hole] * full.cell_volume[hole, None]).sum(axis=0)
    hole_raw = np.zeros(full.n_cells, bool)
    hole_raw[full.raw_tet[hole]] = True
    raw = carve(raw, hole_raw, Patch("body", "wall", "body"))
    if half:
        raw.symmetry_planes = ("z",)
    mesh = build_fv_mesh(raw)
    body_volume = np.prod(lengths) - mesh.cell_volume.sum()
    return mesh, body_volume, centroid / body_volume


def test_closed_body_in_uniform_pressure_has_zero_load():
    """A closed surface has sum n A = 0 and sum x × n A = 0 exactly, so uniform pressure
    gives zero force and moment. Reference: zero, to round-off of p A_total. The pressure
    is the solver's own wall pressure for a gas at rest at 3 p_ref."""
    mesh, _, _ = _box_with_hole()
    fs = FreeStream(1.0, np.zeros(3), 1.0e5, 1.4, 287.0)
    op = SpatialOperator(mesh, fs)
    U = np.tile([1.0, 0.0, 0.0, 0.0, 3.0e5 / 0.4], (mesh.n_cells, 1))
    op.residual(U, np.zeros_like(U))
    p = wall_pressure(mesh, op.face_flux)
    walls = mesh.face_kind == 0
    assert np.allclose(p[walls], 3.0e5, rtol=1e-13)
    loads = integrate_loads(mesh, p, fs.pressure, {"body": np.array([0.3, 0.6, 0.4])})["body"]
    scale = 3.0e5 * mesh.face_area[walls].sum()
    assert np.abs(loads["force"]).max() < 1e-13 * scale
    assert np.abs(loads["moment"]).max() < 1e-13 * scale


def test_linear_pressure_gives_archimedes_force():
    """p = p0 + k·x on a closed body: F = sum p n_in A = -k V (divergence theorem; the
    face-centroid rule is exact for a linear p on flat faces). Reference: -k V with V the
    box volume minus the fluid cells' volumes, to round-off."""
    mesh, volume, _ = _box_with_hole()
    k = np.array([300.0, -200.0, 50.0])
    p = 1.0e5 + mesh.face_centroid @ k
    loads = integrate_loads(mesh, p, 1.0e5, {"body": np.zeros(3)})["body"]
    assert np.allclose(loads["force"], -k * volume, rtol=1e-10, atol=0.0)


def test_half_domain_reports_the_whole_body():
    """A half body cut by the symmetry plane z = 0, in a field symmetric about it:
    p = p0 + kx x + ky y. Whole body: F = -(kx, ky, 0) V_whole (divergence theorem on the
    mirrored, closed body; the open cut carries no gauge pressure) with V_whole twice the
    half's, to round-off; Mx = My = 0 exactly by the mirror. The uniform body force
    density -k gives Mz = ((x_c - x0) × F)_z, x_c the body centroid; the face-centroid
    rule integrates the quadratic (x - x0) p only to O(h^2), so Mz is held to 1 %."""
    mesh, half_volume, half_centroid = _box_with_hole(half=True)
    k = np.array([300.0, -200.0, 0.0])
    p0 = 1.0e5
    p = p0 + mesh.face_centroid @ k
    point = np.array([0.1, 0.2, 0.0])
    loads = integrate_loads(mesh, p, p0, {"body": point})["body"]
    force = -k * 2.0 * half_volume
    assert np.allclose(loads["force"], force, rtol=1e-10, atol=1e-9)
    moment = np.asarray(loads["moment"])
    assert np.abs(moment[:2]).max() < 1e-9
    centroid = half_centroid * np.array([1.0, 1.0, 0.0])
    mz = np.cross(centroid - point, force)[2]
    assert abs(moment[2] - mz) < 0.01 * abs(mz)
