"""Loads by part: the wall parts of a generated mesh (mesh/parts.py) and their loads.

References: the geometry of each body of revolution (its profile's stations and the
plane of its base) and the divergence theorem (a uniform pressure on a closed surface
gives no force), not the solver.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jettison.interface import messages
from jettison.scenario import load_scenario
from jettison.services.cfd.euler.loads import integrate_loads
from jettison.services.cfd.mesh.bodies import placed_bodies
from jettison.services.cfd.mesh.finite_volume import WALL, build_fv_mesh
from jettison.services.cfd.mesh.generate import generate_mesh

# The half domain z >= 0: both boosters meshed, each body half of it (the standard
# case's quarter domain meshes the core's quarter and one booster).
STANDARD = Path(__file__).resolve().parents[1] / "config" / "verification" / "half-domain.toml"


@pytest.fixture(scope="module")
def standard():
    scenario = load_scenario(STANDARD)
    return scenario, build_fv_mesh(generate_mesh(scenario, preset="draft"))


def _part_faces(mesh, body, part):
    patch = [i for i, p in enumerate(mesh.patches) if p.kind == "wall" and p.body == body]
    k = mesh.part_names.index(part)
    return np.nonzero(np.isin(mesh.face_patch, patch) & (mesh.face_part == k))[0]


def test_every_wall_face_has_the_part_its_place_on_the_profile_says(standard):
    """Reference: the profile (first segment = nose, 1.5 or 3 m; base plane s = L).
    Each face's centroid lies within the part's stations, base faces in the base plane
    with the normal into the body (-axis); no wall face is left without a part."""
    scenario, mesh = standard
    wall = mesh.face_kind == WALL
    assert np.all(mesh.face_part[wall] >= 0) and np.all(mesh.face_part[~wall] == -1)
    assert set(mesh.part_names) == {"nose", "afterbody", "base"}
    for body in placed_bodies(scenario):
        shape, axis = body.revolution, body.rotation @ body.revolution.axis_body
        stations = {}
        for part in ("nose", "afterbody", "base"):
            faces = _part_faces(mesh, body.name, part)
            s, _ = shape.to_axial(body.to_body(mesh.face_centroid[faces]))
            stations[part] = (s.min(), s.max(), faces)
        tol = 1e-9 * shape.length
        assert stations["nose"][1] <= body.nose_length + tol
        assert stations["afterbody"][0] >= body.nose_length - tol
        assert np.all(np.abs(stations["base"][0:2] - np.array([shape.length] * 2)) < tol)
        base = stations["base"][2]
        assert np.allclose(mesh.face_normal[base] @ axis, -1.0, atol=1e-12)


def test_a_uniform_pressure_loads_the_base_alone_as_its_area_and_the_parts_sum_up(standard):
    """Reference: a uniform gauge pressure dp on the closed whole body gives zero force
    (divergence theorem; the half domain's mirror restores the closed body), while the
    base part alone gets dp * A_base along -axis (n into the body), A_base the faceted
    base's area, twice the meshed half's. The parts sum to the totals, which
    integrate_loads computes as before."""
    scenario, mesh = standard
    dp, p_ref = 250.0, 1000.0
    pressure = np.full(mesh.n_faces, p_ref + dp)
    cms = {b: np.asarray(t["cm_world"], float) for b, t in scenario["bodies"].items()}
    loads = integrate_loads(mesh, pressure, p_ref, cms)
    for body in placed_bodies(scenario):
        load = loads[body.name]
        base = _part_faces(mesh, body.name, "base")
        base_area = 2.0 * mesh.face_area[base].sum()
        scale = dp * base_area
        assert np.abs(load["force"]).max() < 1e-9 * scale
        axis = body.rotation @ body.revolution.axis_body
        assert np.allclose(load["parts"]["base"]["force"], -scale * axis, atol=1e-9 * scale)
        assert set(load["parts"]) == {"nose", "afterbody", "base"}
        for key, size in (("force", scale), ("moment", scale * body.revolution.length)):
            total = sum(np.array(p[key]) for p in load["parts"].values())
            assert np.allclose(total, load[key], rtol=0.0, atol=1e-9 * size)


def test_body_loads_message_carries_parts_and_stays_valid_without_them():
    """Readers check every arrival (interface/messages.py): BodyLoads with `parts` and
    without (an aero table or an older solver) both pass."""
    vec = np.array([1.0, 2.0, 3.0])
    with_parts = messages.make("jettison.BodyLoads", body="b", force_world=vec, moment_world=vec,
                               parts={"base": {"force_world": vec, "moment_world": vec}})
    without = messages.make("jettison.BodyLoads", body="b", force_world=vec, moment_world=vec)
    for body in (with_parts, without):
        message = messages.stamp(body, "run", "cfd", 0, 0.0)
        assert messages.check(messages.decode(messages.encode(message))) is None
