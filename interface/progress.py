"""Progress of a long step: what a participant says while it computes.

A step of minutes (the CFD's t = 0 steady flow, in the initial stage) is silence to the
run unless the participant says how it goes. It may publish `jettison.StepProgress` on
`participants/<name>/progress` while it works; the coordinator takes each one as a sign
of life (a stage fails only when a participant still at work has sent nothing for
`[run] step_timeout_s`), and the launcher's progress line shows it.

    watch = IterationProgress(run, "steady flow", iterations_max=2000, target_drop_orders=6.0)
    for it in range(2000):
        ...
        watch(it, residual_drop)          # publishes at most every EVERY_S

Publish from the loop that does the work, not from a timer thread: a message is a
promise that the work advances. Messages go through `RunContext.publish`, so they count
in the step's `StepDone.published` and the recorder's completeness check.

The time left of an iterative solve (`convergence_eta_s`) comes from its convergence
rate: with drop(i) the residual's drop in orders after iteration i, the rate r (orders
per iteration) is the larger of the least-squares slope of drop over the last WINDOW
iterations and the mean rate since the start, drop(i) / i, and

    iterations left = min((target - drop(i)) / r, iterations_max - i)     (r > 0)
                    = iterations_max - i                                  (r <= 0)

times the mean wall time per iteration over the same window. A geometric decay
(residual_i = residual_0 q^i) gives r = -log10 q exactly. The mean rate is the floor
because a residual that jumps up for a while (the block scheme's switch to second
order, a limiter frozen) gives a recent slope near or below zero, and the whole cap as
the ETA; on a residual that stalls for good it is optimistic until the cap bounds it.
On a recorded t = 0 flow of the standard case (coarse, block scheme, 189 iterations,
tests/data/steady_residual_coarse.json) the predicted end is within 35 % from a quarter
of the iterations on (the recent slope alone: off by up to 8 times).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence

import numpy as np

from . import messages, topics
from .participant import RunContext

EVERY_S = 1.0  # at most one progress message a second: cheap for the bus and the recorder
WINDOW = 20  # iterations in the recent rate (10 and 40 did no better on the recorded t0 flows)


def convergence_eta_s(drops: Sequence[float], times_s: Sequence[float], target_drop: float,
                      iterations_max: int, window: int = WINDOW,
                      iterations: Sequence[int] | None = None) -> float:
    """Wall seconds until the drop reaches `target_drop` at the recent rate, bounded by the
    iterations left under the cap; -1 while fewer than two samples are known.

    drops[k]: the drop (orders) at sample k, taken after iteration iterations[k] (default
    k: one sample per iteration); times_s[k]: when it was known. `window` counts samples.
    """
    done = len(drops) - 1
    if done < 1:
        return -1.0
    its = np.asarray(range(done + 1) if iterations is None else iterations, dtype=float)
    first = max(0, done - window)
    recent = float(np.polyfit(its[first:], np.asarray(drops[first:], float), 1)[0])  # orders per iteration
    rate = max(recent, drops[done] / (its[done] - its[0]))
    per_iteration_s = (times_s[done] - times_s[first]) / (its[done] - its[first])
    left = max(iterations_max - its[done], 0.0)
    if rate > 0.0:
        left = min(left, max(target_drop - drops[done], 0.0) / rate)
    return left * per_iteration_s


def progress_message(phase: str, iteration: int, elapsed_s: float, eta_s: float = -1.0,
                     **optional: float) -> dict:
    """A StepProgress body; `optional`: iterations_max, residual_drop_orders, target_drop_orders."""
    return messages.make("jettison.StepProgress", phase=phase, iteration=iteration,
                         elapsed_s=elapsed_s, eta_s=eta_s, **optional)


class IterationProgress:
    """Reports an iterative solve inside a step: call it once per iteration with the
    residual's drop (orders); it publishes a StepProgress at most every `every_s`, the
    first at once. `run` None: it only keeps the history (a solve outside a run).

    A solve that may also stop on its loads (`loads_tolerance` > 0; the CFD's t0 flow,
    services/cfd/time/settled.py) passes their latest change too: the time left is then
    the sooner of the two stops, each from its own rate (convergence_eta_s, the loads'
    change read as orders below its first value)."""

    def __init__(self, run: RunContext | None, phase: str, iterations_max: int,
                 target_drop_orders: float, step: int = -1, t: float = 0.0,
                 every_s: float = EVERY_S, clock: Callable[[], float] = time.monotonic,
                 loads_tolerance: float = 0.0):
        self.run, self.phase, self.step, self.t = run, phase, step, t
        self.iterations_max, self.target = iterations_max, target_drop_orders
        self.every_s, self.clock = every_s, clock
        self.loads_tolerance = loads_tolerance
        self.started_s = clock()
        self.last_sent_s: float | None = None
        self.drops: list[float] = []
        self.times_s: list[float] = []
        self.loads: list[tuple[int, float, float]] = []  # (iteration, change, time) as it changed
        self.sent = 0

    def __call__(self, iteration: int, residual_drop: float, loads_change: float | None = None) -> None:
        if not math.isfinite(residual_drop):
            return  # the solve stops on it; a message must carry finite numbers
        now = self.clock()
        self.drops.append(residual_drop)
        self.times_s.append(now)
        self._keep_loads(iteration, loads_change, now)
        due = self.last_sent_s is None or now - self.last_sent_s >= self.every_s
        if due and self.run is not None and self.run.publish is not None:
            self.last_sent_s = now
            self.run.publish(topics.progress(self.run.name), self.message(iteration), step=self.step,
                             t=self.t)
            self.sent += 1

    def _keep_loads(self, iteration: int, change: float | None, now: float) -> None:
        if change is None or not math.isfinite(change) or change <= 0.0:
            self.loads.clear()  # not measured (yet, or again after a reset): no rate
        elif not self.loads or change != self.loads[-1][1]:
            self.loads.append((iteration, change, now))  # sampled every few iterations

    def eta_s(self) -> float:
        eta = convergence_eta_s(self.drops, self.times_s, self.target, self.iterations_max)
        if self.loads_tolerance <= 0.0 or len(self.loads) < 2:
            return eta
        its, changes, times = zip(*self.loads, strict=True)
        orders = [math.log10(changes[0] / c) for c in changes]
        loads_eta = convergence_eta_s(orders, times, math.log10(changes[0] / self.loads_tolerance),
                                      self.iterations_max, iterations=its)
        return loads_eta if eta < 0.0 else min(eta, loads_eta)

    def message(self, iteration: int) -> dict:
        return progress_message(self.phase, iteration, self.times_s[-1] - self.started_s, self.eta_s(),
                                iterations_max=self.iterations_max,
                                residual_drop_orders=self.drops[-1], target_drop_orders=self.target)
