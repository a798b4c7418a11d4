"""A study's self-contained HTML page: the verdict first (how many cases, how many
re-contact, the worst case and its inputs), then the cases, the failed ones, and every
figure embedded as a base64 PNG (page.py's style and figure markup)."""

from __future__ import annotations

import json
import os
from html import escape
from pathlib import Path

from jettison.study.results import INPUT

from .figures import Figure
from .page import STYLE, cell, figure_html
from .study import StudyDir, format_value, is_number

WIDE = ".wide{overflow-x:auto}"  # a table wider than the page scrolls on its own
MONTECARLO_ROWS = 10  # a Monte Carlo's table: its cases of least clearance
CASE_FIGURES = (("dY_m", "ΔY", "m"), ("dVy_m_s", "ΔVy", "m/s"), ("yaw_deg", "yaw", "deg"),
                ("r_rad_s", "r", "rad/s"))


def _number(value, fmt: str = ".4f") -> str:
    return format(float(value), fmt) if is_number(value) else "–"


def _recontact(value) -> str:
    return "–" if value is None else ("YES" if value else "no")


def _alarm_line(text: str, alarm: bool) -> str:
    return f"<p class=\"headline{' alarm' if alarm else ''}\">{escape(text)}</p>"


def counts_line(stats: dict) -> str:
    return f"{stats['samples']} cases: {stats['completed']} completed, {stats['failed']} failed."


def recontact_line(study: StudyDir) -> str:
    """A Monte Carlo's P(re-contact) with its interval; a sweep's cases by name (its
    cases are chosen, not drawn: their fraction estimates no probability)."""
    stats = study.stats
    if stats.get("p_recontact") is None:
        return "Re-contact: not watched (no pair of joined bodies of revolution)."
    line = f"Re-contact in {stats['recontacts']} of {stats['recontact_watched']} cases"
    if study.kind == "sweep":
        touched = [c for c in study.completed() if study.value(c, "recontact")]
        return f"{line}{': ' + ', '.join(touched) if touched else ''}."
    low, high = stats["p_recontact_ci95"]
    return (f"{line}: P(re-contact) = {stats['p_recontact']:.4g}, 95 % interval "
            f"[{low:.4g}, {high:.4g}] (Clopper–Pearson).")


def worst_line(study: StudyDir, case: str | None) -> str:
    if case is None:
        return "Worst case: none (no completed case has a clearance)."
    row = study.row(case)
    return (f"Worst case {case}: min clearance {row['min_clearance_m']:.4f} m at "
            f"t = {_number(row['min_clearance_t_s'])} s ({row['min_clearance_pair']}); "
            f"re-contact {_recontact(row.get('recontact'))}.")


def _inputs_table(study: StudyDir, case: str) -> str:
    rows = "".join(f"<tr><th scope=\"row\">{escape(name)}</th>"
                   f"{cell(format_value(study.value(case, INPUT + name)), True, False)}</tr>"
                   for name in study.inputs())
    return (f"<p>Inputs of case {escape(case)}:</p><table class=\"verdict\" id=\"worst-inputs\">"
            f"<tr><th>input</th><th>value</th></tr>{rows}</table>")


def _percentiles_line(stats: dict) -> str:
    q = stats.get("min_clearance_m")
    if not q:
        return ""
    return "<p>Min clearance [m]: " + escape(", ".join(f"{k} {v:.4g}" for k, v in q.items())) + "</p>"


def verdict_section(study: StudyDir) -> str:
    stats, worst = study.stats, study.worst()
    recontacts = bool(stats.get("recontacts"))
    parts = [_alarm_line(counts_line(stats), stats["failed"] > 0),
             _alarm_line(recontact_line(study), recontacts),
             _alarm_line(worst_line(study, worst), recontacts and worst is not None and
                         bool(study.value(worst, "recontact"))),
             _percentiles_line(stats), _inputs_table(study, worst) if worst and study.inputs() else ""]
    return f"<section id=\"verdict\"><h2>Verdict</h2>{''.join(parts)}</section>"


def loads_line(study: StudyDir) -> str:
    """Where the cases' aerodynamic loads came from, as the first completed case's scenario
    says: the coupled CFD (its mesh preset), an aero table (its mesh, damping and origin),
    or no air. A study's numbers mean nothing without it."""
    case = next(iter(study.completed()), None)
    path = study.path / "cases" / str(case) / "scenario.json" if case else None
    if path is None or not path.is_file():
        return "<p class=\"note\">Loads: not known (no completed case with its scenario.json).</p>"
    scenario = json.loads(path.read_text())
    air = [n for n, p in scenario["participants"].items()
           if p.get("provides_aero") and p.get("enabled", True)]
    if not air:
        text = "no air (every participant that provides loads is off)"
    elif any(scenario["participants"][n]["service"] == "cfd" for n in air):
        text = f"coupled CFD, {scenario['cfd']['preset']} mesh"
    else:
        text = "; ".join(_table_text(scenario, n) for n in air)
    return f"<p class=\"note\" id=\"loads\">Loads: {escape(text)}.</p>"


def _table_text(scenario: dict, name: str) -> str:
    from jettison.services.aero_table.provider import table_file as table_file_of
    from jettison.services.aero_table.table import AeroTable

    table_file = table_file_of(scenario, name, scenario["participants"][name]["options"].get("table", ""))
    if not table_file.is_file():
        return f"aero table {table_file} (not found now)"
    table = AeroTable.load(table_file)
    made = table.provenance
    damping = made.get("rate_damping", {})
    source = (made.get("source") or {}).get("commit", "?")[:10]
    return (f"aero table {table_file} ({made.get('mesh_preset', '?')} mesh, built {made.get('created', '?')} "
            f"from commit {source}; yaw-rate damping {table.rate_damping[2, 2]:.0f} N m s"
            + (f" from {damping['run']}" if damping.get("run") else "") + ")")


def _own_inputs(study: StudyDir) -> dict[str, dict]:
    return {c["case"]: c["inputs"] for c in study.record.get("cases", [])}


def _case_cells(study: StudyDir, case: str, bodies: list[str]) -> list[str]:
    row = study.row(case)
    cells = [cell(row["status"], False, row["status"] != "completed"),
             cell(_recontact(row.get("recontact")), False, bool(row.get("recontact"))),
             cell(_number(row.get("min_clearance_m")), True, False),
             cell(_number(row.get("min_clearance_t_s")), True, False),
             cell(row.get("min_clearance_pair") or "–", False, False)]
    cells += [cell(_number(row.get(f"{b}.{column}")), True, False)
              for b in bodies for column, _l, _u in CASE_FIGURES]
    return cells


def cases_table(study: StudyDir, histories: dict[str, str]) -> str:
    """A sweep: every case with its own inputs. A Monte Carlo: its cases of least clearance."""
    bodies, own = study.moving_bodies(), _own_inputs(study)
    cases = study.cases
    if study.kind == "montecarlo":
        cases = sorted(study.completed(), key=lambda c: study.value(c, "min_clearance_m")
                       if is_number(study.value(c, "min_clearance_m")) else float("inf"))[:MONTECARLO_ROWS]
    head = ["case"] + (["inputs"] if study.kind == "sweep" else []) + \
        ["status", "re-contact", "min clearance [m]", "at t [s]", "pair"] + \
        [f"{b} {label} [{unit}]" for b in bodies for _c, label, unit in CASE_FIGURES] + \
        (["time histories"] if histories else [])
    rows = []
    for case in cases:
        inputs = ", ".join(f"{k} = {format_value(v)}" for k, v in own.get(case, {}).items())
        link = histories.get(case)
        rows.append(f"<tr><th scope=\"row\">{escape(case)}</th>"
                    + (f"<td>{escape(inputs)}</td>" if study.kind == "sweep" else "")
                    + "".join(_case_cells(study, case, bodies))
                    + (f"<td><a href=\"{escape(link)}\">{escape(link)}</a></td>" if link else
                       ("<td>–</td>" if histories else "")) + "</tr>")
    header = "".join(f"<th>{escape(h)}</th>" for h in head)
    return (f"<div class=\"wide\"><table class=\"verdict\" id=\"cases-table\"><tr>{header}</tr>"
            f"{''.join(rows)}</table></div>")


def failed_table(study: StudyDir) -> str:
    failed = study.failed()
    if not failed:
        return "<p id=\"failed\">No case failed.</p>"
    rows = "".join(f"<tr><td>{escape(c)}</td><td>{escape(e)}</td></tr>" for c, e in failed)
    return (f"<p>{len(failed)} case(s) failed (left out of every statistic and figure):</p>"
            f"<table id=\"failed\"><tr><th>case</th><th>error</th></tr>{rows}</table>")


def _link(study: StudyDir, out_dir: Path, name: str) -> str:
    href = Path(os.path.relpath(study.path / name, out_dir)).as_posix()
    return f"<a href=\"{escape(href)}\">{escape(name)}</a>"


def _cases_heading(study: StudyDir) -> str:
    if study.kind == "sweep":
        return "<h2>Cases</h2><p class=\"note\">At t_end, relative to the reference body in its frame.</p>"
    return (f"<h2>Cases of least clearance</h2><p class=\"note\">The {MONTECARLO_ROWS} completed cases "
            "of least min clearance; every case is in results.csv.</p>")


def build_study_page(study: StudyDir, figures: list[tuple[Figure, bytes | None]], notes: list[str],
                     histories: dict[str, str], out_dir: Path) -> str:
    title = f"jettison study report: {study.name} ({study.kind})"
    contents = "".join(f"<li><a href=\"#{escape(f.name)}\">{escape(f.title)}</a></li>" for f, _png in figures)
    files = ", ".join(_link(study, out_dir, n) for n in ("results.csv", "stats.json", "study.json"))
    notes_html = "".join(f"<li>{escape(n)}</li>" for n in notes)
    return "\n".join([
        "<!DOCTYPE html>", "<html lang=\"en\"><head><meta charset=\"utf-8\">",
        f"<title>{escape(title)}</title><style>{STYLE}{WIDE}</style></head><body>",
        f"<h1>{escape(title)}</h1>", verdict_section(study), loads_line(study),
        f"<p class=\"note\">Study {escape(str(study.path))}: {files}. Base scenario: "
        f"{escape(json.dumps(study.record.get('scenario')))}.</p>",
        _cases_heading(study), cases_table(study, histories),
        "<h2>Failed cases</h2>", failed_table(study),
        "<h2>Figures</h2>", f"<ol>{contents}</ol>", *(figure_html(f, png) for f, png in figures),
        "<h2>Left out</h2>" if notes else "", f"<ul class=\"note\">{notes_html}</ul>" if notes else "",
        "</body></html>"])
