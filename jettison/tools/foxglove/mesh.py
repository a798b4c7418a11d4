"""A body of revolution as a closed triangle mesh in its own (body) frame.

The meridian profile (s_i, r_i) of interface/shapes.py is swept around the axis at
N angles φ_k = 2πk/N: ring i holds nose + s_i a + r_i (cos φ_k e1 + sin φ_k e2).
Neighbouring rings are joined by quads (two triangles each; one where a ring is a
point), and the base is closed by a fan. Faces wind counter-clockwise seen from
outside, so the normals point out. The mesh is the exact solid whose cross
sections are regular N-gons inscribed in the circles: its volume is
    (N / 2π) sin(2π / N) × the body's volume.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jettison.interface.shapes import RevolutionShape

DEFAULT_AROUND = 32


@dataclass(frozen=True)
class TriangleMesh:
    points: np.ndarray  # (m, 3) m, body frame
    triangles: np.ndarray  # (k, 3) indices into points, counter-clockwise from outside

    def volume(self) -> float:
        """Enclosed volume by the divergence theorem: Σ (a · (b × c)) / 6."""
        a, b, c = (self.points[self.triangles[:, i]] for i in range(3))
        return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def _frame(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """e1, e2 with (e1, e2, axis) right-handed, so that sweeping φ turns about +axis."""
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(helper, axis)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(axis, e1)


def revolution_mesh(shape: RevolutionShape, n_around: int = DEFAULT_AROUND) -> TriangleMesh:
    if n_around < 3:
        raise ValueError(f"n_around must be >= 3, got {n_around!r}")
    e1, e2 = _frame(shape.axis_body)
    phi = 2.0 * np.pi * np.arange(n_around) / n_around
    ring_dir = np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2
    points, rings = [], []
    for s, r in zip(shape.profile_s, shape.profile_r, strict=False):
        centre = shape.nose_body + s * shape.axis_body
        start = sum(len(p) for p in points)
        ring = centre[None, :] if r == 0.0 else centre + r * ring_dir
        points.append(ring)
        rings.append(np.arange(start, start + len(ring)))
    if shape.base_radius > 0.0:  # the base's centre closes the fan
        start = sum(len(p) for p in points)
        points.append((shape.nose_body + shape.length * shape.axis_body)[None, :])
        rings.append(np.array([start]))
    triangles = [t for a, b in zip(rings[:-1], rings[1:], strict=False) for t in _join(a, b, n_around)]
    return TriangleMesh(np.vstack(points), np.array(triangles, dtype=np.int64))


def _join(a: np.ndarray, b: np.ndarray, n: int) -> list[tuple[int, int, int]]:
    """Triangles between ring a (nearer the nose) and ring b; a ring of one index is
    a point on the axis. Winding: outward for a sweep about +axis going nose -> base."""
    out = []
    for k in range(n):
        k1 = (k + 1) % n
        a0, a1 = a[k % len(a)], a[k1 % len(a)]
        b0, b1 = b[k % len(b)], b[k1 % len(b)]
        if len(a) > 1:
            out.append((a0, a1, b0) if len(b) == 1 else (a0, a1, b1))
        if len(b) > 1:
            out.append((a0, b1, b0))
    return out
