"""Scenario inputs to the mesh generator: far-field defaults, imported STEP, bad input."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import gmsh
import numpy as np
import pytest

from jettison.scenario import load_scenario
from jettison.services.cfd.mesh.bodies import placed_bodies
from jettison.services.cfd.mesh.checks import area_vectors, enclosed_volume
from jettison.services.cfd.mesh.errors import MeshInputError
from jettison.services.cfd.mesh.farfield import far_field_box, reference_bounds
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.mesh.quality import tet_volumes
from jettison.services.cfd.mesh.stl import read_stl
from jettison.services.cfd.settings import MeshSettings

# The half domain z >= 0: its poses move one booster, which the standard case's quarter
# domain (a mirror pair about y = 0) refuses before the check under test.
STANDARD = Path(__file__).resolve().parents[1] / "config" / "verification" / "half-domain.toml"


def mesh_keys(**keys) -> dict:
    """A [cfd] table as the scenario loader completes it: the mesh's declared defaults
    (services/cfd/settings.py, MeshSettings) with the test's keys."""
    return {**dataclasses.asdict(MeshSettings()), **keys}


def load_standard() -> dict:
    return load_scenario(STANDARD)


def default_box(scenario: dict):
    bodies = placed_bodies(scenario)
    return far_field_box(scenario, reference_bounds(bodies, {}), ("z",))


def test_default_far_field_lets_the_nose_mach_cone_out_through_the_outflow_face():
    """Reference: shared/standard-case.md: Mach angle asin(1/1.6) = 38.7 deg. The cone
    from the core's nose (0, 0, 0) has radius (x_out - 0) tan(38.7 deg) at the outflow
    plane; it must be inside the side faces there (else it leaves through a side)."""
    box = default_box(load_standard())
    cone_radius = box.upper[0] * np.tan(np.radians(38.68))
    assert cone_radius < min(box.upper[1], -box.lower[1], box.upper[2])
    assert box.lower[2] == 0.0 and box.lower[0] < 0.0 and box.upper[0] > 19.0


def test_far_field_keys_override_the_defaults():
    """Reference: the [cfd] keys are distances (m) beyond the bodies' t = 0 bounding box
    x in [0, 19], y in [-1.8, 1.8], z in [-0.75, 0.75] (standard-case.md geometry)."""
    scenario = load_standard()
    scenario["cfd"].update(farfield_upstream=3.0, farfield_downstream=5.0, farfield_lateral=8.0)
    box = default_box(scenario)
    assert np.allclose(box.lower, [-3.0, -9.8, 0.0], atol=1e-9)
    assert np.allclose(box.upper, [24.0, 9.8, 8.75], atol=1e-9)


@pytest.mark.parametrize("change, match", [
    (lambda s: s["bodies"]["core"]["shape"].update(kind="stl", file=__file__),
     "not a readable STL"),
    (lambda s: s["bodies"]["core"]["shape"].update(kind="blob"), "bodies.core.shape.kind"),
    (lambda s: s["flow"].update(direction_world=[0.0, 1.0, 0.0]), "flow.direction_world"),
])
def test_bad_input_is_refused_naming_the_key(change, match):
    """Reference: the style rule: bad input gets a ValueError naming key and value. (The
    types, ranges and names of the [cfd] keys are the scenario loader's to refuse:
    tests/test_settings_declarations.py; these are what only the mesher can know.)"""
    scenario = load_standard()
    change(scenario)
    with pytest.raises(MeshInputError, match=match):
        generate_mesh(scenario, "draft")


def test_unknown_preset_and_pose_are_refused():
    """Reference: the preset table and the scenario's bodies are the only valid names."""
    scenario = load_standard()
    with pytest.raises(MeshInputError, match="preset = 'ultra'"):
        generate_mesh(scenario, "ultra")
    with pytest.raises(MeshInputError, match="unknown bodies"):
        generate_mesh(scenario, "draft", poses={"stage2": ((0, 0, 0), (1, 0, 0, 0))})


@pytest.mark.parametrize("position_world, match", [
    ((12.5, 30.0, 0.0), "leaves the far-field box"),  # beyond the 22.7 m side face
    ((12.5, 1.24, 0.0), "overlap by 0.01 m"),  # gap 0.05 m closed by 0.06 m
])
def test_impossible_poses_are_refused(position_world, match):
    """Reference: geometry: the booster (radius 0.5) moved 30 m sideways is outside the
    default box; moved 0.06 m toward the core it overlaps it by 0.06 - 0.05 = 0.01 m."""
    scenario = load_standard()
    with pytest.raises(MeshInputError, match=match):
        generate_mesh(scenario, "draft", poses={"booster_right": (position_world, (1, 0, 0, 0))})


def test_step_body_is_imported_and_cut_exactly(tmp_path):
    """Reference: a 1 m cube written as STEP (by gmsh's OCC), imported as a body: its
    faces are flat, so fluid = box - 1 m³ to round-off (1e-9 relative), and its wall
    patch is closed (zero area vector) with area 6 m²."""
    step = tmp_path / "cube.step"
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.occ.addBox(4.5, -0.5, -0.5, 1.0, 1.0, 1.0)
        gmsh.model.occ.synchronize()
        gmsh.write(str(step))
    finally:
        gmsh.finalize()
    scenario = {
        "flow": {"mach": 1.6, "direction_world": [1.0, 0.0, 0.0]},
        "bodies": {"cube": {"cm_world": [5.0, 0.0, 0.0],
                            "shape": {"kind": "step", "file": str(step)}}},
        "cfd": mesh_keys(farfield_upstream=1.0, farfield_downstream=1.5, farfield_lateral=1.0),
    }
    mesh = generate_mesh(scenario, "draft")
    lower, upper = (np.array(mesh.info["farfield"][k]) for k in ("lower_m", "upper_m"))
    assert np.allclose(lower, [3.5, -1.5, -1.5]) and np.allclose(upper, [7.0, 1.5, 1.5])
    volume = tet_volumes(mesh.nodes, mesh.tets)
    assert np.all(volume > 0.0)
    assert volume.sum() == pytest.approx(np.prod(upper - lower) - 1.0, rel=1e-9)
    wall = mesh.boundary_faces[mesh.boundary_patch == mesh.patch_index("cube")]
    assert np.allclose(area_vectors(mesh.nodes, wall).sum(axis=0), 0.0, atol=1e-12)
    assert np.linalg.norm(area_vectors(mesh.nodes, wall), axis=1).sum() == pytest.approx(6.0)
    # Loads by part: one part per CAD face (mesh/parts.py), each a unit square.
    on_wall = mesh.boundary_patch == mesh.patch_index("cube")
    assert sorted(mesh.part_names) == [f"face_{k}" for k in range(6)]
    for k in range(6):
        faces = mesh.boundary_faces[on_wall & (mesh.boundary_part == k)]
        assert np.linalg.norm(area_vectors(mesh.nodes, faces).sum(axis=0)) == pytest.approx(1.0)


def icosahedron_sphere(subdivisions: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit-sphere polyhedron: an icosahedron with each triangle split in 4, n times."""
    t = (1.0 + 5.0**0.5) / 2.0
    vertices = [np.array(p) / np.linalg.norm(p) for p in
                [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
                 (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(subdivisions):
        middle: dict = {}
        faces = [f for a, b, c in faces for f in _split(a, b, c, vertices, middle)]
    return np.array(vertices), np.array(faces)


def _split(a, b, c, vertices: list, middle: dict) -> list[tuple]:
    """Four triangles from one, the new vertices on the unit sphere (shared by key)."""
    def midpoint(i, j):
        key = (min(i, j), max(i, j))
        if key not in middle:
            m = vertices[i] + vertices[j]
            vertices.append(m / np.linalg.norm(m))
            middle[key] = len(vertices) - 1
        return middle[key]

    ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
    return [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]


def write_binary_stl(path: Path, corners: np.ndarray) -> None:
    record = np.zeros(len(corners), dtype=[("n", "<f4", 3), ("c", "<f4", (3, 3)), ("a", "<u2")])
    record["c"] = corners
    path.write_bytes(b"\0" * 80 + np.uint32(len(corners)).tobytes() + record.tobytes())


def write_ascii_stl(path: Path, corners: np.ndarray) -> None:
    facets = "".join("facet normal 0 0 0\nouter loop\n"
                     + "".join(f"vertex {float(x)!r} {float(y)!r} {float(z)!r}\n" for x, y, z in tri)
                     + "endloop\nendfacet\n" for tri in corners)
    path.write_text(f"solid ball\n{facets}endsolid ball\n")


def test_stl_ascii_and_binary_read_alike(tmp_path):
    """Reference: the same triangles written both ways (float32 values) give the same
    merged surface: 42 vertices and 80 triangles for a once-subdivided icosahedron."""
    vertices, faces = icosahedron_sphere(1)
    corners = vertices[faces].astype(np.float32).astype(float)
    write_binary_stl(tmp_path / "b.stl", corners)
    write_ascii_stl(tmp_path / "a.stl", corners)
    vb, tb = read_stl(tmp_path / "b.stl")
    va, ta = read_stl(tmp_path / "a.stl")
    assert (len(vb), len(tb)) == (42, 80)
    assert np.array_equal(va[ta], vb[tb])


def test_stl_body_is_cut_exactly(tmp_path):
    """Reference: the fluid around an STL polyhedron (80-triangle sphere, radius 0.5 m)
    is box - polyhedron volume, the latter by the divergence theorem on the STL's own
    triangles (float32 coordinates, as stored). The OCC solid is bounded by exactly those
    planar triangles, so the two agree to round-off (1e-9 relative)."""
    vertices, faces = icosahedron_sphere(1)
    corners = (0.5 * vertices[faces] + [5.0, 0.0, 0.0]).astype(np.float32).astype(float)
    write_binary_stl(tmp_path / "ball.stl", corners)
    scenario = {
        "flow": {"mach": 1.6},
        "bodies": {"ball": {"cm_world": [5.0, 0.0, 0.0],
                            "shape": {"kind": "stl", "file": str(tmp_path / "ball.stl")}}},
        "cfd": mesh_keys(farfield_upstream=1.0, farfield_downstream=1.5, farfield_lateral=1.0),
    }
    mesh = generate_mesh(scenario, "draft")
    lower, upper = (np.array(mesh.info["farfield"][k]) for k in ("lower_m", "upper_m"))
    polyhedron = enclosed_volume(np.vstack(corners), np.arange(3 * len(corners)).reshape(-1, 3))
    volume = tet_volumes(mesh.nodes, mesh.tets)
    assert np.all(volume > 0.0)
    assert volume.sum() == pytest.approx(np.prod(upper - lower) - polyhedron, rel=1e-9)
    assert [p.name for p in mesh.patches] == ["ball", "farfield"]
    # An STL body's faces are its triangles: one part for the whole body.
    on_wall = mesh.boundary_patch == mesh.patch_index("ball")
    assert mesh.part_names == ("surface",) and np.all(mesh.boundary_part[on_wall] == 0)
