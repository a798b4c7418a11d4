"""Threads that wait on each other inside one numba parallel loop.

A prange whose iterations wait for one another deadlocks unless they all run at once;
numba promises that for none of its threading layers (one thread runs iterations in
turn). `enter` is the way in: every iteration checks in, and only when all have
arrived do they go on together (PARALLEL). If they have not within `spins` waits, the
first to give up does the whole job alone (SOLO) and the rest, arriving late or
already waiting, stand by (STANDBY). Either way the job is done once, and a kernel
that gives the same bits both ways (time/shared_sweeps.py) gives them on any machine.

`gate` is an int64 array of GATE_SIZE, zeroed before each parallel loop; `progress`
holds one counter per party, a cache line apart (PROGRESS_STRIDE), zeroed likewise.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .atomics import compare_exchange, fetch_add, load_acquire, spin_pause, store_release, yield_cpu

PARALLEL, SOLO, STANDBY = 0, 1, 2
_UNDECIDED, _ALL_HERE, _ONE_ALONE = 0, 1, 2
_ARRIVED, _STATE = 0, 8  # slots a cache line apart
GATE_SIZE = 16
PROGRESS_STRIDE = 8  # int64s per 64-byte cache line
ENTER_SPINS = 1 << 20  # ~10-50 ms of PAUSEs before one goes alone
YIELD_AFTER = 1 << 12  # PAUSEs (~0.1 ms) before a waiting thread starts to yield its core


def new_gate() -> np.ndarray:
    return np.zeros(GATE_SIZE, np.int64)


def new_progress(parties: int) -> np.ndarray:
    return np.zeros(parties * PROGRESS_STRIDE, np.int64)


@njit(cache=True, inline="always")
def enter(gate, parties, spins):
    """PARALLEL, SOLO or STANDBY for the iteration calling it (see the module doc)."""
    if fetch_add(gate, _ARRIVED, 1) + 1 == parties:
        compare_exchange(gate, _STATE, _UNDECIDED, _ALL_HERE)
    waited = 0
    while load_acquire(gate, _STATE) == _UNDECIDED:
        waited += 1
        if waited >= spins and compare_exchange(gate, _STATE, _UNDECIDED, _ONE_ALONE) == _UNDECIDED:
            return SOLO
        spin_pause()
    return PARALLEL if load_acquire(gate, _STATE) == _ALL_HERE else STANDBY


@njit(cache=True, inline="always")
def publish(progress, party, done):
    """Party `party` has done its first `done` items (its earlier writes go with it)."""
    store_release(progress, party * PROGRESS_STRIDE, done)


@njit(cache=True, inline="always")
def wait_until(progress, party, done):
    """Spin until party `party` has published at least `done` items; returns that count.
    After YIELD_AFTER spins it yields its core at each try: where the partner shares the
    core (more threads than free cores) it then runs instead of waiting for a time slice."""
    seen = load_acquire(progress, party * PROGRESS_STRIDE)
    spins = 0
    while seen < done:
        spins += 1
        if spins > YIELD_AFTER:
            yield_cpu()
        else:
            spin_pause()
        seen = load_acquire(progress, party * PROGRESS_STRIDE)
    return seen
