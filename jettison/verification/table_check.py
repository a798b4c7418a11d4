"""How far a table-driven run lands from the coupled run it stands in for.

    python -m jettison.verification.table_check TABLE COUPLED_RUN... [--out DIR]

For each coupled run directory, the same scenario (the file the run was made from,
run.json) with the table's loads in place of the CFD is run in this process
(jettison/in_process.py) into DIR/<run name>; each free body's figures at t_end
(uncertainty.figures_of, with the displacement from the start) of both, and the
table's difference in percent of the coupled value. A table built on the coupled
run's own mesh preset compares the quasi-steady model alone; on another preset the
mesh's error is in it too.
Last line: one JSON object.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from .uncertainty import figures_of


def table_case(coupled_run: Path, table: Path, out_dir: Path) -> Path:
    """A scenario file: the coupled run's, its CFD replaced by the aero table in its stage."""
    origin = json.loads((coupled_run / "run.json").read_text())["scenario_path"]
    participants = json.loads((coupled_run / "scenario.json").read_text())["participants"]
    stage = next(p["stage"] for p in participants.values() if p.get("provides_aero"))
    case = out_dir / f"{coupled_run.name}-table.toml"
    case.write_text(f'extends = "{origin}"\n\n[participants.cfd]\nenabled = false\n\n'
                    f'[participants.aero_table]\nservice = "aero_table"\nstage = {stage}\n'
                    f'provides_aero = true\noptions = {{ table = "{table.resolve()}" }}\n')
    return case


def compare(table: Path, coupled_runs: list[Path], out_dir: Path) -> dict:
    from jettison.in_process import run_in_process

    out_dir.mkdir(parents=True, exist_ok=True)
    cases = {}
    for run in coupled_runs:
        coupled = json.loads((run / "summary.json").read_text())
        driven = run_in_process(table_case(run, table, out_dir), out_dir / run.name)
        scenario = json.loads((run / "scenario.json").read_text())
        reference = scenario["run"]["reference_body"]
        cases[run.name] = {}
        for body in coupled["bodies"]:
            if body == reference:
                continue
            start = [a - b for a, b in zip(scenario["bodies"][body]["cm_world"],
                                           scenario["bodies"][reference]["cm_world"], strict=True)]
            figures = {"coupled": _figures(coupled["bodies"][body], start),
                       "table": _figures(driven["bodies"][body], start)}
            figures["difference_pct"] = _percent(figures["table"], figures["coupled"])
            cases[run.name][body] = figures
        cases[run.name]["table_events"] = sorted({e["kind"] for e in driven.get("events", [])
                                                  if e["kind"].startswith("aero_table")})
    return {"table": str(table), "cases": cases}


def _figures(body: dict, start: list[float]) -> dict[str, float]:
    """figures_of (the position relative to the reference body), and the displacement
    from the start, which the air's share of the motion shows undiluted."""
    figures = figures_of(body)
    return figures | {"dX_from_t0_m": figures["dX_m"] - start[0], "dY_from_t0_m": figures["dY_m"] - start[1]}


def _percent(value: dict, reference: dict) -> dict:
    return {k: 100.0 * (value[k] - reference[k]) / abs(reference[k]) for k in reference}


def print_table(result: dict, body: str = "booster_right") -> None:
    for name, case in result["cases"].items():
        figures = case[body]
        print(f"{name} ({body}; table events: {', '.join(case['table_events']) or 'none'})")
        print("          " + " ".join(f"{k.removesuffix('_m').removesuffix('_m_s'):>10}"
                                      for k in figures["coupled"]))
        for row in ("coupled", "table"):
            print(f"  {row:8}" + " ".join(f"{v:10.4f}" for v in figures[row].values()))
        print("  diff %  " + " ".join(f"{v:+10.2f}" for v in figures["difference_pct"].values()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("table", type=Path)
    parser.add_argument("runs", type=Path, nargs="+", help="coupled run directories")
    parser.add_argument("--out", type=Path, help="where the table-driven runs go (default: a temporary dir)")
    args = parser.parse_args()
    result = compare(args.table, args.runs, args.out or Path(tempfile.mkdtemp(prefix="table-check-")))
    print_table(result)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
