"""Pose conversions: quaternion (w, x, y, z) -> matrix -> the axis and angle gmsh rotates by."""

from __future__ import annotations

import numpy as np
import pytest

from jettison.services.cfd.mesh.bodies import quaternion_to_matrix
from jettison.services.cfd.mesh.errors import MeshInputError
from jettison.services.cfd.mesh.occ_geometry import rotation_axis_angle


def rodrigues(axis: np.ndarray, angle: float) -> np.ndarray:
    """R = I + sin(a) K + (1 - cos(a)) K², K the cross-product matrix of the unit axis."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def test_quaternion_scalar_first_rotates_x_to_y_about_z():
    """Reference: q = (cos 45, 0, 0, sin 45) is +90 deg about z: e_x -> e_y, e_y -> -e_x."""
    rotation = quaternion_to_matrix([np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)])
    assert np.allclose(rotation @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    assert np.allclose(rotation @ [0, 1, 0], [-1, 0, 0], atol=1e-15)


@pytest.mark.parametrize("seed", range(5))
def test_axis_angle_rebuilds_the_rotation(seed):
    """Reference: Rodrigues' formula from the extracted axis and angle gives the
    matrix back (1e-9: arccos loses digits near 0 and pi), including a 180 deg turn."""
    rng = np.random.default_rng(seed)
    q = rng.normal(size=4)
    rotation = quaternion_to_matrix(q)
    axis, angle = rotation_axis_angle(rotation)
    assert np.allclose(rodrigues(axis, angle), rotation, atol=1e-9)
    half_turn = rodrigues(np.array([0.0, 0.6, 0.8]), np.pi)
    axis, angle = rotation_axis_angle(half_turn)
    assert np.allclose(rodrigues(axis, angle), half_turn, atol=1e-9)


def test_zero_quaternion_is_refused():
    """Reference: a zero quaternion has no rotation; it must be refused, not normalised."""
    with pytest.raises(MeshInputError, match="quaternion"):
        quaternion_to_matrix([0.0, 0.0, 0.0, 0.0])
