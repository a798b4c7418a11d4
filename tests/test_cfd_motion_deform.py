"""Mesh deformation by blended rigid motions (motion/deform.py).

References: the rigid motion itself (wall nodes and nodes within the rigid radius
must follow it to round-off), the fixed far field (nodes there and beyond the outer
radius must not move at all), the cubic falloff's closed form (values and zero slope
at both radii), and the two-wall share d_c / (d_b + d_c) (a linear ramp across a gap).
"""

import numpy as np
import pytest

from jettison.services.cfd.errors import CfdInputError
from jettison.services.cfd.mesh.boxmesh import box_mesh, carve
from jettison.services.cfd.mesh.raw import Patch
from jettison.services.cfd.motion.deform import (
    BlendingRadii,
    RigidBlendDeformation,
    blending_weights,
    falloff,
)
from jettison.services.cfd.motion.rigid import RigidMotion
from jettison.services.cfd.motion.watch import mesh_health

SIDES = ("xmin", "xmax", "ymin", "ymax", "zmax")


def _yaw(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.fixture(scope="module")
def cube_on_plane():
    """A 4 m box, z >= 0 half (zmin a symmetry plane), minus a 0.8 m cube standing on it."""
    patches = {side: Patch(side, "farfield") for side in SIDES}
    raw = box_mesh((20, 20, 10), lengths=(4.0, 4.0, 2.0), patches=patches, jitter=0.15, seed=5)
    centre = raw.nodes[raw.tets].mean(axis=1)
    hole = np.all(np.abs(centre[:, :2] - 2.0) < 0.4, axis=1) & (centre[:, 2] < 0.4)
    return carve(raw, hole, Patch("cube", "wall", body="cube"))


def test_falloff_is_c1_cubic():
    """f = 1 up to r0, 0 from r1, 1 - 3s^2 + 2s^3 between, with zero slope at both radii."""
    radii = BlendingRadii(0.5, 2.5)
    d = np.array([0.0, 0.5, 1.5, 2.5, 3.0])
    assert np.allclose(falloff(d, radii), [1.0, 1.0, 0.5, 0.0, 0.0], atol=1e-15)
    h = 1e-6
    for r in (0.5, 2.5):
        slope = (falloff(np.array([r + h]), radii) - falloff(np.array([r - h]), radii)) / (2 * h)
        assert abs(slope[0]) < 1e-5  # 1.5 h / (r1 - r0)^2 = 4e-7 for C1; a linear ramp (kink) 0.25 / m


def test_two_walls_share_linearly():
    """Inside both rigid zones, lambda_b = d_c / (d_b + d_c): the gap ramp (exact)."""
    radii = BlendingRadii(0.3, 4.0)
    d = np.array([[0.02, 0.03], [0.0, 0.05], [0.01, 10.0]])
    w = blending_weights(d, radii)
    assert np.allclose(w[0], [0.6, 0.4], rtol=1e-12)
    assert np.allclose(w[1], [1.0, 0.0], atol=1e-9)
    assert np.allclose(w[2], [1.0, 0.0], atol=1e-15)  # beyond r1 the other body has no say


def test_walls_rigid_far_field_fixed_symmetry_kept(cube_on_plane):
    """Yaw 5 deg about z and a shift in the plane z = 0: walls follow the rigid motion,
    nodes within r0 (and clear of the far-field ramp) too, the far field and nodes
    beyond r1 do not move, symmetry nodes stay on z = 0, and no cell inverts."""
    raw = cube_on_plane
    radii = BlendingRadii(0.3, 1.2)
    deform = RigidBlendDeformation(raw, radii)
    cm = np.array([2.0, 2.0, 0.2])
    motion = RigidMotion(_yaw(np.radians(5.0)), cm, cm + [0.05, -0.03, 0.0])
    x = deform.node_positions({"cube": motion})
    rigid = motion.apply(raw.nodes)
    wall = deform.wall_nodes["cube"]
    assert np.abs(x[wall] - rigid[wall]).max() <= 1e-14 * 4.0
    clear = deform.farfield_distance > deform.farfield_radius_m
    near = (deform.distance[:, 0] <= radii.rigid_radius_m) & clear
    assert near.sum() > 50
    assert np.abs(x[near] - rigid[near]).max() <= 1e-14 * 4.0
    far = deform.distance[:, 0] >= radii.outer_radius_m
    assert np.array_equal(x[far], raw.nodes[far])
    assert np.array_equal(x[deform.farfield_nodes], raw.nodes[deform.farfield_nodes])
    on_plane = deform.symmetry[0][1]
    assert np.all(x[on_plane, 2] == 0.0)
    assert mesh_health(x, raw.tets).inverted == 0


def test_motion_off_the_symmetry_plane_is_refused(cube_on_plane):
    """A body on the plane z = 0 that pitches would leave it: the half domain is invalid."""
    deform = RigidBlendDeformation(cube_on_plane, BlendingRadii(0.3, 1.2))
    cm = np.array([2.0, 2.0, 0.2])
    pitch = _yaw(0.01)[[0, 2, 1]][:, [0, 2, 1]]  # a rotation about y
    with pytest.raises(CfdInputError, match="symmetry plane"):
        deform.node_positions({"cube": RigidMotion(pitch, cm, cm)})


def test_bad_inputs_are_named(cube_on_plane):
    with pytest.raises(CfdInputError, match="rigid_radius_m"):
        BlendingRadii(2.0, 1.0)
    deform = RigidBlendDeformation(cube_on_plane, BlendingRadii(0.3, 1.2))
    with pytest.raises(CfdInputError, match="unknown bodies"):
        deform.node_positions({"rocket": RigidMotion.identity([0.0, 0.0, 0.0])})
    with pytest.raises(CfdInputError, match="rotation"):
        RigidMotion(np.diag([1.0, 1.0, -1.0]), np.zeros(3), np.zeros(3))


def test_from_poses_matches_the_pose_change():
    """from_poses((c0, q0), (c1, q1)) maps the reference body points onto the current ones."""
    q0 = np.array([np.cos(0.1), 0.0, 0.0, np.sin(0.1)])  # (w, x, y, z): 0.2 rad about z
    q1 = np.array([np.cos(0.25), 0.0, np.sin(0.25), 0.0])  # 0.5 rad about y
    c0, c1 = np.array([1.0, 2.0, 3.0]), np.array([1.5, 1.0, 3.2])
    body_points = np.array([[0.3, -0.2, 0.1], [1.0, 0.0, 0.0]])
    ref = body_points @ _yaw(0.2).T + c0
    c, s = np.cos(0.5), np.sin(0.5)
    now = body_points @ np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]).T + c1
    motion = RigidMotion.from_poses((c0, q0), (c1, q1))
    assert np.allclose(motion.apply(ref), now, atol=1e-14)
