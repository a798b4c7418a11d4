"""Fluid volume of the generated mesh against exact geometry (standard case, half domain)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from jettison.interface.shapes import revolution_from_scenario
from jettison.services.cfd.mesh.checks import enclosed_volume
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.mesh.quality import tet_volumes

STANDARD = Path(__file__).resolve().parents[1] / "config" / "standard.toml"


def load_standard() -> dict:
    with STANDARD.open("rb") as handle:
        return tomllib.load(handle)


@pytest.fixture(scope="module", params=["draft", "coarse"])
def meshed(request):
    scenario = load_standard()
    return scenario, generate_mesh(scenario, preset=request.param)


def faceting_bound(mesh, scenario, body: str) -> float:
    """Upper bound (m³) of the volume a body's inscribed wall triangles miss.

    Each wall triangle's nodes lie on the body's (convex) surface, so the triangle
    lies inside the body and misses at most its area times the chord sagitta
    delta = r - sqrt(r² - h²/4) (circle of radius r, chord h), with h the longest
    edge and r the largest distance of its nodes from the axis (delta grows with h²/r,
    and on a cone r only grows toward the larger end). Flat faces (the base) miss 0.
    A circumferential chord misses exactly 2/3 of A delta, so the bound is ~1.5x the
    expected error; a priori ~(2/3) A_wall h_wall²/(8 r), 0.6 m³ on `draft`.
    """
    table = scenario["bodies"][body]
    shape = revolution_from_scenario(table["shape"], table["cm_world"])
    faces = mesh.boundary_faces[mesh.boundary_patch == mesh.patch_index(body)]
    points = mesh.nodes[faces] - np.asarray(table["cm_world"])  # t = 0: body = world - CM
    s, rho = shape.to_axial(points.reshape(-1, 3))
    s, rho = s.reshape(-1, 3), rho.reshape(-1, 3)
    edges = np.linalg.norm(points - np.roll(points, 1, axis=1), axis=2).max(axis=1)
    r = rho.max(axis=1)
    sagitta = r - np.sqrt(np.maximum(r**2 - edges**2 / 4.0, 0.0))
    flat = np.ptp(s, axis=1) < 1e-9
    area = 0.5 * np.linalg.norm(np.cross(points[:, 1] - points[:, 0],
                                         points[:, 2] - points[:, 0]), axis=1)
    return float(np.sum(np.where(flat, 0.0, area * sagitta)))


def test_every_tet_has_positive_volume(meshed):
    """Reference: orientation is defined by the sign of the triple product; every
    tet of a valid mesh is non-degenerate, so every volume is > 0 (no tolerance)."""
    _, mesh = meshed
    assert np.all(tet_volumes(mesh.nodes, mesh.tets) > 0.0)


def test_tet_volumes_sum_to_the_volume_the_boundary_encloses(meshed):
    """Second method: the divergence theorem on the outward boundary triangles gives
    the enclosed volume independently of the tets. Both are sums of ~1e5 terms of
    exact geometry, so they agree to round-off (1e-10 relative)."""
    _, mesh = meshed
    by_tets = tet_volumes(mesh.nodes, mesh.tets).sum()
    by_boundary = enclosed_volume(mesh.nodes, mesh.boundary_faces)
    assert by_boundary == pytest.approx(by_tets, rel=1e-10)


def test_fluid_volume_is_half_box_minus_half_bodies(meshed):
    """Reference: half box volume (z >= 0) minus half of each body's exact volume
    (RevolutionShape.volume(), exact for the piecewise-linear profile; every axis lies
    in z = 0, so the plane halves each body). The meshed bodies are inscribed
    polyhedra, hence the mesh's fluid volume is larger by 0 .. the faceting bound."""
    scenario, mesh = meshed
    lower, upper = (np.array(mesh.info["farfield"][k]) for k in ("lower_m", "upper_m"))
    assert lower[2] == 0.0
    exact = np.prod(upper - lower)
    bound = 0.0
    for name, table in scenario["bodies"].items():
        exact -= 0.5 * revolution_from_scenario(table["shape"], table["cm_world"]).volume()
        bound += faceting_bound(mesh, scenario, name)
    excess = tet_volumes(mesh.nodes, mesh.tets).sum() - exact
    assert -1e-9 * exact <= excess <= bound
    assert bound < 1e-4 * exact  # the bound itself is small: the check has teeth
