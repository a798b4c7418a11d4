"""Fluid volume of the generated mesh against exact geometry (standard case, half domain)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from jettison.interface.shapes import revolution_from_scenario
from jettison.scenario import load_scenario
from jettison.services.cfd.mesh.checks import enclosed_volume, faceting_volume_bound
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.mesh.quality import tet_volumes
from jettison.services.cfd.settings import MeshSettings

CONFIG = Path(__file__).resolve().parents[1] / "config"
STANDARD = CONFIG / "standard.toml"  # the quarter domain y >= 0, z >= 0
HALF_DOMAIN = CONFIG / "verification" / "half-domain.toml"  # z >= 0
AXIS = {"x": 0, "y": 1, "z": 2}


def mesh_keys(**keys) -> dict:
    """A [cfd] table as the scenario loader completes it: the mesh's declared defaults
    (services/cfd/settings.py, MeshSettings) with the test's keys."""
    return {**dataclasses.asdict(MeshSettings()), **keys}


@pytest.fixture(scope="module", params=[(STANDARD, "draft"), (STANDARD, "coarse"), (HALF_DOMAIN, "draft")],
                ids=["quarter-draft", "quarter-coarse", "half-draft"])
def meshed(request):
    path, preset = request.param
    scenario = load_scenario(path)
    return scenario, generate_mesh(scenario, preset=preset)


def share_in_domain(table: dict, planes: list[str]) -> float:
    """The share of a body's volume on the kept side (coordinate >= 0) of every plane:
    a body whose axis lies in a plane is halved by it, one wholly beyond it left out."""
    share = 1.0
    for plane in planes:
        c = table["cm_world"][AXIS[plane]]
        share *= 0.5 if c == 0.0 else float(c > 0.0)
    return share


def faceting_bound(mesh, scenario, body: str) -> float:
    """Bound of the volume the body's inscribed wall triangles miss (checks.py states
    the estimate: area x chord sagitta; a priori ~(2/3) A_wall h_wall²/(8 r), 0.6 m³
    on `draft`)."""
    table = scenario["bodies"][body]
    shape = revolution_from_scenario(table["shape"], table["cm_world"])
    faces = mesh.boundary_faces[mesh.boundary_patch == mesh.patch_index(body)]
    return faceting_volume_bound(mesh.nodes[faces] - np.asarray(table["cm_world"]), shape)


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


def test_fluid_volume_is_the_reduced_box_minus_the_reduced_bodies(meshed):
    """Reference: the box's volume on the kept side of the symmetry planes (z >= 0, and
    y >= 0 on the quarter) minus each body's exact volume (RevolutionShape.volume(),
    exact for the piecewise-linear profile) times its share on that side: every axis
    lies in z = 0, the core's in y = 0 too, the right booster beyond y = 0 and the left
    one out of the quarter. The meshed bodies are inscribed polyhedra, hence the mesh's
    fluid volume is larger by 0 .. the faceting bound."""
    scenario, mesh = meshed
    planes = scenario["cfd"]["symmetry"]
    lower, upper = (np.array(mesh.info["farfield"][k]) for k in ("lower_m", "upper_m"))
    assert all(lower[AXIS[plane]] == 0.0 for plane in planes)
    exact = np.prod(upper - lower)
    bound = 0.0
    for name, table in scenario["bodies"].items():
        share = share_in_domain(table, planes)
        exact -= share * revolution_from_scenario(table["shape"], table["cm_world"]).volume()
        if share > 0.0:
            bound += faceting_bound(mesh, scenario, name)
    excess = tet_volumes(mesh.nodes, mesh.tets).sum() - exact
    assert -1e-9 * exact <= excess <= bound
    assert bound < 1e-4 * exact  # the bound itself is small: the check has teeth


def test_ogive_flare_and_step_profile_volume():
    """Reference: RevolutionShape.volume() (sum of frustums, exact for the piecewise-
    linear profile: the ogive is 32 straight stations) of a body with every segment
    kind: ogive nose, cylinder, flare, a step down to a smaller cone (annular face).
    Every triangle lies in the convex frustum of its face, so the mesh's body misses
    0 .. the faceting bound (checks.py); half of it is meshed (axis in z = 0)."""
    segments = [
        {"kind": "ogive", "length": 1.5, "radius_end": 0.4},
        {"kind": "cylinder", "length": 2.0, "radius": 0.4},
        {"kind": "cone", "length": 0.5, "radius_start": 0.4, "radius_end": 0.55},
        {"kind": "cone", "length": 1.0, "radius_start": 0.3, "radius_end": 0.25},
    ]
    table = {"cm_world": [2.5, 0.0, 0.0],
             "shape": {"kind": "revolution", "nose_world": [0.0, 0.0, 0.0],
                       "axis_world": [1.0, 0.0, 0.0], "segments": segments}}
    scenario = {"flow": {"mach": 1.6}, "bodies": {"rocket": table},
                "cfd": mesh_keys(symmetry=["z"], farfield_upstream=1.0, farfield_downstream=1.0,
                                 farfield_lateral=1.5)}
    mesh = generate_mesh(scenario, "draft")
    lower, upper = (np.array(mesh.info["farfield"][k]) for k in ("lower_m", "upper_m"))
    shape = revolution_from_scenario(table["shape"], table["cm_world"])
    exact = np.prod(upper - lower) - 0.5 * shape.volume()
    excess = tet_volumes(mesh.nodes, mesh.tets).sum() - exact
    bound = faceting_bound(mesh, scenario, "rocket")
    assert -1e-9 * exact <= excess <= bound
