"""Where on the bodies the minimum clearance lies: the nearest surface points at a pose.

The recorded clearance (jettison.Clearance) carries the distance, and only sometimes
the points. Here the points come from a second, independent search: a dense sample
of A's surface (body frame, jettison.interface.shapes.surface_samples) is carried
into B's frame, p_B = R_Bᵀ (R_A p_A + x_A − x_B), and the sample with the smallest
signed distance to B is A's nearest point; the same with A and B swapped gives B's.
The best sample is then refined on the side surface in its parameters (s along the
axis from the nose, φ around it) by local grids halved each round, and each point is
named by its station s. Where the minimum is unique the points converge to it; where
it is not (parallel lines of contact) the station is one point of the tied set.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jettison.interface.frames import quat_to_matrix
from jettison.interface.shapes import RevolutionShape, revolution_from_scenario

N_AXIAL = 400
N_AROUND = 96
REFINE = 8  # local rounds: the spacing ends 2^-8 of the sample's


@dataclass(frozen=True)
class NearestPoint:
    body: str
    station_m: float  # distance from the body's nose along its axis
    point_world: np.ndarray  # (3,) m


@dataclass(frozen=True)
class ClosestPoints:
    distance_m: float  # of the dense search (compare with the recorded clearance)
    on_a: NearestPoint
    on_b: NearestPoint

    def describe(self) -> str:
        return "; ".join(f"{p.body} {p.station_m:.2f} m aft of its nose" for p in (self.on_a, self.on_b))


def _side_point(shape: RevolutionShape, e1, e2, s: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Points (k, 3) of the side surface nose + s a + r(s) (cos φ e1 + sin φ e2), body frame."""
    s = np.clip(s, 0.0, shape.length)
    ring = np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2
    return shape.nose_body + s[:, None] * shape.axis_body + shape.radius_at(s)[:, None] * ring


def _frame(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def _one_way(shape_a: RevolutionShape, pose_a, shape_b: RevolutionShape, pose_b):
    """A's surface point nearest to B: (signed distance, point in A's frame). The best
    dense sample, then REFINE rounds of a 5 x 5 grid in (s, φ) about it, halved each
    round (a sample on the base disc is kept as it is)."""
    (xa, ra), (xb, rb) = pose_a, pose_b

    def distance(points_a):
        return shape_b.signed_distance((points_a @ ra.T + (xa - xb)) @ rb)

    samples = shape_a.surface_samples(N_AXIAL, N_AROUND)
    values = distance(samples)
    k = int(np.argmin(values))
    best, point = float(values[k]), samples[k]
    s0 = float((point - shape_a.nose_body) @ shape_a.axis_body)
    radial = point - shape_a.nose_body - s0 * shape_a.axis_body
    if s0 >= shape_a.length - 1e-12 and np.linalg.norm(radial) < shape_a.base_radius - 1e-12:
        return best, point  # inside the base disc's rim
    e1, e2 = _frame(shape_a.axis_body)
    phi0 = float(np.arctan2(radial @ e2, radial @ e1))
    ds, dphi = shape_a.length / N_AXIAL, 2.0 * np.pi / N_AROUND
    offsets = np.linspace(-1.0, 1.0, 5)
    grid_s, grid_phi = (g.ravel() for g in np.meshgrid(offsets, offsets, indexing="ij"))
    for _ in range(REFINE):
        candidates = _side_point(shape_a, e1, e2, s0 + ds * grid_s, phi0 + dphi * grid_phi)
        values = distance(candidates)
        k = int(np.argmin(values))
        if values[k] < best:
            best, point = float(values[k]), candidates[k]
            s0, phi0 = float(np.clip(s0 + ds * grid_s[k], 0.0, shape_a.length)), phi0 + dphi * grid_phi[k]
        ds, dphi = ds / 2.0, dphi / 2.0
    return best, point


def closest_points(scenario: dict, names: tuple[str, str], poses: dict) -> ClosestPoints | None:
    """Nearest points of bodies `names` at `poses` ({body: (x_world, q_wxyz)}); None when
    either body is not a body of revolution."""
    shapes, frames = [], []
    for name in names:
        body = scenario["bodies"][name]
        shape = body.get("shape") or {}
        if shape.get("kind") != "revolution":
            return None
        shapes.append(revolution_from_scenario(shape, body["cm_world"]))
        x, q = poses[name]
        frames.append((np.asarray(x, float), quat_to_matrix(np.asarray(q, float))))
    points = []
    for i, j in ((0, 1), (1, 0)):
        distance, p_body = _one_way(shapes[i], frames[i], shapes[j], frames[j])
        station = float((p_body - shapes[i].nose_body) @ shapes[i].axis_body)
        world = frames[i][1] @ p_body + frames[i][0]
        points.append((distance, NearestPoint(names[i], station, world)))
    return ClosestPoints(min(points[0][0], points[1][0]), points[0][1], points[1][1])
