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
