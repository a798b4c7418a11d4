"""Geometric identities of a closed, outward-oriented boundary (for tests and the solver).

For triangles (a, b, c) with normals pointing out of the fluid:
- area vector      S_f = (b - a) x (c - a) / 2; a closed surface has sum S_f = 0;
- enclosed volume  V = sum_f (a - o) . ((b - o) x (c - o)) / 6 (divergence theorem,
  any origin o; the box centre keeps round-off small).
"""

from __future__ import annotations

import numpy as np


def area_vectors(nodes: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area vector (m², along the face normal) of each triangle, (F, 3)."""
    a, b, c = nodes[faces[:, 0]], nodes[faces[:, 1]], nodes[faces[:, 2]]
    return 0.5 * np.cross(b - a, c - a)


def enclosed_volume(nodes: np.ndarray, faces: np.ndarray) -> float:
    """Volume (m³) enclosed by a closed, outward-oriented triangle surface."""
    origin = 0.5 * (nodes.min(axis=0) + nodes.max(axis=0))
    a, b, c = (nodes[faces[:, k]] - origin for k in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def faceting_volume_bound(points_body: np.ndarray, shape) -> float:
    """Upper bound (m³) of the volume that inscribed wall triangles miss of a convex
    body of revolution; `points_body` (F, 3, 3) are the triangles in the body frame.

    Each triangle's nodes lie on the surface, so the triangle lies inside the body and
    misses at most its area times the chord sagitta delta = r - sqrt(r² - h²/4)
    (circle of radius r, chord h), h being its longest edge and r the largest distance
    of its nodes from the axis (delta grows like h²/r, and on a cone r grows toward the
    larger end). Flat triangles (the base) miss nothing. A circumferential chord
    misses exactly 2/3 A delta, so the bound is about 1.5x the expected deficit,
    which is a priori (2/3) A_wall h_wall² / (8 r).
    """
    s, rho = shape.to_axial(points_body.reshape(-1, 3))
    s, rho = s.reshape(-1, 3), rho.reshape(-1, 3)
    edges = np.linalg.norm(points_body - np.roll(points_body, 1, axis=1), axis=2).max(axis=1)
    r = rho.max(axis=1)
    sagitta = r - np.sqrt(np.maximum(r**2 - edges**2 / 4.0, 0.0))
    flat = np.ptp(s, axis=1) < 1e-9
    area = 0.5 * np.linalg.norm(np.cross(points_body[:, 1] - points_body[:, 0],
                                         points_body[:, 2] - points_body[:, 0]), axis=1)
    return float(np.sum(np.where(flat, 0.0, area * sagitta)))
