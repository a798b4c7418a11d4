"""`jettison report STUDY_DIR`: a study's figures and page against its cases' own files.

Real studies (tests/support/study_runs.py: a one-at-a-time sweep of 3 short no-air
standard cases, a Monte Carlo of 6). Tests read the data each figure was drawn from,
not pixels, and compare it with each case's summary.json (written by the run, not by
the report):
- a sweep's overlay has one line per case and moving body, labelled by the grid's
  values; each line ends at that case's summary.json figure; a grid without the base
  case borrows it;
- the Monte Carlo's CDF at any value is the fraction of cases whose min clearance is at
  or below it; the histograms count every case; the scatter panels are the inputs of
  largest |ρ| with the samples' own draws;
- the page puts the verdict first (counts, re-contacts, the worst case and its inputs);
  a failed case is counted and listed; the command takes a study directory.
"""

from __future__ import annotations

import csv
import json
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from study_runs import ANGLE_DEG, POWERS, SAMPLES, one_at_a_time_sweep, small_montecarlo, sweep_report

from jettison.cli import main
from jettison.scenario import load_scenario
from jettison.study import study as studymod
from jettison.tools.report.study_report import make_study_report

ROOT = Path(__file__).parents[1]
pytestmark = pytest.mark.slow


def summaries(study_dir: Path) -> dict[str, dict]:
    return {p.parent.name: json.loads(p.read_text())
            for p in sorted((study_dir / "cases").glob("*/summary.json"))}


def min_clearance(summary: dict) -> float:
    return min(pair["value"] for pair in summary["min_clearance"].values())


class Tables(HTMLParser):
    """The text of each table cell, by table id, and all visible text in order."""

    def __init__(self):
        super().__init__()
        self.tables: dict[str, list[list[str]]] = {}
        self.text: list[str] = []
        self._table = None

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self._table = dict(attrs).get("id") or f"table{len(self.tables)}"
            self.tables[self._table] = []
        elif tag == "tr" and self._table:
            self.tables[self._table].append([])
        elif tag in ("td", "th") and self._table:
            self.tables[self._table][-1].append("")

    def handle_endtag(self, tag):
        if tag == "table":
            self._table = None

    def handle_data(self, data):
        if self._table and self.tables[self._table] and self.tables[self._table][-1]:
            self.tables[self._table][-1][-1] += data
        if data.strip():
            self.text.append(data.strip())


def parse(path: Path) -> Tables:
    page = Tables()
    page.feed(path.read_text(encoding="utf-8"))
    return page


@pytest.fixture(scope="module")
def sweep():
    study_dir = one_at_a_time_sweep()
    return study_dir, sweep_report(), summaries(study_dir)


@pytest.fixture(scope="module")
def montecarlo(tmp_path_factory):
    study_dir = small_montecarlo()
    return study_dir, make_study_report(study_dir, tmp_path_factory.mktemp("mc-report")), \
        summaries(study_dir)


def test_sweep_overlay_has_one_line_per_case_ending_at_its_summary(sweep):
    """Power 0 and 1 (cases 0000, 0001): ΔY and ΔVy of each booster end at t_end where
    summary.json says (the same relative motion; summary.json writes the final state)."""
    _dir, report, by_case = sweep
    for figure, vector, panel_index in (("sweep1_relative_position", "position", 1),
                                        ("sweep1_relative_velocity", "velocity", 1)):
        series = report.data[figure].panels[panel_index].series
        lines = {(s.label.split(":")[0], s.label.rsplit(": ", 1)[1]): s for s in series}
        assert len(lines) == len(series) == len(POWERS) * 2  # one per case and booster
        for (case, body), s in lines.items():
            assert s.x[-1] == pytest.approx(by_case[case]["t_end"], abs=1e-12)
            assert s.y[-1] == pytest.approx(by_case[case]["bodies"][body][vector][1], rel=1e-9, abs=1e-12)
    labels = {s.label.split(": ")[1] for s in report.data["sweep1_relative_velocity"].panels[0].series}
    assert labels == {f"power = {p:g}" for p in POWERS}


def test_a_grid_without_the_base_case_borrows_it(sweep):
    """Grid 2 sets only the 3 deg release: case 0001 (power 1, angle 1: every input at
    the base scenario's value) is drawn with it, labelled as the base."""
    study_dir, report, by_case = sweep
    groups = report.study.groups
    assert [g.cases for g in groups] == [["0000", "0001"], ["0002"]]
    assert (groups[0].reference, groups[1].reference) == (None, "0001")
    def settings(path):  # what a run is given, less its name and where it came from
        return {k: v for k, v in load_scenario(path).items() if k not in ("run", "meta")}

    base_path = json.loads((study_dir / "study.json").read_text())["scenario"]
    assert settings(study_dir / "cases" / "0001" / "scenario.toml") == settings(base_path)
    assert settings(study_dir / "cases" / "0000" / "scenario.toml") != settings(base_path)
    clearance = report.data["sweep2_clearance"].panels[0].series
    labels = {s.label.split(": ")[1] for s in clearance}
    assert labels == {"angle_deg = 1 (base)", f"angle_deg = {ANGLE_DEG:g}"}
    for s in clearance:  # each pair's distance reaches that case's least clearance
        case, pair = s.label.split(":")[0], s.label.rsplit(": ", 1)[1]
        if pair != "minimum":
            assert np.nanmin(s.y) == pytest.approx(by_case[case]["min_clearance"][pair]["value"], abs=1e-12)


def test_sweep_page_gives_the_verdict_and_every_case(sweep):
    study_dir, report, by_case = sweep
    page = parse(report.html)
    text = " ".join(page.text)
    worst = min(by_case, key=lambda c: min_clearance(by_case[c]))
    assert text.index("Verdict") < text.index("Cases") < text.index("Figures")
    assert "3 cases: 3 completed, 0 failed." in text and "Re-contact in 0 of 3 cases." in text
    assert f"Worst case {worst}: min clearance {min_clearance(by_case[worst]):.4f} m" in text
    inputs = dict(page.tables["worst-inputs"][1:])
    assert set(inputs) == {"spring_defaults.power", "joints.*.release.angle_deg"}
    head, *rows = page.tables["cases-table"]
    assert [r[0] for r in rows] == sorted(by_case)
    for r in rows:
        cells = dict(zip(head, r, strict=True))
        assert float(cells["min clearance [m]"]) == pytest.approx(min_clearance(by_case[r[0]]), abs=5e-5)
        assert cells["re-contact"] == "no"
        velocity = by_case[r[0]]["bodies"]["booster_right"]["velocity"][1]
        assert float(cells["booster_right ΔVy [m/s]"]) == pytest.approx(velocity, abs=5e-5)
        assert (report.out_dir / cells["time histories"]).is_file()
    assert set(report.figures) <= set(report.data) and len(report.figures) >= 16
    assert all(p.stat().st_size > 5_000 for p in report.figures.values())


def step_value(x: np.ndarray, y: np.ndarray, c: float) -> float:
    """A CDF drawn as steps (y[i] from x[i] on) read at c."""
    i = np.searchsorted(x, c, side="right")
    return 0.0 if i == 0 else float(y[i - 1])


def test_montecarlo_cdf_is_the_fraction_of_cases_at_or_below(montecarlo):
    _dir, report, by_case = montecarlo
    values = np.array([min_clearance(s) for s in by_case.values()])
    assert len(values) == SAMPLES
    cdf, *marks = report.data["mc_cdf_min_clearance"].panels[0].series
    probes = np.concatenate([values, values - 1e-6, [values.min() - 1.0, values.max() + 1.0]])
    for c in probes:
        assert step_value(cdf.x, cdf.y, c) == pytest.approx(np.mean(values <= c), abs=1e-15)
    contacts = sum(any(e["kind"] == "contact" for e in s["events"]) for s in by_case.values())
    stats = report.study.stats
    point, interval = marks
    assert point.y[0] == pytest.approx(contacts / SAMPLES)
    assert list(interval.y) == stats["p_recontact_ci95"]


def test_montecarlo_histograms_count_every_case(montecarlo):
    _dir, report, by_case = montecarlo
    hist = report.data["mc_hist_min_clearance"].panels[0].series[0]
    values = [min_clearance(s) for s in by_case.values()]
    assert hist.y.sum() == SAMPLES and hist.x[0] <= min(values) and hist.x[-1] >= max(values)
    assert list(hist.y) == list(np.histogram(values, bins=hist.x)[0])
    dvy = report.data["mc_hist_dVy_m_s"]
    assert [p.xlabel for p in dvy.panels] == ["booster_left ΔVy [m/s]", "booster_right ΔVy [m/s]"]
    right = [s["bodies"]["booster_right"]["velocity"][1] for s in by_case.values()]
    assert list(dvy.panels[1].series[0].y) == list(np.histogram(right, bins=dvy.panels[1].series[0].x)[0])


def test_montecarlo_scatter_shows_the_strongest_inputs_with_their_draws(montecarlo):
    study_dir, report, by_case = montecarlo
    correlations = report.study.stats["rank_correlation_min_clearance"]
    strongest = max((k for k, c in correlations.items() if c), key=lambda k: abs(correlations[k]["rho"]))
    panels = report.data["mc_scatter_strongest"].panels
    assert panels[0].xlabel.split()[0] == strongest == "spring_defaults.power"  # the spring matters
    assert f"ρ = {correlations[strongest]['rho']:+.3f}" in panels[0].xlabel
    with open(study_dir / "samples.csv", newline="") as f:
        draws = {r["case"]: float(r[strongest]) for r in csv.DictReader(f)}
    points = panels[0].series[0]
    assert sorted(zip(points.x, points.y, strict=True)) == \
        sorted((draws[c], min_clearance(by_case[c])) for c in by_case)


def test_montecarlo_page_and_command(montecarlo, tmp_path, capsys):
    study_dir, report, by_case = montecarlo
    text = " ".join(parse(report.html).text)
    assert f"{SAMPLES} cases: {SAMPLES} completed, 0 failed." in text
    assert f"Re-contact in 0 of {SAMPLES} cases: P(re-contact) = 0, 95 % interval [0, " in text
    assert "No case failed." in text
    assert main(["report", str(study_dir), "--out", str(tmp_path / "r"), "--quiet"]) == 0
    assert (tmp_path / "r" / "report.html").is_file()
    assert f"montecarlo of {SAMPLES} cases" in capsys.readouterr().out
    assert main(["report", str(study_dir), "--compare", str(study_dir)]) == 2
    assert "give no --compare" in capsys.readouterr().err
    assert main(["report", str(study_dir / "cases" / "0000")]) == 2
    assert f"not a study directory (no study.json) nor an MCAP file; its run is {study_dir}" \
        in capsys.readouterr().err


def test_a_failed_case_is_counted_and_listed(tmp_path, support_on_path):
    """The falling point with a participant that raises at step 3 in one case: the page
    counts and lists it with its error; the completed case is still overlaid."""
    base = tmp_path / "failing.toml"
    base.write_text(f'extends = "{ROOT / "tests" / "data" / "bus_failing.toml"}"\n[run]\nt_end = 0.05\n')
    spec = studymod.sweep(base, ["participants.failing.options.fail_at_step=3,1000"], False, False)
    studymod.run(spec, tmp_path / "study", echo=lambda line: None)
    report = make_study_report(tmp_path / "study")
    page = parse(report.html)
    text = " ".join(page.text)
    assert "2 cases: 1 completed, 1 failed." in text
    assert "Re-contact: not watched" in text and "Worst case: none" in text
    (case, error), = page.tables["failed"][1:]
    assert case == "0000" and "solver blew up" in error
    lines = report.data["sweep1_relative_position"].panels[0].series
    assert [s.label for s in lines] == ["0001: fail_at_step = 1000: point"]
    assert any("case 0000: failed" in n for n in report.notes)


SHIPPED_TABLE = ROOT / "config" / "tables" / "standard-coarse.npz"  # config/standard-aerotable.toml's


@pytest.mark.parametrize("config, expected", [
    ("standard-aerotable.toml", ["aero table", "standard-coarse.npz", "coarse mesh", "yaw-rate damping -"]),
    ("standard.toml", ["coupled CFD, coarse mesh"]),
    ("no air", ["no air"]),
])
def test_the_page_says_where_the_loads_came_from(tmp_path, config, expected):
    """From the first completed case's scenario.json: the table (with its mesh and the
    damping the file holds), the coupled CFD's preset, or no air at all."""
    from jettison.service import without_aero
    from jettison.tools.report.study import StudyDir
    from jettison.tools.report.study_page import loads_line

    scenario = load_scenario(ROOT / "config" / ("standard.toml" if config == "no air" else config))
    scenario = without_aero(scenario) if config == "no air" else scenario
    (tmp_path / "cases" / "0001").mkdir(parents=True)
    (tmp_path / "cases" / "0001" / "scenario.json").write_text(json.dumps(scenario))
    study = StudyDir(tmp_path, {"kind": "montecarlo", "name": "t"},
                     {"case": ["0000", "0001"], "status": ["failed", "completed"]}, {})
    line = loads_line(study)
    assert all(text in line for text in expected), line
    if config == "standard-aerotable.toml":  # the damping the file holds, as it holds it
        from jettison.services.aero_table.table import AeroTable

        n_r = AeroTable.load(SHIPPED_TABLE).rate_damping[2, 2]
        assert f"yaw-rate damping {n_r:.0f} N m s" in line, line
