"""The quarter domain's published fields, completed about y = 0, are the half domain's
(services/cfd/coupled/mirror_fields.py).

Reference: the half domain's own mesh. gmsh meshes the same half y >= 0 for both
domains; the half domain's mesh is that half and its mirror image (mesh/mirror.py), so
the quarter's wall triangles and cells completed by their images must be the half
domain's, bit for bit, with the same orientation (normals out of the fluid, positive
volumes) and the same body on every triangle.
"""

from pathlib import Path

import numpy as np
import pytest

from jettison.scenario import load_scenario
from jettison.services.cfd.coupled.mirror_fields import mirror_surface, mirror_volume
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.mesh.mirror import y_partners

CONFIG = Path(__file__).resolve().parents[1] / "config"


@pytest.fixture(scope="module")
def meshes():
    quarter = generate_mesh(load_scenario(CONFIG / "standard.toml"), "draft")
    half = generate_mesh(load_scenario(CONFIG / "verification" / "half-domain.toml"), "draft")
    assert quarter.symmetry_planes == ("y", "z") and half.symmetry_planes == ("z",)
    return quarter, half


def _walls(raw):
    """The raw mesh's wall triangles as a surface of flow._faces' form, each triangle's
    pressure a function of its centroid that is even in y (as the flow of the run is)."""
    walls = np.nonzero([raw.patches[p].kind == "wall" for p in raw.boundary_patch])[0]
    faces = raw.boundary_faces[walls]
    used, triangles = np.unique(faces, return_inverse=True)
    names = sorted({p.body for p in raw.patches if p.kind == "wall"})
    centroid = raw.nodes[faces].mean(axis=1)
    return {"points_m": raw.nodes[used], "triangles": triangles.reshape(-1, 3).astype(np.int32),
            "pressure_pa": np.zeros(len(used)),
            "triangle_pressure_pa": 1e4 + centroid[:, 0] + 10.0 * centroid[:, 1] ** 2 + centroid[:, 2],
            "body_index": np.array([names.index(raw.patches[p].body) for p in raw.boundary_patch[walls]],
                                   np.int32),
            "body_names": np.array(names)}


def _sorted_rows(rows: np.ndarray) -> np.ndarray:
    return rows[np.lexsort(rows.T[::-1])]


def _triangle_rows(corners: np.ndarray, extra: np.ndarray) -> np.ndarray:
    """Each triangle's corners rotated cyclically so that the smallest comes first (which
    keeps its orientation), flattened with its extra value; rows sorted."""
    rows = []
    for triangle, value in zip(corners, extra, strict=True):
        first = min(range(3), key=lambda i: tuple(triangle[i]))
        rows.append(np.append(np.roll(triangle, -first, axis=0).ravel(), value))
    return _sorted_rows(np.array(rows))


def _tet_rows(corners: np.ndarray) -> np.ndarray:
    """Each tetrahedron's corners sorted, flattened; rows sorted."""
    return _sorted_rows(np.array([_sorted_rows(tet).ravel() for tet in corners]))


def _volumes(corners: np.ndarray) -> np.ndarray:
    a, b, c, d = (corners[:, i] for i in range(4))
    return np.einsum("ij,ij->i", b - a, np.cross(c - a, d - a)) / 6.0


def test_the_completed_wall_surface_is_the_half_domains(meshes):
    quarter, half = meshes
    completed = mirror_surface(_walls(quarter), y_partners(quarter.images))
    expected = _walls(half)
    assert list(completed["body_names"]) == list(expected["body_names"]) == [
        "booster_left", "booster_right", "core"]
    for key in ("body_index", "triangle_pressure_pa"):
        got = _triangle_rows(completed["points_m"][completed["triangles"]], completed[key])
        want = _triangle_rows(expected["points_m"][expected["triangles"]], expected[key])
        assert got.shape == want.shape
        np.testing.assert_allclose(got, want, rtol=1e-14, atol=0.0, err_msg=key)


def test_the_completed_volume_is_the_half_domains_with_the_flow_mirrored(meshes):
    quarter, half = meshes
    U = np.random.default_rng(1).uniform(0.5, 2.0, (len(quarter.tets), 5))
    nodes, tets, completed_U = mirror_volume(quarter.nodes, quarter.tets, U)
    assert np.all(_volumes(nodes[tets]) > 0.0)
    assert np.array_equal(_tet_rows(nodes[tets]), _tet_rows(half.nodes[half.tets]))
    image = completed_U[len(U):]
    np.testing.assert_array_equal(image[:, [0, 1, 3, 4]], U[:, [0, 1, 3, 4]])
    np.testing.assert_array_equal(image[:, 2], -U[:, 2])
