"""A study's statistics: the Clopper-Pearson interval against published values and its
exact coverage (summed from the binomial law), percentiles, rank correlations, and the
results table's columns and files."""

from __future__ import annotations

import math

import pyarrow.parquet as pq
import pytest

from jettison.study import results
from jettison.study.stats import clopper_pearson, percentiles, study_stats


@pytest.mark.parametrize("k, n, low, high", [
    (0, 10, 0.0, 0.30850),      # 1 - 0.025^(1/10)
    (10, 10, 0.69150, 1.0),
    (5, 10, 0.18709, 0.81291),  # Clopper & Pearson's tables, also R binom.test(5, 10)
    (1, 100, 0.00025314, 0.054459),
])
def test_clopper_pearson_against_known_values(k, n, low, high):
    got = clopper_pearson(k, n)
    assert got == pytest.approx((low, high), abs=5e-5 if n < 100 else 5e-7)


def test_clopper_pearson_covers_at_least_95_percent_for_every_p():
    """Its coverage, the binomial probability of the k whose interval holds p, is >= 0.95
    for any true p (the property that makes it the interval for rare events)."""
    n = 30
    intervals = [clopper_pearson(k, n) for k in range(n + 1)]
    for p in [0.001, 0.01, 0.03, 0.05, 0.1, 0.2, 0.5, 0.77, 0.95, 0.999]:
        coverage = sum(math.comb(n, k) * p**k * (1 - p) ** (n - k)
                       for k, (low, high) in enumerate(intervals) if low <= p <= high)
        assert coverage >= 0.95


def test_percentiles_interpolate_order_statistics():
    q = percentiles([float(v) for v in range(101)] + [None, math.nan])
    assert q == {"p1": 1.0, "p5": 5.0, "p50": 50.0, "p95": 95.0, "p99": 99.0, "min": 0.0, "max": 100.0}
    assert percentiles([None]) is None


def summary(clearance: float, contact: bool, dy: float) -> dict:
    events = [{"t": 0.5, "kind": "contact", "name": "b-core"}] if contact else []
    return {"status": "completed", "t_end": 1.0, "steps": 10, "events": events,
            "bodies": {"core": {"position": [0, 0, 0], "velocity": [0, 0, 0], "angular_velocity": [0, 0, 0],
                                "yaw_deg": 0.0},
                       "b": {"position": [0.1, dy, 0.0], "velocity": [0.0, 2 * dy, 0.0],
                             "angular_velocity": [0.0, 0.0, -dy], "yaw_deg": -10 * dy}},
            "min_clearance": {"b-core": {"value": clearance, "t": 0.25}}}


def test_table_and_stats_of_known_cases(tmp_path):
    """Ten cases, the clearance falling with the input and with it ΔY: rho = -1 for the
    input, contact in the three lowest, one failed case outside every statistic."""
    rows = []
    for i in range(10):
        record = {"status": "completed", "summary": summary(0.3 - 0.1 * i, i >= 7, 1.0 + i), "wall_s": 1.0}
        rows.append(results.row(f"{i:04d}", {"spring_defaults.power": 0.5 * i, "label": "x"}, record, "core"))
    rows.append(results.row("0010", {"spring_defaults.power": 9.0, "label": "x"},
                            {"status": "failed", "error": "boom", "summary": None}, "core"))
    columns = results.write(rows, tmp_path)
    assert "core.dY_m" not in columns  # the reference body is not a result
    assert columns["recontact"] == [False] * 7 + [True] * 3 + [None]
    assert columns["b.dVy_m_s"][:3] == [2.0, 4.0, 6.0] and columns["b.dVy_m_s"][10] is None
    assert columns["min_clearance_pair"][0] == "b-core" and columns["min_clearance_t_s"][0] == 0.25

    stats = study_stats(columns)
    assert (stats["samples"], stats["completed"], stats["failed"], stats["recontacts"]) == (11, 10, 1, 3)
    assert stats["p_recontact"] == 0.3
    assert stats["p_recontact_ci95"] == pytest.approx(clopper_pearson(3, 10))
    assert stats["min_clearance_m"]["p50"] == pytest.approx(0.3 - 0.1 * 4.5)
    assert stats["bodies"]["b"]["dY_m"]["max"] == 10.0 and "core" not in stats["bodies"]
    assert stats["rank_correlation_min_clearance"]["spring_defaults.power"]["rho"] == pytest.approx(-1.0)
    assert stats["rank_correlation_min_clearance"]["label"] is None

    table = pq.read_table(tmp_path / "results.parquet").to_pydict()
    assert table == columns
    csv_lines = (tmp_path / "results.csv").read_text().splitlines()
    assert len(csv_lines) == 12
    assert csv_lines[0].startswith("case,status,error,host,wall_s,in:spring_defaults.power")
