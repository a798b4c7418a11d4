"""Boundary of the generated mesh: closed, outward, with the named patches."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jettison.interface.shapes import revolution_from_scenario
from jettison.scenario import load_scenario
from jettison.services.cfd.mesh.checks import area_vectors
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.mesh.quality import tet_mean_ratio

# The half domain z >= 0 (the quarter domain, the standard case's since 25 December, has
# its planes tested in test_cfd_mesh_pose.py and test_cfd_mirror_fields.py).
STANDARD = Path(__file__).resolve().parents[1] / "config" / "verification" / "half-domain.toml"


@pytest.fixture(scope="module")
def standard():
    scenario = load_scenario(STANDARD)
    return scenario, generate_mesh(scenario, preset="draft")


def round_off(mesh) -> float:
    """Round-off scale of an area-vector sum: 1e-12 of the summed |S_f| (double
    precision cross products of O(10 m) coordinates, ~1e5 terms)."""
    return 1e-12 * np.abs(area_vectors(mesh.nodes, mesh.boundary_faces)).sum()


def test_boundary_is_closed(standard):
    """Reference: for a closed surface sum_f S_f = 0 exactly (divergence of a constant);
    the mesh's sum is zero to round-off."""
    _, mesh = standard
    total = area_vectors(mesh.nodes, mesh.boundary_faces).sum(axis=0)
    assert np.all(np.abs(total) < round_off(mesh))


def test_each_wall_closes_with_its_cut_by_the_symmetry_plane(standard):
    """Reference: body surface (normals into the body) + its z = 0 section (normal +z,
    into the kept half body) is closed, so the wall's area vectors sum to
    (0, 0, -A_section), A_section = 2 * integral r ds over the profile (trapezoids,
    exact: the section's edges lie on the straight profile lines). Round-off only."""
    scenario, mesh = standard
    for name, table in scenario["bodies"].items():
        shape = revolution_from_scenario(table["shape"], table["cm_world"])
        section = np.sum(np.diff(shape.profile_s) * (shape.profile_r[:-1] + shape.profile_r[1:]))
        faces = mesh.boundary_faces[mesh.boundary_patch == mesh.patch_index(name)]
        total = area_vectors(mesh.nodes, faces).sum(axis=0)
        assert np.allclose(total, [0.0, 0.0, -section], rtol=0.0, atol=round_off(mesh)), name


def test_wall_normals_point_into_their_body(standard):
    """Reference: out of the fluid = into a body, i.e. against the exact outward surface
    normal grad(signed distance) of the shape (central differences, step 1e-5 m, at
    each triangle's centroid, which lies within a sagitta, < 2 cm, of the surface).
    Every triangle's normal must have a negative component along it. Excluded: centroids
    within 1 mm of the axis, where the exact normal is undefined (at the cone tip the
    half cone can be one flat triangle in z = 0, normal -z)."""
    scenario, mesh = standard
    step = 1e-5
    for name, table in scenario["bodies"].items():
        shape = revolution_from_scenario(table["shape"], table["cm_world"])
        faces = mesh.boundary_faces[mesh.boundary_patch == mesh.patch_index(name)]
        normal = area_vectors(mesh.nodes, faces)
        centroid = mesh.nodes[faces].mean(axis=1) - np.asarray(table["cm_world"])
        gradient = np.column_stack([
            shape.signed_distance(centroid + step * e) - shape.signed_distance(centroid - step * e)
            for e in np.eye(3)])
        _, rho = shape.to_axial(centroid)
        along = np.einsum("ij,ij->i", normal, gradient)[rho > 1e-3]
        assert len(along) > 0.99 * len(faces)
        assert np.all(along < 0.0), name


def test_patches_are_named_and_placed(standard):
    """Reference: the contract (raw.py): one wall patch per body named after it, a
    farfield patch on the box faces with outward normals, a symmetry patch on z = 0
    with normal -z (out of the kept half). Coordinates exact to 1e-12 m."""
    scenario, mesh = standard
    for name in scenario["bodies"]:
        patch = mesh.patches[mesh.patch_index(name)]
        assert (patch.kind, patch.body) == ("wall", name)
    assert mesh.symmetry_planes == ("z",)
    sym = mesh.boundary_faces[mesh.boundary_patch == mesh.patch_index("symmetry_z")]
    assert mesh.patches[mesh.patch_index("symmetry_z")].kind == "symmetry"
    assert np.all(np.abs(mesh.nodes[sym][..., 2]) < 1e-12)
    normal = area_vectors(mesh.nodes, sym)
    assert np.all(normal[:, 2] < 0.0)
    far = mesh.boundary_faces[mesh.boundary_patch == mesh.patch_index("farfield")]
    lower, upper = (np.array(mesh.info["farfield"][k]) for k in ("lower_m", "upper_m"))
    centroid = mesh.nodes[far].mean(axis=1)
    on_face = (np.abs(centroid - lower) < 1e-9) | (np.abs(centroid - upper) < 1e-9)
    assert np.all(on_face.sum(axis=1) >= 1)
    outward = np.einsum("ij,ij->i", area_vectors(mesh.nodes, far), centroid - (lower + upper) / 2)
    assert np.all(outward > 0.0)
    assert set(np.unique(mesh.boundary_patch)) == set(range(len(mesh.patches)))


def test_info_reports_preset_sizes_count_quality_and_time(standard):
    """Reference: the contract's info fields, recomputed here from the arrays: cell
    count = len(tets), quality range = the mean-ratio kernel's min/max (0 < q <= 1)."""
    _, mesh = standard
    info = mesh.info
    assert info["preset"] == "draft" and info["sizes"]["h_gap"] > 0.0
    assert info["cells"] == len(mesh.tets) and info["nodes"] == len(mesh.nodes)
    quality = tet_mean_ratio(mesh.nodes, mesh.tets)
    assert (info["quality_min"], info["quality_max"]) == (quality.min(), quality.max())
    assert 0.0 < info["quality_min"] <= info["quality_max"] <= 1.0 + 1e-12
    assert 0.0 < info["generation_s"] < 60.0
