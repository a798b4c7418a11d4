"""Sequential sweeps shared by threads, bit for bit: each thread takes a share of the cells.

A Gauss–Seidel sweep visits cells upstream first, and cell i reads the new values of
its neighbours earlier in the streamwise order (rank): that order is a partial order,
not a chain, so cells whose earlier neighbours are done can be swept at once. Here
each of T threads sweeps its own share of the cells in rank order and, before a cell,
waits only for the earlier neighbours that lie in another share, until that share's
thread has published them (point-to-point synchronisation; threads/gate.py). Every
cell then reads exactly the values it reads in the sequential sweep, so the result is
the sequential sweep's to the last bit on any number of threads, and the shares only
decide how well the threads keep pace.

The shares: the streamwise order in runs of BIN_CELLS, each run cut into T equal parts
along the transverse axis the cells spread most along (mesh/cell_order.py), so that a
share's neighbours in other shares lie on one cut, and each thread meets as many cells
as the others in every stretch of the flow (a thread ahead waits for the others).
A share's new values are stored in its own slots (`slot`: share after share, each in
rank order), so that two threads never write to one cache line.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
from numba import njit, prange

from ..mesh.cell_order import transverse_axis
from ..threads.atomics import load_acquire
from ..threads.gate import (
    ENTER_SPINS,
    PARALLEL,
    PROGRESS_STRIDE,
    SOLO,
    enter,
    new_gate,
    new_progress,
    publish,
    wait_until,
)

BIN_CELLS = 2048
PUBLISH_EVERY = 64  # cells a thread sweeps between publications of its progress
RETIME_EVERY = 256  # sweeps between the timings of both ways (SharedSweepWork.sweep)


@dataclass(frozen=True)
class SweepShares:
    cells: np.ndarray  # (M,) share after share, each in rank order
    start: np.ndarray  # (T + 1,) share t is cells[start[t]:start[t + 1]]
    slot: np.ndarray  # (M,) where each cell's values sit in a slot-ordered array: cells[slot[i]] = i
    share_of: np.ndarray  # (M,)
    rank: np.ndarray  # (M,) each cell's place in the streamwise order
    streamwise: np.ndarray  # (M,) the cells in rank order (the sweep of one thread alone)

    @property
    def n_shares(self) -> int:
        return self.start.shape[0] - 1


def sweep_shares(cell_centroid: np.ndarray, direction: np.ndarray, n_shares: int) -> SweepShares:
    """T = n_shares shares of the cells for sweeps along `direction` (world, the free
    stream's); see the module doc."""
    m = cell_centroid.shape[0]
    n_shares = max(1, min(n_shares, m))
    streamwise = np.argsort(cell_centroid @ direction, kind="stable").astype(np.int64)
    share_of = np.zeros(m, np.int64)
    if n_shares > 1:
        across = cell_centroid @ transverse_axis(cell_centroid, direction)
        for first in range(0, m, BIN_CELLS):
            run = streamwise[first:first + BIN_CELLS]
            share_of[run[np.argsort(across[run], kind="stable")]] = np.arange(run.size) * n_shares // run.size
    return shares_of(share_of, n_shares, streamwise)


def shares_of(share_of: np.ndarray, n_shares: int, streamwise: np.ndarray) -> SweepShares:
    """The shares given each cell's share (any partition gives the sequential sweep's
    bits; sweep_shares' keeps the threads in pace) and the cells in streamwise order."""
    m = share_of.shape[0]
    rank = np.empty(m, np.int64)
    rank[streamwise] = np.arange(m)
    cells = streamwise[np.argsort(share_of[streamwise], kind="stable")]
    slot = np.empty(m, np.int64)
    slot[cells] = np.arange(m)
    start = np.searchsorted(share_of[cells], np.arange(n_shares + 1)).astype(np.int64)
    return SweepShares(cells, start, slot, share_of, rank, streamwise)


class SharedSweepWork:
    """What one mesh's shared sweeps need: the shares, one per thread at construction,
    the gate and progress counters the threads meet at, the update in slot order, and
    which way is faster here (`sweep`)."""

    def __init__(self, cell_centroid: np.ndarray, direction: np.ndarray):
        self.shares = sweep_shares(cell_centroid, direction, numba.get_num_threads())
        self.gate = new_gate()
        self.progress = new_progress(self.shares.n_shares)
        self.dU_slots = np.zeros((cell_centroid.shape[0], 5))
        self.sweeps = 0
        self.seconds = {False: 0.0, True: 0.0}  # the last timing of each way: shared, alone

    def sweep(self, run: Callable[[bool], None]) -> None:
        """run(alone): one sweep, shared by the threads or by one alone (the same bits).
        Alone where there are fewer threads now than shares; otherwise both ways are
        timed (the second and third of every RETIME_EVERY sweeps) and the faster is
        taken until the next timing: where the threads share their cores with other work (more threads than
        free cores), a thread that waits for a partner off its core can make the shared
        sweep many times slower than one thread's (13x measured, 4 threads on 2 cores)."""
        if numba.get_num_threads() < self.shares.n_shares:
            run(True)
            return
        phase = self.sweeps % RETIME_EVERY
        self.sweeps += 1
        if phase == 0 or phase > 2:  # phase 0 untimed: the first sweep may compile
            run(self.seconds[True] < self.seconds[False])
            return
        alone = phase == 2
        started = time.perf_counter()
        run(alone)
        self.seconds[alone] = time.perf_counter() - started


@njit(cache=True, parallel=True)
def from_slots(values_in_slots, slot, out):
    """out[i] = values_in_slots[slot[i]] per cell, in parallel."""
    for c in prange(out.shape[0]):
        for v in range(out.shape[1]):
            out[c, v] = values_in_slots[slot[c], v]


@njit(cache=True, inline="always")
def begin_pass(gate, progress):
    """Zero the gate and the progress counters before a pass's parallel loop."""
    gate[:] = 0
    progress[:] = 0


@njit(cache=True, inline="always")
def parties(alone, start):
    """How many iterations the parallel loop of a shared sweep has."""
    return 1 if alone else start.shape[0] - 1


@njit(cache=True, inline="always")
def take_part(s, alone, gate, start, n_cells):
    """(share, cells to sweep) for iteration s of that loop, past the gate: (s, its
    share's size) when the threads go on together, (-1, n_cells) for the one that sweeps
    alone, (-1, 0) for one that stands by (threads/gate.py)."""
    role = SOLO if alone else enter(gate, parties(alone, start), ENTER_SPINS)
    if role == PARALLEL:
        return np.int64(s), start[s + 1] - start[s]
    return np.int64(-1), np.int64(n_cells if role == SOLO else 0)


@njit(cache=True, inline="always")
def sweep_cell(n, forward, role_share, start, cells, streamwise, slot):
    """(cell, its slot) of the n-th cell a thread sweeps: of its share (role_share >= 0),
    or of all cells when it sweeps alone (role_share < 0)."""
    if role_share >= 0:
        first, end = start[role_share], start[role_share + 1]
        k = first + n if forward else end - 1 - n
        return cells[k], k
    i = streamwise[n] if forward else streamwise[streamwise.shape[0] - 1 - n]
    return i, slot[i]


@njit(cache=True, inline="always")
def await_neighbour(j, role_share, done, forward, share_of, slot, start, progress, seen):
    """Before a cell of share role_share reads the new value of neighbour j: if j lies
    in another share, wait until that share's thread has published it (seen: the
    counts this thread last saw, so that it reads a counter only when it must). A thread
    about to wait first publishes the `done` cells it has swept, so that no two threads
    ever wait on each other's unpublished cells. role_share < 0: one thread sweeps
    alone, and nothing is waited for."""
    t = share_of[j]
    if role_share < 0 or t == role_share:
        return
    need = slot[j] - start[t] + 1 if forward else start[t + 1] - slot[j]
    if seen[t] < need:
        seen[t] = load_acquire(progress, t * PROGRESS_STRIDE)
    if seen[t] < need:
        publish(progress, role_share, done)
        seen[t] = wait_until(progress, t, need)


@njit(cache=True, inline="always")
def cell_swept(progress, role_share, done, count):
    """After a thread's `done`-th cell of `count`: publish every PUBLISH_EVERY cells and
    the last (a store per cell would pull the counter's cache line away from a thread
    that polls it at every cell)."""
    if role_share >= 0 and (done % PUBLISH_EVERY == 0 or done == count):
        publish(progress, role_share, done)
