"""Multilinear interpolation on a regular grid, for one point at a time.

scipy's RegularGridInterpolator costs ~0.2 ms a call, set up for many points at
once; a table-driven run asks it for one point per body per step (2200 calls in the
standard case, a fifth of a Monte Carlo sample's time). Here the point's cell and
its weights along each axis are found once (`cell_of`) and serve both the
interpolation and the question which nodes carry weight (table.infeasible_support).
"""

from __future__ import annotations

from bisect import bisect_right
from itertools import product

import numpy as np


def cell_of(x, axes: list[list[float]]) -> tuple[list[int], list[float]]:
    """The lower node index and the upper node's weight along each axis, for a point
    inside the grid (clamped beforehand): value = (1 - w) * lower + w * upper."""
    lower, weight = [], []
    for value, grid in zip(x, axes, strict=True):
        i = min(max(bisect_right(grid, value) - 1, 0), len(grid) - 2)
        lower.append(i)
        weight.append((value - grid[i]) / (grid[i + 1] - grid[i]))
    return lower, weight


def interpolate(data: np.ndarray, lower: list[int], weight: list[float]) -> np.ndarray:
    """The values (data's trailing axes) at the point of cell_of: the 2^d corners of its
    cell, contracted one axis at a time."""
    block = data[tuple(slice(i, i + 2) for i in lower)]
    for w in weight:
        block = (1.0 - w) * block[0] + w * block[1]
    return block


def weighted_corners(lower: list[int], weight: list[float]) -> list[tuple[int, ...]]:
    """Grid indices of the cell's corners that carry weight, in C order (a point on a face
    or a node leans on fewer than 2^d)."""
    per_axis = [[j for j, w in ((i, 1.0 - wi), (i + 1, wi)) if w > 0.0]
                for i, wi in zip(lower, weight, strict=True)]
    return list(product(*per_axis))
