"""The order of a mesh's cells: along the flow, in slabs across it when sweeps share threads.

The implicit sweeps visit cells upstream first (time/lusgs.py, time/block.py); with
`[cfd] sweep_blocks` = B > 1 they visit B slabs parallel to the flow at once
(time/sweep_blocks.py). build_fv_mesh numbers the cells in that same order, block after
block and upstream first inside each, so that a sweep walks the arrays forward: a
sweep that jumps between slabs spread over the streamwise numbering loses to cache
misses most of what a second thread gains (benchmarks/cfd.py).
"""

from __future__ import annotations

import numpy as np


def transverse_axis(centroid: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """The unit direction normal to `direction` along which the centroids spread most."""
    d = direction / np.linalg.norm(direction)
    across = centroid - np.outer(centroid @ d, d)
    across -= across.mean(axis=0)
    values, vectors = np.linalg.eigh(across.T @ across)
    return vectors[:, np.argmax(values)]


def slabs(centroid: np.ndarray, direction: np.ndarray, n_blocks: int) -> np.ndarray:
    """Each cell's slab (M,): n_blocks of equal cell counts along transverse_axis."""
    m = centroid.shape[0]
    block_of = np.zeros(m, np.int64)
    if n_blocks > 1:
        across = np.argsort(centroid @ transverse_axis(centroid, direction), kind="stable")
        block_of[across] = np.arange(m) * n_blocks // m
    return block_of


def sweep_order(centroid: np.ndarray, direction: np.ndarray,
                n_blocks: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(order, block_of, streamwise): the cells block after block, each upstream first
    (stable: ties keep their given order), each cell's block, and the cells in streamwise
    order regardless of blocks; with one block, order is streamwise."""
    streamwise = np.argsort(centroid @ direction, kind="stable").astype(np.int64)
    block_of = slabs(centroid, direction, max(1, min(n_blocks, centroid.shape[0])))
    if n_blocks <= 1:
        return streamwise, block_of, streamwise
    return streamwise[np.argsort(block_of[streamwise], kind="stable")], block_of, streamwise
