"""A study from start to end: its cases written and checked, run, tabulated, summarised.

DIR/study.json      what the study is (kind, scenario, seed, sampler, dispersions, cases)
DIR/samples.csv     every case's inputs (a sweep's values, a Monte Carlo's draws)
DIR/cases/<id>/     each case: scenario.toml and its run directory (summary.json, run.mcap)
DIR/results.csv, DIR/results.parquet, DIR/stats.json

Rerunning the same command in the same DIR skips the cases whose summary.json says
completed and runs the others again; a DIR that holds a different study is refused.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

from jettison.scenario import load_scenario

from . import cases as casemod
from . import dispersions as dispmod
from . import execute, results
from . import keys as keymod
from . import stats as statsmod
from .grid import Grid, make_grid, parse_set, read_study


class StudyError(ValueError):
    """A study that cannot run as asked; the message says what to change."""


@dataclass
class Study:
    kind: str  # "sweep" or "montecarlo"
    name: str
    scenario: Path
    no_aero: bool
    cases: list[casemod.Case]
    record: dict = field(default_factory=dict)  # for study.json: seed, sampler, dispersions, ...


def sweep(scenario: str | Path, sets: list[str], zipped: bool, no_aero: bool) -> Study:
    """From a scenario and --set options, or from a study file (then without --set)."""
    from .grid import is_study_file

    if is_study_file(scenario):
        if sets:
            raise StudyError(f"{scenario} is a study file: it names its keys; give no --set")
        spec = read_study(scenario)
        base_path, name, grids, where = spec.scenario, spec.name, list(spec.grids), str(spec.path)
        no_aero = no_aero or spec.no_aero
    else:
        if not sets:
            raise StudyError("give --set KEY=V1,V2,... (or a study file in place of the scenario)")
        base_path = Path(scenario).resolve()
        grids: list[Grid] = [make_grid([parse_set(s) for s in sets], zipped, "--set")]
        name, where = f"{base_path.stem}-sweep", "--set"
    base = load_scenario(base_path)
    cases = casemod.grid_cases(grids, base, where)
    record = {"grids": [[{"key": a.key, "values": list(a.values)} for a in g.axes] for g in grids],
              "zip": [g.zip for g in grids]}
    return Study("sweep", name, base_path, no_aero, cases, record)


def montecarlo(scenario: str | Path, dispersions_file: str | Path, samples: int, seed: int,
               sampler: str, no_aero: bool) -> Study:
    if samples < 1:
        raise StudyError(f"--samples {samples}: give at least 1")
    base_path = Path(scenario).resolve()
    base = load_scenario(base_path)
    dispersions = dispmod.read_dispersions(dispersions_file, base)
    draws, note = dispmod.draw(dispersions, samples, sampler, seed)
    cases = casemod.montecarlo_cases(dispersions, draws, base, str(Path(dispersions_file).resolve()))
    record = {"seed": seed, "sampler": sampler, "samples": samples, "note": note,
              "dispersions_file": str(Path(dispersions_file).resolve()),
              "dispersions": [asdict(d) for d in dispersions]}
    return Study("montecarlo", f"{base_path.stem}-mc", base_path, no_aero, cases, record)


def prepare(study: Study, out: Path) -> list[Path]:
    """Write and check every case before any runs; refuse a DIR of another study."""
    out.mkdir(parents=True, exist_ok=True)
    fingerprint = casemod.fingerprint(study.cases, study.scenario, study.name, study.no_aero)
    manifest = out / "study.json"
    if manifest.is_file():
        old = json.loads(manifest.read_text()).get("fingerprint")
        if old != fingerprint:
            raise StudyError(f"{out} holds a different study (other cases, base scenario or --no-aero): "
                             "give another --out, or remove it to start again")
    paths = casemod.write_cases(study.cases, out, study.scenario, study.name, study.no_aero)
    manifest.write_text(json.dumps({
        "kind": study.kind, "name": study.name, "scenario": str(study.scenario),
        "no_aero": study.no_aero, "fingerprint": fingerprint, **study.record,
        "cases": [{"case": c.id, "inputs": c.inputs} for c in study.cases]}, indent=2, default=str))
    write_samples(study, out / "samples.csv")
    return paths


def write_samples(study: Study, path: Path) -> None:
    names = list(dict.fromkeys(k for c in study.cases for k in c.inputs))
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["case", *names])
        for c in study.cases:
            writer.writerow([c.id, *(_text(c.inputs.get(k, "")) for k in names)])


def _text(v) -> str:
    return json.dumps(v) if isinstance(v, (list, dict)) else repr(v) if isinstance(v, float) else str(v)


def completed_record(case_dir: Path, case_id: str) -> dict | None:
    """The record of a case a past run completed (read from its summary.json), else None."""
    try:
        summary = json.loads((case_dir / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    if summary.get("status") != "completed":
        return None
    return {"case": case_id, "status": "completed", "error": "", "summary": summary,
            "host": "(earlier run)", "wall_s": summary.get("wall_time_s")}


def run(study: Study, out: str | Path, jobs: int | None = None, threads: int | None = None,
        dask: str | None = None, echo: Callable[[str], None] = print, in_process: bool = False) -> dict:
    """Run the study's cases that are not done yet; write results and stats; return the stats."""
    out = Path(out).resolve()
    paths = prepare(study, out)
    slots, threads = execute.slots_and_threads(jobs, threads)
    records: dict[str, dict] = {}
    tasks = []
    for case, path in zip(study.cases, paths, strict=True):
        done = completed_record(path.parent, case.id)
        if done:
            records[case.id] = done
        else:
            tasks.append(execute.Task(case.id, str(path), str(path.parent), study.no_aero, threads,
                                      in_process))
    where = f"Dask at {dask}" if dask else f"{slots} slots of {threads} thread(s)"
    where += ", each case in one process" if in_process else ""
    echo(f"{study.kind} {study.name}: {len(study.cases)} cases, {len(records)} done before, "
         f"{len(tasks)} to run on {where}; results in {out}")
    if study.record.get("note"):
        echo(f"note: {study.record['note']}")
    for n, record in enumerate(execute.runner(dask, slots)(tasks), start=1):
        records[record["case"]] = record
        _keep_summary(out, record)
        echo(progress_line(n, len(tasks), record))
    return finish(study, out, records)


def base_inputs(cases: list[casemod.Case], base: dict) -> dict:
    """The base scenario's value of every input some case sets, where the keys it names
    share one value: a one-at-a-time study's row then says what each case ran with."""
    out = {}
    for name in dict.fromkeys(k for c in cases for k in c.inputs):
        values = [p.base for p in keymod.resolve(name, base, "")]
        if values and all(v == values[0] for v in values) and values[0] is not keymod.MISSING:
            out[name] = values[0]
    return out


def _keep_summary(out: Path, record: dict) -> None:
    """A case run on a host without this DIR (no shared file system) still leaves its
    summary.json here, so that a rerun can skip it."""
    path = out / "cases" / record["case"] / "summary.json"
    if record.get("summary") and not path.is_file():
        path.write_text(json.dumps(record["summary"], indent=2))


def progress_line(n: int, total: int, record: dict) -> str:
    line = f"[{n}/{total}] case {record['case']} {record['status']} in {record['wall_s']:.1f} s"
    if record.get("host"):
        line += f" on {record['host']}"
    if record["status"] != "completed":
        return f"{line}: {record['error']}"
    clearance = results.clearance_figures((record["summary"] or {}).get("min_clearance", {}))
    if clearance["min_clearance_m"] is not None:
        line += f", min clearance {clearance['min_clearance_m']:.4g} m ({clearance['min_clearance_pair']})"
    return line


def finish(study: Study, out: Path, records: dict[str, dict]) -> dict:
    base = load_scenario(study.scenario)
    defaults = base_inputs(study.cases, base)
    rows = [results.row(c.id, {**defaults, **c.inputs}, records[c.id], base["run"]["reference_body"])
            for c in study.cases]
    columns = results.write(rows, out)
    stats = {"kind": study.kind, "name": study.name, **statsmod.study_stats(columns)}
    (out / "stats.json").write_text(json.dumps(stats, indent=2))
    return stats
