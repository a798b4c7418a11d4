"""Body shapes as the scenario gives them: bodies of revolution built from segments.

A shape is described in its body's own frame at t = 0 (the scenario gives the nose
and axis in world; at t = 0 the body frame is parallel to world with its origin at
the CM). A revolution shape is a meridian profile r(s), s being the distance from
the nose along the axis, closed by a flat base at s = length.

Only numpy is used here, so that a solver author's environment stays small.

Segment kinds (scenario key `kind`):
- `cone`: a frustum, `length`, `radius_start`, `radius_end` (a nose cone has
  radius_start = 0; a flare has radius_end > radius_start).
- `cylinder`: `length`, `radius`.
- `ogive`: a tangent ogive nose, `length`, `radius_end` (its base radius); it
  starts from a point and meets the next segment tangentially.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

OGIVE_PROFILE_POINTS = 33


@dataclass(frozen=True)
class RevolutionShape:
    """A body of revolution: nose point and unit axis in the body frame, profile (s, r)."""

    nose_body: np.ndarray  # (3,) m, nose point in the body frame
    axis_body: np.ndarray  # (3,) unit axis from nose toward base, body frame
    profile_s: np.ndarray  # (n,) m, axial stations from the nose, increasing
    profile_r: np.ndarray  # (n,) m, radius at each station

    @property
    def length(self) -> float:
        return float(self.profile_s[-1])

    @property
    def base_radius(self) -> float:
        return float(self.profile_r[-1])

    def radius_at(self, s: np.ndarray | float) -> np.ndarray:
        """Radius of the surface at axial station s (0 outside the body)."""
        return np.interp(s, self.profile_s, self.profile_r, left=0.0, right=0.0)

    def meridian_polyline(self) -> np.ndarray:
        """Closed meridian outline (s, r) from the nose to the axis at the base, (n, 2)."""
        outline = np.column_stack([self.profile_s, self.profile_r])
        if self.base_radius > 0.0:
            outline = np.vstack([outline, [self.length, 0.0]])
        return outline

    def volume(self) -> float:
        """Exact volume of the piecewise-linear profile (sum of frustums), m³."""
        s, r = self.profile_s, self.profile_r
        ds = np.diff(s)
        return float(np.pi / 3.0 * np.sum(ds * (r[:-1] ** 2 + r[:-1] * r[1:] + r[1:] ** 2)))

    def to_axial(self, points_body: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Axial station s and distance rho from the axis of body-frame points (n, 3)."""
        rel = np.atleast_2d(points_body) - self.nose_body
        s = rel @ self.axis_body
        radial = rel - np.outer(s, self.axis_body)
        return s, np.linalg.norm(radial, axis=1)

    def signed_distance(self, points_body: np.ndarray) -> np.ndarray:
        """Signed distance from body-frame points to the surface (negative inside), m.

        Exact for a body of revolution: the nearest surface point lies in the
        meridian half-plane through the point, so the problem is 2D in (s, rho).
        """
        s, rho = self.to_axial(points_body)
        q = np.column_stack([s, rho])
        outline = self.meridian_polyline()
        a, b = outline[:-1], outline[1:]
        distance = _distance_to_segments(q, a, b)
        inside = (s > 0.0) & (s < self.length) & (rho < self.radius_at(s))
        return np.where(inside, -distance, distance)

    def surface_samples(self, n_axial: int = 200, n_around: int = 48) -> np.ndarray:
        """Points on the surface (body frame), for clearance searches, (m, 3)."""
        s = np.unique(np.concatenate([np.linspace(0.0, self.length, n_axial), self.profile_s]))
        r = self.radius_at(s)
        r[-1] = self.base_radius
        phi = np.linspace(0.0, 2.0 * np.pi, n_around, endpoint=False)
        e1, e2 = _perpendicular_pair(self.axis_body)
        ring = np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2
        side = (self.nose_body + s[:, None, None] * self.axis_body + r[:, None, None] * ring)
        base_rho = np.linspace(0.0, self.base_radius, 8)[:-1]
        base = (self.nose_body + self.length * self.axis_body
                + base_rho[:, None, None] * ring)
        return np.vstack([side.reshape(-1, 3), base.reshape(-1, 3)])


def _distance_to_segments(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from each 2D point q (n, 2) to the nearest of segments a->b (m, 2)."""
    ab = b - a
    length2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    t = np.einsum("nij,ij->ni", q[:, None, :] - a[None], ab) / length2
    t = np.clip(t, 0.0, 1.0)
    nearest = a[None] + t[..., None] * ab[None]
    return np.min(np.linalg.norm(q[:, None, :] - nearest, axis=2), axis=1)


def _perpendicular_pair(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def _segment_profile(segment: dict, s0: float, r0: float) -> tuple[np.ndarray, np.ndarray]:
    """Stations and radii of one segment after s0 (its start point excluded)."""
    kind, length = segment["kind"], float(segment["length"])
    if kind == "cylinder":
        return np.array([s0 + length]), np.array([float(segment["radius"])])
    if kind == "cone":
        return np.array([s0 + length]), np.array([float(segment["radius_end"])])
    if kind == "ogive":
        radius = float(segment["radius_end"])
        # Tangent ogive: circle of radius rho_o through the nose, tangent at the base.
        rho_o = (radius**2 + length**2) / (2.0 * radius)
        x = np.linspace(0.0, length, OGIVE_PROFILE_POINTS)[1:]
        r = np.sqrt(rho_o**2 - (length - x) ** 2) + radius - rho_o
        return s0 + x, r0 + np.maximum(r, 0.0)
    raise ValueError(f"unknown segment kind {kind!r} (known: cone, cylinder, ogive)")


def segment_start_radius(segment: dict, previous_radius: float) -> float:
    """A cone may start with its own radius (a step); other segments continue."""
    if segment["kind"] == "cone":
        return float(segment.get("radius_start", previous_radius))
    return previous_radius


def revolution_from_scenario(shape: dict, cm_world: np.ndarray) -> RevolutionShape:
    """Build a RevolutionShape from a scenario `shape` table and the body's CM (world, t=0)."""
    axis = np.asarray(shape["axis_world"], dtype=float)
    axis = axis / np.linalg.norm(axis)
    s_list, r_list = [0.0], [0.0]
    for segment in shape["segments"]:
        start = segment_start_radius(segment, r_list[-1])
        if start != r_list[-1]:
            s_list.append(s_list[-1])
            r_list.append(start)
        s_new, r_new = _segment_profile(segment, s_list[-1], 0.0)
        s_list += list(s_new)
        r_list += list(r_new)
    nose_body = np.asarray(shape["nose_world"], dtype=float) - np.asarray(cm_world, dtype=float)
    return RevolutionShape(nose_body, axis, np.array(s_list), np.array(r_list))
