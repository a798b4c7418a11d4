"""Mesh motion and remesh on the standard case's own mesh (gmsh, draft preset).

References: the boosters' rigid motion (their wall nodes must follow it to round-off),
the fixed core and far field (their nodes must not move), the symmetry plane z = 0
(its nodes must keep z = 0 exactly under the planar separation), the independent
measurement of every deformed mesh (the watch must ask for the remesh before a bad
mesh is used), and the old totals (the transfer to the regenerated mesh must keep
them to round-off).
"""

import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.motion.deform import RigidBlendDeformation
from jettison.services.cfd.motion.rigid import RigidMotion
from jettison.services.cfd.motion.watch import Decision, QualityWatch, mesh_health
from jettison.services.cfd.preprocess import build_fv_mesh
from jettison.services.cfd.remesh.transfer import transfer_solution

ROOT = Path(__file__).resolve().parents[1]
BOOSTERS = {"booster_right": 1.0, "booster_left": -1.0}


@pytest.fixture(scope="module")
def scenario():
    return tomllib.loads((ROOT / "config" / "standard.toml").read_text())


@pytest.fixture(scope="module")
def raw(scenario):
    return generate_mesh(scenario, "draft")


def separation(scenario, s):
    """A fraction s of the boosters' planar motion at 1.1 s: 4.5 m in x, 1.3 m out, 8 deg yaw."""
    out = {}
    for name, side in BOOSTERS.items():
        c0 = np.array(scenario["bodies"][name]["cm_world"], float)
        yaw = np.radians(8.0 * s) * side
        rot = np.array([[np.cos(yaw), -np.sin(yaw), 0.0], [np.sin(yaw), np.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
        out[name] = RigidMotion(rot, c0, c0 + np.array([4.5 * s, 1.3 * s * side, 0.0]))
    return out


def test_boosters_rigid_core_and_far_field_fixed(scenario, raw):
    deform = RigidBlendDeformation(raw)
    motion = separation(scenario, 0.002)
    x = deform.node_positions(motion)
    for name, m in motion.items():
        wall = deform.wall_nodes[name]
        assert np.abs(x[wall] - m.apply(raw.nodes[wall])).max() <= 1e-13 * 20.0
    fixed = np.concatenate([deform.wall_nodes["core"], deform.farfield_nodes])
    assert np.array_equal(x[fixed], raw.nodes[fixed])
    axis, plane = deform.symmetry[0]
    assert axis == 2 and np.all(x[plane, 2] == raw.nodes[plane, 2])
    assert mesh_health(x, raw.tets).inverted == 0


def test_watch_asks_before_any_bad_mesh_then_remesh_conserves(scenario, raw):
    """March the separation linearly in time until the watch asks for a remesh; every
    mesh used up to then is good. Then regenerate at those poses and transfer."""
    deform = RigidBlendDeformation(raw)
    watch = QualityWatch(raw.nodes, raw.tets)
    ds = 0.002
    for n in range(1, 200):
        x = deform.node_positions(separation(scenario, n * ds))
        report = watch.check(x)
        assert report.decision is not Decision.REMESH_BEFORE
        assert report.now.good(watch.quality_limit)
        if report.decision is Decision.REMESH_AFTER:
            break
    assert report.decision is Decision.REMESH_AFTER
    next_mesh = mesh_health(deform.node_positions(separation(scenario, (n + 1) * ds)), raw.tets)
    assert not next_mesh.good(watch.quality_limit)  # linear motion: the prediction was right
    old = build_fv_mesh(replace(raw, nodes=x))
    poses = {}
    for name, m in separation(scenario, n * ds).items():
        yaw = np.arctan2(m.rotation[1, 0], m.rotation[0, 0])
        poses[name] = (m.cm_world, np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]))
    new = build_fv_mesh(generate_mesh(scenario, "draft", poses=poses))
    xc = old.cell_centroid
    rho = 0.0757 * (1.0 + 0.2 * np.tanh(xc[:, 0] - 10.0))
    U_old = np.column_stack([rho, rho * 473.2, 0 * rho, 0 * rho, 4728.9 / 0.4 + 0.5 * rho * 473.2**2])
    U, report = transfer_solution(old, U_old, new)
    assert np.abs(report.relative_error_after).max() <= 1e-12
    assert np.all(U[:, 0] >= rho.min() * (1 - 1e-12)) and np.all(U[:, 0] <= rho.max() * (1 + 1e-12))
    # The two wall facetings differ by O(h^2 / R): the domain volumes agree closely.
    assert abs(report.volume_new_m3 / report.volume_old_m3 - 1.0) < 1e-4
