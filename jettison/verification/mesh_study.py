"""The mesh-convergence study from three run directories: the table and uncertainty.json.

    python -m jettison.verification.mesh_study DRAFT_RUN COARSE_RUN MEDIUM_RUN [--out FILE]

Each RUN is a `jettison run` directory of the same setup on a coarser-to-finer preset
(config/verification/mesh-*.toml, config/standard.toml). Prints the docs/verification.md
table (every booster figure at t_end per mesh, the observed order, the extrapolated
value, the GCI of the two finer meshes) and writes the study (default
config/verification/uncertainty.json) that summary.json quotes from (uncertainty.py).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from jettison.interface.mcap_reader import read_messages

from .gci import three_mesh
from .uncertainty import figures_of, fingerprint

ROOT = Path(__file__).resolve().parents[2]
T0_KEYS = ("iterations", "residual_drop", "stopped_on")


def steady_of(run_dir: Path) -> dict:
    """The CFD's steady event's detail: the t0 mesh's cells and how its flow ended
    (iterations, residual_drop, stopped_on where the run recorded it)."""
    for rec in read_messages(run_dir / "run.mcap", ["events/cfd"]):
        if rec.message["kind"] == "steady":
            return dict(rec.message["detail"])
    raise ValueError(f"{run_dir}: no steady event of the CFD: not a coupled run")


def study(run_dirs: list[Path]) -> dict:
    runs = [(json.loads((d / "scenario.json").read_text()), json.loads((d / "summary.json").read_text()), d)
            for d in run_dirs]
    prints = {fingerprint(s) for s, _, _ in runs}
    if len(prints) != 1:
        raise ValueError("the runs are not of one setup (their scenarios differ beyond the preset)")
    presets = [s["cfd"]["preset"] for s, _, _ in runs]
    steady = {p: steady_of(d) for p, (_, _, d) in zip(presets, runs, strict=True)}
    cells = {p: int(t0["cells"]) for p, t0 in steady.items()}
    figures: dict[str, dict] = {}
    for body in runs[0][1]["bodies"]:
        if body == runs[0][0]["run"]["reference_body"]:
            continue
        per_mesh = {p: figures_of(summary["bodies"][body])
                    for p, (_, summary, _) in zip(presets, runs, strict=True)}
        figures[body] = {name: _figure(name, per_mesh, presets, cells) for name in per_mesh[presets[0]]}
    return {"reference": "docs/verification.md#mesh-convergence", "fingerprint": prints.pop(),
            "presets": cells, "t0_flow": {p: {k: t0.get(k) for k in T0_KEYS} for p, t0 in steady.items()},
            "t_end_s": runs[0][1]["t_end"], "figures": figures,
            "commands": [f"jettison run {s['meta']['files'][-1]}" for s, _, _ in runs]}


def _figure(name: str, per_mesh: dict, presets: list[str], cells: dict) -> dict:
    coarse, medium, fine = presets  # coarsest first
    values = {p: per_mesh[p][name] for p in presets}
    result = three_mesh((values[fine], values[medium], values[coarse]),
                        (cells[fine], cells[medium], cells[coarse]))
    if result is None:
        return {"values": values, "order": None, "extrapolated": None, "gci": {}, "oscillatory": False}
    return {"values": values, "order": result.order, "extrapolated": result.extrapolated,
            "gci": {fine: result.gci_fine, medium: result.gci_medium}, "oscillatory": result.oscillatory}


def table(result: dict) -> str:
    presets = list(result["presets"])
    head = ("| body | figure | " + " | ".join(f"{p} ({result['presets'][p]} cells)" for p in presets)
            + " | p | extrapolated | GCI " + presets[1] + " | GCI " + presets[2] + " |")
    lines = [head, "|" + "---|" * (len(presets) + 6)]
    for body, figures in result["figures"].items():
        for name, f in figures.items():
            gci = [f["gci"].get(p) for p in presets[1:]]
            lines.append(f"| {body} | {name} | " + " | ".join(f"{f['values'][p]:.5g}" for p in presets)
                         + f" | {_g(f['order'], '.2f')}{' (osc.)' if f['oscillatory'] else ''}"
                         + f" | {_g(f['extrapolated'], '.5g')} | "
                         + " | ".join("–" if g is None else f"{100 * g:.2f} %" for g in gci) + " |")
    return "\n".join(lines)


def _g(value, spec: str) -> str:
    return "–" if value is None else format(value, spec)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs=3, type=Path, help="run directories, coarsest preset first")
    parser.add_argument("--out", type=Path, default=ROOT / "config" / "verification" / "uncertainty.json")
    args = parser.parse_args(argv)
    result = study(args.runs)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(table(result))
    for preset, t0 in result["t0_flow"].items():
        print(f"t0 flow {preset}: {t0['iterations']} iterations, {t0['residual_drop']} orders, "
              f"stopped on {t0['stopped_on'] or 'the residual or the cap (not recorded)'}")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
