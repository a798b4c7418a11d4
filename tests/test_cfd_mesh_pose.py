"""Meshes regenerated at moved poses, and symmetry planes that the poses allow or break."""

from __future__ import annotations

from pathlib import Path

import gmsh
import numpy as np
import pytest

from jettison.interface.shapes import revolution_from_scenario
from jettison.scenario import load_scenario
from jettison.services.cfd.mesh.checks import area_vectors, faceting_volume_bound
from jettison.services.cfd.mesh.farfield import FarField
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.mesh.quality import tet_volumes
from jettison.services.cfd.mesh.symmetry import SymmetryError

# The half domain z >= 0: these poses move one booster, which the standard case's
# quarter domain (a mirror pair about y = 0) refuses; the quarter's own tests set it.
STANDARD = Path(__file__).resolve().parents[1] / "config" / "verification" / "half-domain.toml"
BOOSTER_CM = np.array([12.5, 1.30, 0.0])


def load_standard() -> dict:
    return load_scenario(STANDARD)


def quaternion_about(axis, degrees: float) -> np.ndarray:
    """(w, x, y, z) of a rotation by `degrees` about the unit `axis`."""
    half = np.radians(degrees) / 2.0
    return np.concatenate([[np.cos(half)], np.sin(half) * np.asarray(axis, dtype=float)])


def rotation_z(degrees: float) -> np.ndarray:
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.fixture(scope="module")
def moved():
    """Booster rotated 2 deg about z about its CM and moved 0.1 m in +y (away from the core)."""
    scenario = load_standard()
    pose = (BOOSTER_CM + [0.0, 0.1, 0.0], quaternion_about([0, 0, 1], 2.0))
    return scenario, generate_mesh(scenario, "draft", poses={"booster_right": pose})


def test_moved_booster_wall_lies_on_the_moved_shape(moved):
    """Reference: the shape's exact signed distance (interface/shapes.py) after mapping
    wall nodes back to the body frame with x_body = R_z(2 deg)^T (x - p), written here
    independently of the generator. gmsh places wall nodes on the exact OCC cone and
    cylinder surfaces, so |d| is round-off; 1e-7 m is OCC's confusion tolerance. The
    same nodes are >= 5 cm off the unmoved shape, so the check discriminates."""
    scenario, mesh = moved
    table = scenario["bodies"]["booster_right"]
    shape = revolution_from_scenario(table["shape"], table["cm_world"])
    faces = mesh.boundary_faces[mesh.boundary_patch == mesh.patch_index("booster_right")]
    wall = mesh.nodes[np.unique(faces)]
    body = (wall - (BOOSTER_CM + [0.0, 0.1, 0.0])) @ rotation_z(2.0)
    assert np.max(np.abs(shape.signed_distance(body))) < 1e-7
    unmoved = wall - BOOSTER_CM
    assert np.max(np.abs(shape.signed_distance(unmoved))) > 0.05


def test_moved_mesh_is_valid_and_closed(moved):
    """Reference: as for the t = 0 mesh: positive tets, zero total area vector
    (round-off: 1e-12 of the summed |S_f|), the unmoved core wall still on the core."""
    scenario, mesh = moved
    assert np.all(tet_volumes(mesh.nodes, mesh.tets) > 0.0)
    areas = area_vectors(mesh.nodes, mesh.boundary_faces)
    assert np.all(np.abs(areas.sum(axis=0)) < 1e-12 * np.abs(areas).sum())
    core = scenario["bodies"]["core"]
    shape = revolution_from_scenario(core["shape"], core["cm_world"])
    faces = mesh.boundary_faces[mesh.boundary_patch == mesh.patch_index("core")]
    nodes = mesh.nodes[np.unique(faces)] - np.asarray(core["cm_world"])
    assert np.max(np.abs(shape.signed_distance(nodes))) < 1e-7


def quaternion_product(p, q) -> np.ndarray:
    """Hamilton product p q of (w, x, y, z) quaternions: rotate by q, then by p."""
    pw, pv, qw, qv = p[0], np.asarray(p[1:]), q[0], np.asarray(q[1:])
    return np.concatenate([[pw * qw - pv @ qv], pw * qv + qw * pv + np.cross(pv, qv)])


def test_pose_is_relative_to_a_rotated_initial_body_frame():
    """Reference: with `orientation_wxyz` = 90 deg about x at t = 0, the same world
    geometry has a rotated body frame; the pose that rotates the booster 2 deg about
    world z is then q = q_z(2) q_0. Its wall must lie on the shape moved exactly as in
    the identity-frame test (x_body = R_z(2)^T (x - p) in the world-parallel frame),
    to OCC's 1e-7 m."""
    scenario = load_standard()
    rotated = load_standard()
    q0 = quaternion_about([1, 0, 0], 90.0)
    rotated["bodies"]["booster_right"]["orientation_wxyz"] = q0.tolist()
    pose = (BOOSTER_CM + [0.0, 0.1, 0.0], quaternion_product(quaternion_about([0, 0, 1], 2.0), q0))
    other = generate_mesh(rotated, "draft", poses={"booster_right": pose})
    faces = other.boundary_faces[other.boundary_patch == other.patch_index("booster_right")]
    wall = other.nodes[np.unique(faces)]
    table = scenario["bodies"]["booster_right"]
    shape = revolution_from_scenario(table["shape"], table["cm_world"])
    body = (wall - (BOOSTER_CM + [0.0, 0.1, 0.0])) @ rotation_z(2.0)
    assert np.max(np.abs(shape.signed_distance(body))) < 1e-7


@pytest.mark.parametrize("pose", [
    (BOOSTER_CM, quaternion_about([0, 1, 0], 2.0)),  # pitched: axis leaves z = 0
    (BOOSTER_CM + [0.0, 0.0, 0.1], [1.0, 0.0, 0.0, 0.0]),  # lifted off the plane
])
def test_symmetry_plane_broken_by_the_pose_is_refused(pose):
    """Reference: a half domain z >= 0 is exact only if the bodies are their own mirror
    image in z; a pitched or lifted booster is not, so generation must refuse, naming
    the body and the plane, before any meshing."""
    scenario = load_standard()
    with pytest.raises(SymmetryError, match=r"booster_right.*z = 0"):
        generate_mesh(scenario, "draft", poses={"booster_right": pose})


def test_quarter_domain_meshes_one_booster_of_the_mirror_pair():
    """Reference: with symmetry y and z the standard case is exact on the quarter
    y >= 0, z >= 0: the left booster is the mirror of the right one (reported in
    info["mirror_of"]), the core is quartered. Fluid volume = quarter box - core/4 -
    right booster/2, larger by 0 .. the inscribed-faceting bound of checks.py."""
    scenario = load_standard()
    scenario["cfd"]["symmetry"] = ["y", "z"]
    mesh = generate_mesh(scenario, "draft")
    assert mesh.info["mirror_of"] == {"booster_left": "booster_right"}
    assert [p.name for p in mesh.patches] == ["core", "booster_right", "farfield",
                                             "symmetry_y", "symmetry_z"]
    lower, upper = (np.array(mesh.info["farfield"][k]) for k in ("lower_m", "upper_m"))
    volume = {name: revolution_from_scenario(t["shape"], t["cm_world"]).volume()
              for name, t in scenario["bodies"].items()}
    exact = np.prod(upper - lower) - volume["core"] / 4 - volume["booster_right"] / 2
    bound = 0.0
    for name in ("core", "booster_right"):
        table = scenario["bodies"][name]
        shape = revolution_from_scenario(table["shape"], table["cm_world"])
        faces = mesh.boundary_faces[mesh.boundary_patch == mesh.patch_index(name)]
        bound += faceting_volume_bound(mesh.nodes[faces] - np.asarray(table["cm_world"]), shape)
    excess = tet_volumes(mesh.nodes, mesh.tets).sum() - exact
    assert -1e-9 * exact <= excess <= bound
    sym_y = mesh.boundary_faces[mesh.boundary_patch == mesh.patch_index("symmetry_y")]
    assert np.all(np.abs(mesh.nodes[sym_y][..., 1]) < 1e-12)


def test_quarter_domain_refused_when_boosters_are_not_mirror_images():
    """Reference: y-symmetry needs the left booster to be the mirror of the right;
    moving only the right one by 0.1 m in y breaks that, so it is refused."""
    scenario = load_standard()
    scenario["cfd"]["symmetry"] = ["y", "z"]
    pose = (BOOSTER_CM + [0.0, 0.1, 0.0], [1.0, 0.0, 0.0, 0.0])
    with pytest.raises(SymmetryError, match=r"booster_(right|left).*y = 0"):
        generate_mesh(scenario, "draft", poses={"booster_right": pose})


def test_gmsh_state_is_left_as_found():
    """Reference: the API contract: a caller without gmsh running finds it finalized
    afterwards; a caller with gmsh running keeps it, its current model and options."""
    scenario = load_standard()
    generate_mesh(scenario, "draft")
    assert not gmsh.isInitialized()
    gmsh.initialize()
    try:
        gmsh.model.add("callers_model")
        gmsh.option.setNumber("Mesh.Algorithm3D", 10)
        generate_mesh(scenario, "draft")
        assert gmsh.isInitialized()
        assert gmsh.model.getCurrent() == "callers_model"
        assert gmsh.option.getNumber("Mesh.Algorithm3D") == 10
    finally:
        gmsh.finalize()


def test_regeneration_is_deterministic(moved):
    """Reference: a run regenerates meshes; the same scenario and poses must give the
    same mesh, bit for bit, so that a rerun reproduces its loads."""
    scenario, mesh = moved
    pose = (BOOSTER_CM + [0.0, 0.1, 0.0], quaternion_about([0, 0, 1], 2.0))
    again = generate_mesh(scenario, "draft", poses={"booster_right": pose})
    assert np.array_equal(again.nodes, mesh.nodes) and np.array_equal(again.tets, mesh.tets)
    assert np.array_equal(again.boundary_faces, mesh.boundary_faces)


def test_a_remesh_grows_the_far_field_to_keep_the_booster_clear_of_it():
    """Reference: the box rule (mesh/farfield.py) by hand. The t = 0 box is set by the
    bodies' x extent L = 19 m: its outflow face lies 0.25 L = 4.75 m behind the core's
    base, at x = 23.75 m. A booster 8 m downstream (tail at x = 17.5 + 8 = 25.5 m, the
    standard case's drift by 1.1 s) lies outside it: refused without `enclose`, and
    with it the outflow face moves to 25.5 + 4.75 m while every other face keeps the
    previous box (given here 1 m wider in +y than the t = 0 box, which must be kept)."""
    scenario = load_standard()
    pose = (BOOSTER_CM + [8.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0])
    with pytest.raises(Exception, match="far-field box"):
        generate_mesh(scenario, "draft", poses={"booster_right": pose})
    t0 = FarField.from_info(generate_mesh(scenario, "draft").info["farfield"])
    assert t0.upper[0] == pytest.approx(19.0 + 0.25 * 19.0, abs=1e-6)
    previous = FarField(t0.lower, t0.upper + [0.0, 1.0, 0.0], t0.upstream, t0.downstream, t0.lateral)
    mesh = generate_mesh(scenario, "draft", poses={"booster_right": pose}, enclose=previous)
    box = FarField.from_info(mesh.info["farfield"])
    assert box.upper[0] == pytest.approx(17.5 + 8.0 + 4.75, abs=1e-4)
    assert np.allclose(box.upper[1:], previous.upper[1:]) and np.allclose(box.lower, t0.lower)
    assert mesh.nodes[:, 0].max() == pytest.approx(box.upper[0], abs=1e-9)
    assert mesh.nodes[:, 1].max() == pytest.approx(box.upper[1], abs=1e-9)
