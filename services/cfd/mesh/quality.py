"""Tetrahedron volume and shape quality, as Numba kernels over the mesh arrays.

Signed volume:  V = (b - a) . ((c - a) x (d - a)) / 6, positive when (a, b, c, d)
is positively oriented (d on the side of triangle abc toward which (b-a)x(c-a) points).

Mean-ratio quality (Liu & Joe 1994):  q = 12 (3 |V|)^(2/3) / sum of the six squared
edge lengths. q = 1 for a regular tetrahedron, q -> 0 for a flat (sliver, needle,
cap) one, and q is invariant to scaling.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True)
def _edge(nodes, i, j):
    return nodes[j, 0] - nodes[i, 0], nodes[j, 1] - nodes[i, 1], nodes[j, 2] - nodes[i, 2]


@njit(cache=True)
def _six_volume(nodes, a, b, c, d):
    """6 V of tet (a, b, c, d), signed; scalar arithmetic (no temporaries: this runs on
    every tet twice per coupling step, in the quality watch)."""
    u0, u1, u2 = _edge(nodes, a, b)
    v0, v1, v2 = _edge(nodes, a, c)
    w0, w1, w2 = _edge(nodes, a, d)
    return u0 * (v1 * w2 - v2 * w1) - u1 * (v0 * w2 - v2 * w0) + u2 * (v0 * w1 - v1 * w0)


@njit(cache=True, parallel=True)
def tet_volumes(nodes: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """Signed volume (m³) of every tetrahedron, (M,)."""
    out = np.empty(tets.shape[0])
    for k in prange(tets.shape[0]):
        out[k] = _six_volume(nodes, tets[k, 0], tets[k, 1], tets[k, 2], tets[k, 3]) / 6.0
    return out


@njit(cache=True)
def _mean_ratio(nodes, tets, k, volume):
    """Mean-ratio quality of tet k with |V| = volume."""
    edges2 = 0.0
    for i in range(4):
        for j in range(i + 1, 4):
            e0, e1, e2 = _edge(nodes, tets[k, i], tets[k, j])
            edges2 += e0 * e0 + e1 * e1 + e2 * e2
    return 12.0 * (3.0 * volume) ** (2.0 / 3.0) / edges2 if edges2 > 0.0 else 0.0


@njit(cache=True, parallel=True)
def tet_mean_ratio(nodes: np.ndarray, tets: np.ndarray) -> np.ndarray:
    """Mean-ratio quality of every tetrahedron in [0, 1], 1 = regular, (M,)."""
    out = np.empty(tets.shape[0])
    for k in prange(tets.shape[0]):
        volume = abs(_six_volume(nodes, tets[k, 0], tets[k, 1], tets[k, 2], tets[k, 3])) / 6.0
        out[k] = _mean_ratio(nodes, tets, k, volume)
    return out


@njit(cache=True, parallel=True)
def tet_health(nodes: np.ndarray, tets: np.ndarray) -> tuple[float, float, int]:
    """(least mean ratio, least signed volume m³, tets with volume <= 0) in one pass and
    no arrays: what the mesh-motion watch needs of every tet twice per coupling step;
    the same values as the minima of tet_mean_ratio and tet_volumes."""
    quality_min, volume_min, inverted = np.inf, np.inf, 0
    for k in prange(tets.shape[0]):
        volume = _six_volume(nodes, tets[k, 0], tets[k, 1], tets[k, 2], tets[k, 3]) / 6.0
        quality_min = min(quality_min, _mean_ratio(nodes, tets, k, abs(volume)))
        volume_min = min(volume_min, volume)
        inverted += 1 if volume <= 0.0 else 0
    return quality_min, volume_min, inverted


def quality_summary(nodes: np.ndarray, tets: np.ndarray) -> dict:
    """Cell count, volume range and mean-ratio range, for RawMesh.info."""
    volumes = tet_volumes(nodes, tets)
    quality = tet_mean_ratio(nodes, tets)
    return {
        "cells": int(tets.shape[0]),
        "nodes": int(nodes.shape[0]),
        "volume_min_m3": float(volumes.min()),
        "volume_max_m3": float(volumes.max()),
        "volume_total_m3": float(volumes.sum()),
        "quality_min": float(quality.min()),
        "quality_max": float(quality.max()),
        "quality_mean": float(quality.mean()),
        "quality_below_0p1": int(np.count_nonzero(quality < 0.1)),
    }
