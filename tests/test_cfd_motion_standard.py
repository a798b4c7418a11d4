"""Mesh motion and remesh on the standard case's own mesh (gmsh, draft preset).

References: the boosters' rigid motion (their wall nodes must follow it to round-off),
the fixed core and far field (their nodes must not move), the symmetry plane z = 0
(its nodes must keep z = 0 exactly under the planar separation), the independent
measurement of every deformed mesh (the watch must ask for the remesh before a bad
mesh is used), and the old totals (the transfer to the regenerated mesh must keep
them to round-off).
"""

from pathlib import Path

import numpy as np
import pytest

from jettison.scenario import load_scenario
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.motion.deform import RigidBlendDeformation
from jettison.services.cfd.motion.moving_mesh import MovingMesh
from jettison.services.cfd.motion.rigid import RigidMotion
from jettison.services.cfd.motion.watch import Decision, mesh_health

ROOT = Path(__file__).resolve().parents[1]
BOOSTERS = {"booster_right": 1.0, "booster_left": -1.0}
DT = 1e-3  # s, the coupling step


@pytest.fixture(scope="module")
def scenario():
    # The half domain z >= 0: both boosters move, each its own way (the standard case
    # quarter domain meshes one of the mirror pair).
    return load_scenario(ROOT / "config" / "verification" / "half-domain.toml")


def separation_poses(scenario, s):
    """A fraction s of the boosters' planar motion at 1.1 s: 4.5 m aft, 1.3 m out, 8 deg
    yaw (outward). Poses: (CM world, quaternion (w, x, y, z))."""
    poses = {}
    for name, side in BOOSTERS.items():
        c0 = np.array(scenario["bodies"][name]["cm_world"], float)
        half_yaw = 0.5 * np.radians(8.0 * s) * side
        poses[name] = (c0 + np.array([4.5 * s, 1.3 * s * side, 0.0]),
                       np.array([np.cos(half_yaw), 0.0, 0.0, np.sin(half_yaw)]))
    return poses


@pytest.fixture(scope="module")
def moving(scenario):
    return MovingMesh(lambda poses, box: generate_mesh(scenario, "draft", poses, box),
                      separation_poses(scenario, 0.0))


def test_boosters_rigid_core_and_far_field_fixed(scenario, moving):
    raw = moving.raw
    deform = RigidBlendDeformation(raw)
    poses0, poses1 = separation_poses(scenario, 0.0), separation_poses(scenario, 0.002)
    motion = {name: RigidMotion.from_poses(poses0[name], poses1[name]) for name in BOOSTERS}
    x = deform.node_positions(motion)
    for name, m in motion.items():
        wall = deform.wall_nodes[name]
        assert np.abs(x[wall] - m.apply(raw.nodes[wall])).max() <= 1e-13 * 20.0
    fixed = np.concatenate([deform.wall_nodes["core"], deform.farfield_nodes])
    assert np.array_equal(x[fixed], raw.nodes[fixed])
    axis, plane = deform.symmetry[0]
    assert axis == 2 and np.all(x[plane, 2] == raw.nodes[plane, 2])
    assert mesh_health(x, raw.tets).inverted == 0


@pytest.mark.slow  # two gmsh meshes and, on a cold Numba cache, the transfer kernels: ~20 s
def test_run_until_remesh_then_restart(scenario, moving):
    """March the separation linearly in time until the watch asks for a remesh (every
    mesh used is good, and the next one would not be); then remesh at those poses:
    the transfer keeps the totals, and the new mesh starts undeformed at them."""
    ds = 0.002
    raw0 = moving.raw
    for n in range(1, 200):
        step = moving.advance(separation_poses(scenario, n * ds), DT)
        assert step.decision is not Decision.REMESH_BEFORE
        assert step.watch.now.good(moving.watch.quality_limit)
        if step.decision is Decision.REMESH_AFTER:
            break
    assert step.decision is Decision.REMESH_AFTER and step.ale.scheme == "bdf2"
    poses_next = separation_poses(scenario, (n + 1) * ds)
    next_nodes = moving.deformation.node_positions(moving.motions(poses_next))
    assert not mesh_health(next_nodes, raw0.tets).good(moving.watch.quality_limit)

    xc = step.ale.mesh.cell_centroid
    rho = 0.0757 * (1.0 + 0.2 * np.tanh(xc[:, 0] - 10.0) + 0.1 * np.tanh(xc[:, 1] + xc[:, 2]))
    U_old = np.column_stack([rho, rho * 473.2, 0 * rho, 0 * rho, 4728.9 / 0.4 + 0.5 * rho * 473.2**2])
    U, report = moving.remesh(U_old)
    assert moving.remeshes == 1 and moving.raw is not raw0
    assert U.shape == (moving.mesh.n_cells, 5)
    assert np.abs(report.relative_error_after).max() <= 1e-12
    assert np.all(U[:, 0] >= rho.min() * (1 - 1e-12)) and np.all(U[:, 0] <= rho.max() * (1 + 1e-12))
    # U was in the solver's cell order and lands in the new mesh's: the profile is where
    # it was. A limited linear transfer errs by at most |grad rho| times about a cell
    # size (the limiter may cut the slope to zero); 3 longest edges is that with margin.
    new_xc = moving.mesh.cell_centroid
    p = moving.mesh.nodes[moving.mesh.tets]
    longest = np.max([np.linalg.norm(p[:, i] - p[:, j], axis=1) for i in range(4) for j in range(i)], axis=0)
    profile = 0.0757 * (1.0 + 0.2 * np.tanh(new_xc[:, 0] - 10.0) + 0.1 * np.tanh(new_xc[:, 1] + new_xc[:, 2]))
    gradient_max = 0.0757 * (0.2 + 0.1 * np.sqrt(2.0))  # kg/m^4
    assert np.all(np.abs(U[:, 0] - profile) <= gradient_max * 3.0 * longest)
    # The two wall facetings differ by O(h^2 / R): the domain volumes agree closely.
    assert abs(report.volume_new_m3 / report.volume_old_m3 - 1.0) < 1e-4
    # Restart: the same poses leave the new mesh as generated; its first step is BDF1.
    again = moving.advance(separation_poses(scenario, n * ds), DT)
    assert np.array_equal(moving.ale.nodes, moving.raw.nodes) and again.ale.scheme == "bdf1"
    assert np.abs(again.ale.face_vgn).max() == 0.0
