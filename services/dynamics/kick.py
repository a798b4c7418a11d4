"""The leapfrog-weighted kick that keeps DART's semi-implicit Euler second order.

DART's step v += h a(x); x += h v is leapfrog with the stored velocity read as
v(t - h/2). The kick of step n, of length h_n after a step of length h_prev (0 at
the start), is weighted as leapfrog does:

    kick over step n = (h_prev F_old(t_n) + h_n F_new(t_n)) / 2

F_new is the force set at t_n; F_old is the one that acted just before t_n, which
differs from F_new only where the set jumps at t_n (an event, new coupling loads).
The jump is stated explicitly: the boundary t_n is either `NoJump` (F_old is F_new)
or a `Jump` holding F_old. The kick is returned as (pushes, weight) pairs, each force
to be applied times weight over the step h_n: (h_prev + h_n) / (2 h_n) for one force
set, 1/2 and h_prev / (2 h_n) for F_new and F_old across a jump.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

#: (body, force_world N, point_world m, couple_world N m): one force on one body.
Push = tuple[str, np.ndarray, np.ndarray, np.ndarray]


@dataclass(frozen=True)
class NoJump:
    """The force set does not jump at this step boundary: F_old is F_new."""


@dataclass(frozen=True)
class Jump:
    """The force set jumps at this step boundary; `old` is F_old, the set just before."""

    old: list[Push]


NO_JUMP = NoJump()


class LeapfrogKick:
    """The previous step length and what happens to the force set at the current boundary."""

    def __init__(self) -> None:
        self.h_prev = 0.0  # s; 0 before the first step: half a kick from v(t0)
        self.boundary: NoJump | Jump = NO_JUMP

    def before_change(self, pushes_now: Callable[[], list[Push]], extra: Sequence[Push] = ()) -> None:
        """The force set is about to change at this boundary. F_old is the set before its
        first change here (`pushes_now()` if none yet), plus `extra`: forces that stop here
        without being in the set, such as a released joint's last reaction."""
        old = self.boundary.old if isinstance(self.boundary, Jump) else pushes_now()
        self.boundary = Jump(old + list(extra))

    def weighted(self, new: list[Push], h: float) -> tuple[tuple[list[Push], float], ...]:
        """(pushes, weight) pairs whose sum over a step of length h is the kick."""
        if isinstance(self.boundary, Jump):
            return (new, 0.5), (self.boundary.old, 0.5 * self.h_prev / h)
        return ((new, 0.5 * (1.0 + self.h_prev / h)),)

    def step_stands(self, h: float) -> None:
        """A step of length h was kept: the next boundary starts without a jump."""
        self.h_prev, self.boundary = h, NO_JUMP
