"""A long step's progress: the ETA of an iterative solve from its recent convergence rate,
and the reporter that publishes it at most once a second.

Reference for the ETA: a geometric decay, residual_i = residual_0 q^i, drops
-log10(q) orders per iteration, so from iteration i it needs exactly
(target - drop_i) / (-log10 q) more iterations; at a constant time per iteration the
ETA is that times the time per iteration."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from jettison.interface import messages, topics
from jettison.interface.participant import RunContext
from jettison.interface.progress import WINDOW, IterationProgress, convergence_eta_s


def geometric(q: float, n: int, start: float = 0.0) -> list[float]:
    return [start - i * math.log10(q) for i in range(n)]


def test_a_geometric_decay_gives_the_exact_time_left():
    q, per_it, target = 0.9, 0.25, 6.0
    rate = -math.log10(q)  # 0.0458 orders per iteration: 6 orders in 131 iterations
    for done in (1, 5, WINDOW, 60, 100):
        drops = geometric(q, done + 1)
        times = [1.0 + per_it * i for i in range(done + 1)]
        expected = (target - done * rate) / rate * per_it
        assert convergence_eta_s(drops, times, target, 2000) == pytest.approx(expected, rel=1e-9)


def test_a_faster_recent_rate_wins():
    """Slow first (q = 0.95), then fast (q = 0.7): once the window holds only fast
    iterations the ETA is the fast rate's exact answer."""
    slow = geometric(0.95, 30)
    fast = geometric(0.7, WINDOW + 2, start=slow[-1])[1:]
    drops = slow + fast
    done = len(drops) - 1
    expected = (6.0 - drops[-1]) / -math.log10(0.7) * 0.1
    times = [0.1 * i for i in range(done + 1)]
    assert convergence_eta_s(drops, times, 6.0, 5000) == pytest.approx(expected, rel=1e-9)


def test_a_residual_that_jumps_up_goes_on_at_the_mean_rate():
    """The block scheme's switch to second order: the drop falls back for a while; the
    recent slope is negative, so the rate is the mean since the start, drop_i / i."""
    drops = geometric(0.9, 41) + [4.0 - 0.05 * k for k in range(1, WINDOW + 1)]
    done = len(drops) - 1
    times = [0.2 * i for i in range(done + 1)]
    mean = drops[-1] / done
    expected = (6.0 - drops[-1]) / mean * 0.2
    assert convergence_eta_s(drops, times, 6.0, 5000) == pytest.approx(expected, rel=1e-9)


def test_samples_every_few_iterations_give_the_same_exact_answer():
    """The loads stop samples every 5 iterations: with the iterations given, a geometric
    decay still gives the exact time left, in iterations and not in samples."""
    q, per_it, every = 0.9, 0.25, 5
    its = list(range(0, 101, every))
    drops = [-i * math.log10(q) for i in its]
    times = [per_it * i for i in its]
    expected = (6.0 - drops[-1]) / -math.log10(q) * per_it
    assert convergence_eta_s(drops, times, 6.0, 2000, iterations=its) == pytest.approx(expected, rel=1e-9)


def test_a_solve_that_stops_on_its_loads_reports_the_sooner_stop():
    """Residual falling 0.02 orders per iteration (6 orders at 300), loads' change falling
    geometrically from 1e-1 by 0.04 orders per iteration (1e-3 at 50 iterations after its
    first sample): the time left is the loads stop's, exactly; with no loads change known
    (or after a reset) it is the residual's."""
    clock = iter(0.1 * i for i in range(10_000))
    watch = IterationProgress(None, "steady flow", 2000, 6.0, clock=lambda: next(clock), loads_tolerance=1e-3)
    for it in range(101):
        change = 10 ** (-1.0 - 0.04 * (it - 60)) if it >= 60 and it % 5 == 0 else None
        change = watch.loads[-1][1] if change is None and watch.loads else change
        watch(it, 0.02 * it, change)
    loads_left = (2.0 - 0.04 * 40) / 0.04  # iterations from 100 to the 1e-3 change
    assert watch.eta_s() == pytest.approx(loads_left * 0.1, rel=1e-9)
    watch(101, 0.02 * 101, None)  # the monitor reset: back to the residual's rate
    assert watch.eta_s() == pytest.approx((6.0 - 0.02 * 101) / 0.02 * 0.1, rel=1e-9)


def test_no_drop_at_all_or_a_rate_too_slow_is_bounded_by_the_iteration_cap():
    done, cap, per_it = 50, 300, 0.5
    times = [per_it * i for i in range(done + 1)]
    flat = [0.0] * (done + 1)
    rising = [-0.01 * i for i in range(done + 1)]  # the residual above its start
    for drops in (flat, rising):
        assert convergence_eta_s(drops, times, 6.0, cap) == pytest.approx((cap - done) * per_it)
    # A rate that would end after the cap is bounded by it too.
    assert convergence_eta_s(geometric(0.999, done + 1), times, 6.0, cap) == pytest.approx(
        (cap - done) * per_it)


def test_on_a_recorded_t0_flow_the_predicted_end_is_within_35_percent_from_a_quarter_on():
    """Reference: the recorded residual history of the standard case's t0 flow on the
    coarse mesh (block scheme) and its true end. The recent slope alone, without the
    mean rate's floor, misses by far more (so the check can fail)."""
    trace = json.loads((Path(__file__).parent / "data" / "steady_residual_coarse.json").read_text())
    drops, times = trace["drops_orders"], trace["times_s"]
    cap, target, end = trace["iterations_max"], trace["target_drop_orders"], times[-1]

    def errors(window_eta):
        return [abs((times[k] + window_eta(k)) / end - 1.0) for k in range(len(drops) // 4, len(drops) - 1)]

    ours = errors(lambda k: convergence_eta_s(drops[:k + 1], times[:k + 1], target, cap))
    assert max(ours) < 0.35, max(ours)
    recent_only = errors(lambda k: recent_slope_eta_s(drops[:k + 1], times[:k + 1], target, cap))
    assert max(recent_only) > 2.0, max(recent_only)


def recent_slope_eta_s(drops, times, target, cap):
    """The same estimate without the mean rate's floor: the cap wherever the slope is <= 0."""
    done, first = len(drops) - 1, max(0, len(drops) - 1 - WINDOW)
    rate = float(np.polyfit(np.arange(first, done + 1), drops[first:], 1)[0])
    per_it = (times[done] - times[first]) / (done - first)
    left = min(cap - done, (target - drops[done]) / rate) if rate > 0 else cap - done
    return left * per_it


def test_reached_target_and_too_little_history():
    assert convergence_eta_s(geometric(0.5, 30), [0.1 * i for i in range(30)], 6.0, 1000) == 0.0
    assert convergence_eta_s([0.0], [0.0], 6.0, 1000) == -1.0


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_the_reporter_publishes_at_most_every_second_and_its_messages_fit_the_schema():
    sent = []
    run = RunContext("r1", "cfd", {}, 0.0, 1.0, 1e-3, 1, {},
                     publish=lambda suffix, body, step, t: sent.append((suffix, body, step, t)))
    clock = Clock()
    watch = IterationProgress(run, "steady flow", 2000, 6.0, step=-1, t=0.0, clock=clock)
    q = 0.95
    for it in range(100):  # 0.3 s per iteration: 30 s, so 30 messages (at 0, 1.2, 2.4 ... s)
        watch(it, -it * math.log10(q))
        clock.now += 0.3
    assert [s[0] for s in sent] == [topics.progress("cfd")] * len(sent)
    assert len(sent) == math.ceil(100 * 0.3 / 1.2)  # every 4th iteration: the first >= 1 s later
    assert sent[0][1]["iteration"] == 0 and sent[0][1]["eta_s"] == -1.0  # no rate yet
    last = sent[-1][1]
    assert last["iteration"] == 96 and last["elapsed_s"] == pytest.approx(96 * 0.3)
    expected = (6.0 - 96 * -math.log10(q)) / -math.log10(q) * 0.3
    assert last["eta_s"] == pytest.approx(expected, rel=1e-9)
    for suffix, body, step, t in sent:
        stamped = messages.stamp(body, "r1", "cfd", step, t)
        assert messages.check(stamped, topics.schema_of(suffix)) is None


def test_a_nan_residual_is_not_published():
    sent = []
    run = RunContext("r1", "cfd", {}, 0.0, 1.0, 1e-3, 1, {}, publish=lambda *a, **k: sent.append(a))
    watch = IterationProgress(run, "steady flow", 100, 6.0, clock=Clock())
    watch(0, float("nan"))
    assert sent == [] and watch.drops == []
