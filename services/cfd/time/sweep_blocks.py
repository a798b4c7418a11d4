"""Blocks of cells that the implicit solvers' Gauss–Seidel sweeps visit in parallel.

A Gauss–Seidel sweep is sequential: every cell takes its upstream neighbours' latest
updates. So that threads can share a sweep, the cells are cut into `sweep_blocks`
slabs parallel to the flow: equal cell counts, slab faces normal to the transverse
direction the cells spread most along (the principal axis of their centroids across
the flow), so that what a cell needs from upstream mostly lies in its own slab. A
thread sweeps whole slabs, each in streamwise order; across a slab face a cell takes
its neighbour's value as it was at the start of the pass (block Jacobi between the
slabs, Gauss–Seidel inside them).

The result depends on the slabs, never on the threads: a run gives the same bits on
any number of cores. One block is the plain sequential sweep, bit for bit, and its
threads share it without changing a bit (shared_sweeps.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ..mesh.cell_order import sweep_order


@dataclass(frozen=True)
class SweepBlocks:
    order: np.ndarray  # (M,) cells, block after block, each block upstream first
    start: np.ndarray  # (B + 1,) block b is order[start[b]:start[b + 1]]
    block_of: np.ndarray  # (M,) each cell's block
    rank: np.ndarray  # (M,) each cell's place in the streamwise order of all cells

    @property
    def n_blocks(self) -> int:
        return self.start.shape[0] - 1


def sweep_blocks(cell_centroid: np.ndarray, direction: np.ndarray, n_blocks: int) -> SweepBlocks:
    """Slabs of equal cell counts across the flow (mesh/cell_order.py, which numbers a
    mesh's cells the same way); direction: the free stream's, world."""
    m = cell_centroid.shape[0]
    n_blocks = max(1, min(n_blocks, m))
    order, block_of, streamwise = sweep_order(cell_centroid, direction, n_blocks)
    rank = np.empty(m, np.int64)
    rank[streamwise] = np.arange(m)
    start = np.searchsorted(block_of[order], np.arange(n_blocks + 1)).astype(np.int64)
    return SweepBlocks(order, start, block_of, rank)


@njit(cache=True, parallel=True)
def copy_or_zero(source, target, zero):
    """target = 0 (zero) or target = source, in parallel: the values a pass starts from."""
    for c in prange(target.shape[0]):
        for v in range(target.shape[1]):
            target[c, v] = 0.0 if zero else source[c, v]
