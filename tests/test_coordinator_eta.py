"""The run's ETA comes from the stepping rate, not from a clock that includes the initial
stage. Reference: a recorded timing trace of a coupled run (tests/data/
coupled_step_times.json: the wall time at which each of 700 steps was done, and the
t0 flow's 29.8 s before them): the predicted end must be within 20 % of the true end
from 10 % of the steps on (the issue's aim); the old estimate, with the initial stage in
its elapsed time, misses by far more early on (so the check can fail)."""

from __future__ import annotations

import json
from pathlib import Path

from jettison.services.coordinator.eta import stepping_eta_s

TRACE = json.loads((Path(__file__).parent / "data" / "coupled_step_times.json").read_text())
DONE_S = TRACE["step_done_s"]
T0_S = TRACE["initial_stage_s"]


def predicted_end_errors(eta) -> list[float]:
    """|predicted end / true end - 1| of the stepping, from 10 % of the steps to the last."""
    n, end = len(DONE_S), DONE_S[-1]
    return [abs((DONE_S[k - 1] + eta(k)) / end - 1.0) for k in range(n // 10, n)]


def test_eta_from_the_stepping_rate_stays_within_20_percent_after_10_percent_of_the_steps():
    n = len(DONE_S)
    errors = predicted_end_errors(lambda k: stepping_eta_s(DONE_S[k - 1], k, n))
    assert max(errors) < 0.20, max(errors)


def test_an_eta_whose_clock_includes_the_initial_stage_is_far_off():
    n = len(DONE_S)

    def old(k):  # elapsed * (1 - p) / p with the t0 flow in elapsed
        p = k / n
        return (T0_S + DONE_S[k - 1]) * (1.0 - p) / p

    assert max(predicted_end_errors(old)) > 0.5


def test_no_eta_before_a_step_is_done():
    assert stepping_eta_s(12.0, 0, 100) == -1.0
    assert stepping_eta_s(10.0, 10, 100) == 90.0
