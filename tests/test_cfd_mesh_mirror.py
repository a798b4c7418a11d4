"""A scenario symmetric about y = 0 gets a mesh symmetric about y = 0 (mesh/mirror.py).

References: the mirror itself (x, y, z) -> (x, -y, z), exact in floating point, and the
closed-surface identity (area vectors of a closed boundary sum to zero); for the flow,
the symmetry of the Euler equations: on a mirror-symmetric mesh with a symmetric free
stream and an update that treats every cell alike (explicit SSP-RK3) the flow stays
symmetric to round-off, so mirror-image bodies get mirror-image loads to round-off.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from jettison.scenario import load_scenario
from jettison.services.cfd.euler.gas import free_stream_from_flow
from jettison.services.cfd.euler.loads import integrate_loads, wall_pressure
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.checks import area_vectors
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.settings import CfdSettings
from jettison.services.cfd.time.steady import SteadySolver

# The half domain z >= 0 (the quarter domain, the standard case's since 25 December, has
# its planes tested in test_cfd_mesh_pose.py and test_cfd_mirror_fields.py).
STANDARD = Path(__file__).resolve().parents[1] / "config" / "verification" / "half-domain.toml"


@pytest.fixture(scope="module")
def standard():
    scenario = load_scenario(STANDARD)
    return scenario, generate_mesh(scenario, preset="draft")


def _rows(points: np.ndarray) -> np.ndarray:
    return points[np.lexsort(points.T[::-1])]


def _wall_triangles(mesh, body: str, flip: bool = False) -> np.ndarray:
    """The wall triangles of `body` (mirrored: y -> -y) in a canonical order: each one's
    corners sorted, then the triangles sorted, as rows of 9 coordinates."""
    faces = mesh.boundary_faces[mesh.boundary_patch == mesh.patch_index(body)]
    corners = mesh.nodes[faces] * (np.array([1.0, -1.0, 1.0]) if flip else 1.0)
    rows = np.array([_rows(triangle).ravel() for triangle in corners])
    return _rows(rows)


def test_the_standard_mesh_is_its_own_mirror_image(standard):
    """Every node's mirror is a node (bit for bit), the left booster's wall triangles are
    the right one's mirrored, the boundary is closed, and no face lies on y = 0."""
    _, mesh = standard
    assert mesh.info["mirrored_y"] and mesh.symmetry_planes == ("z",) and not mesh.images
    assert np.array_equal(_rows(mesh.nodes), _rows(mesh.nodes * [1.0, -1.0, 1.0]))
    assert np.array_equal(_wall_triangles(mesh, "booster_left"),
                          _wall_triangles(mesh, "booster_right", flip=True))
    assert np.array_equal(_wall_triangles(mesh, "core"), _wall_triangles(mesh, "core", flip=True))
    total = area_vectors(mesh.nodes, mesh.boundary_faces).sum(axis=0)
    assert np.all(np.abs(total) < 1e-12 * np.abs(area_vectors(mesh.nodes, mesh.boundary_faces)).sum())
    assert {p.name for p in mesh.patches} == {"core", "booster_right", "booster_left", "farfield",
                                              "symmetry_z"}
    assert np.all(mesh.boundary_part[mesh.boundary_patch == mesh.patch_index("booster_left")] >= 0)


def test_an_asymmetric_pose_or_mirror_y_false_meshes_the_whole_width(standard):
    scenario, _ = standard
    pose = {"booster_right": (np.array([12.5, 1.35, 0.0]), np.array([1.0, 0.0, 0.0, 0.0]))}
    assert not generate_mesh(scenario, "draft", poses=pose).info["mirrored_y"]
    unmirrored = copy.deepcopy(scenario)
    unmirrored["cfd"]["mirror_y"] = False
    assert not generate_mesh(unmirrored, "draft").info["mirrored_y"]


def test_mirror_image_boosters_get_mirror_image_loads_to_round_off(standard):
    """30 SSP-RK3 iterations from the free stream (each cell updated alike, in any
    order): the boosters' axial forces agree and their side forces and yawing moments
    are opposite, to round-off of the loads (1e-9 of their size); the unmirrored mesh
    differs far more (its two sides are meshed independently)."""
    scenario, raw = standard
    differences = []
    for mesh_raw in (raw, _unmirrored(scenario)):
        loads = _explicit_loads(scenario, mesh_raw, iterations=30)
        right, left = loads["booster_right"], loads["booster_left"]
        fr, fl = np.array(right["force"]), np.array(left["force"])
        mr, ml = np.array(right["moment"]), np.array(left["moment"])
        scale = np.abs(fr).max()
        differences.append(max(abs(fr[0] - fl[0]), abs(fr[1] + fl[1]),
                               abs(mr[2] + ml[2]) / 10.0) / scale)
    assert differences[0] < 1e-9, differences
    assert differences[1] > 1e3 * max(differences[0], 1e-15), differences


def _unmirrored(scenario):
    unmirrored = copy.deepcopy(scenario)
    unmirrored["cfd"]["mirror_y"] = False
    return generate_mesh(unmirrored, "draft")


def _explicit_loads(scenario, raw, iterations):
    settings = CfdSettings.from_scenario(scenario).replace(scheme="explicit", iterations=iterations,
                                                          cfl=0.9, residual_drop=20.0)
    free_stream = free_stream_from_flow(scenario["flow"])
    mesh = build_fv_mesh(raw, order_along=free_stream.velocity_world)
    op = SpatialOperator(mesh, free_stream, settings.operator)
    U = np.tile(free_stream.conservative(), (mesh.n_cells, 1))
    SteadySolver(op, settings.steady).solve(U)
    cms = {b: np.asarray(t["cm_world"], float) for b, t in scenario["bodies"].items()}
    return integrate_loads(mesh, wall_pressure(mesh, op.face_flux), free_stream.pressure, cms)
