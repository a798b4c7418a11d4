"""Mesh size field: fine at the bodies, finest in narrow gaps between bodies.

With d_i(x) the exact distance from x to body i's surface (for a body of
revolution the nearest surface point lies in the meridian half-plane through x,
so d_i is the 2D distance from (s, rho) to the meridian outline), the size is

    h(x) = min( h_far,
                h_wall + growth * min_i d_i(x),                       (near bodies)
                min_{i<j} max(h_gap, gap_factor * (d_i(x) + d_j(x))) ) (between bodies)

d_i + d_j is the width of the channel between bodies i and j measured through x,
so `gap_factor` = 1/n asks for about n cells across any channel, never finer than
h_gap. The 0.05 m core-booster gap thus gets h_gap cells; far from every pair the
term is inactive. The field is exact for any pose because distances are taken in
each body's frame.

Bodies imported from files (STL/STEP) have no analytic distance; they get gmsh's
sampled Distance field (wall growth only, no gap term), see `occ_geometry`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .bodies import PlacedBody

# Row layout of the per-body table handed to the kernel.
_ROT, _POS, _NOSE, _AXIS, _FIRST, _COUNT = slice(0, 9), slice(9, 12), slice(12, 15), \
    slice(15, 18), 18, 19
_ROW = 20


def pack_revolution_bodies(bodies: list[PlacedBody]) -> tuple[np.ndarray, np.ndarray]:
    """Pose, axis and meridian outline of each revolution body, as kernel arrays."""
    rows, outlines, first = [], [], 0
    for body in bodies:
        if body.revolution is None:
            continue
        outline = body.revolution.meridian_polyline()
        row = np.zeros(_ROW)
        row[_ROT] = body.rotation.ravel()
        row[_POS] = body.position_world
        row[_NOSE] = body.revolution.nose_body
        row[_AXIS] = body.revolution.axis_body
        row[_FIRST], row[_COUNT] = first, len(outline)
        rows.append(row)
        outlines.append(outline)
        first += len(outline)
    table = np.array(rows) if rows else np.zeros((0, _ROW))
    points = np.vstack(outlines) if outlines else np.zeros((0, 2))
    return table, points


@njit(cache=True)
def _segment_distance(qs, qr, a0, a1, b0, b1):
    """Distance in the (s, rho) plane from point q to segment a-b."""
    e0, e1 = b0 - a0, b1 - a1
    length2 = e0 * e0 + e1 * e1
    t = 0.0
    if length2 > 0.0:
        t = min(1.0, max(0.0, ((qs - a0) * e0 + (qr - a1) * e1) / length2))
    d0, d1 = qs - (a0 + t * e0), qr - (a1 + t * e1)
    return np.sqrt(d0 * d0 + d1 * d1)


@njit(cache=True)
def body_distance(x, y, z, row, outline):
    """Unsigned distance (m) from world point (x, y, z) to one revolution body's surface."""
    # Body frame: q = R^T (x - p); then axial station s and distance rho from the axis.
    dx, dy, dz = x - row[9], y - row[10], z - row[11]
    q0 = row[0] * dx + row[3] * dy + row[6] * dz - row[12]
    q1 = row[1] * dx + row[4] * dy + row[7] * dz - row[13]
    q2 = row[2] * dx + row[5] * dy + row[8] * dz - row[14]
    s = q0 * row[15] + q1 * row[16] + q2 * row[17]
    r0, r1, r2 = q0 - s * row[15], q1 - s * row[16], q2 - s * row[17]
    rho = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    first, count = int(row[18]), int(row[19])
    best = np.inf
    for k in range(first, first + count - 1):
        d = _segment_distance(s, rho, outline[k, 0], outline[k, 1],
                              outline[k + 1, 0], outline[k + 1, 1])
        best = min(best, d)
    return best


@njit(cache=True)
def size_at(x, y, z, table, outline, params):
    """Target edge length (m) at a world point; params = (h_wall, h_gap, h_far, growth,
    gap_factor)."""
    h_wall, h_gap, h_far, growth, gap_factor = params[0], params[1], params[2], params[3], \
        params[4]
    n = table.shape[0]
    distances = np.empty(n)
    for i in range(n):
        distances[i] = body_distance(x, y, z, table[i], outline)
    size = h_far
    for i in range(n):
        size = min(size, h_wall + growth * distances[i])
        for j in range(i + 1, n):
            size = min(size, max(h_gap, gap_factor * (distances[i] + distances[j])))
    return size


def make_size_callback(bodies: list[PlacedBody], preset: dict):
    """A gmsh size callback (dim, tag, x, y, z, lc) -> min(lc, h(x))."""
    table, outline = pack_revolution_bodies(bodies)
    params = np.array([preset["h_wall"], preset["h_gap"], preset["h_far"],
                       preset["growth"], preset["gap_factor"]], dtype=float)
    size_at(0.0, 0.0, 0.0, table, outline, params)  # compile before gmsh calls it

    def callback(dim, tag, x, y, z, lc):
        return min(lc, size_at(x, y, z, table, outline, params))

    return callback
