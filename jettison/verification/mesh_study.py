"""The mesh-convergence study from three run directories: the table and uncertainty.json.

    python -m jettison.verification.mesh_study DRAFT_RUN COARSE_RUN MEDIUM_RUN [--out FILE]
        [--scatter FRACTION]

Each RUN is a `jettison run` directory of the same setup on a coarser-to-finer preset
(config/verification/mesh-*.toml, config/standard.toml). Prints the docs/verification.md
table (every booster figure at t_end per mesh, the observed order, the extrapolated
value, the GCI of the two finer meshes) and writes the study (default
config/verification/uncertainty.json) that summary.json quotes from (uncertainty.py).
Each figure at 1.1 s also carries the remesh scatter (docs/verification.md, "How much
the 1.1 s answer moves when nothing physical changes"), which no single run shows: the
study also gives the range of the order and the GCIs when each value moves by its
scatter (gci.scatter_range): SCATTER per figure, or `--scatter` for all.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from jettison.interface.mcap_reader import read_messages

from .gci import scatter_range, three_mesh
from .uncertainty import figures_of, fingerprint

ROOT = Path(__file__).resolve().parents[2]
T0_KEYS = ("iterations", "residual_drop", "stopped_on")
# Relative run-to-run scatter of each figure at 1.1 s: the larger booster's standard
# deviation over three coupled coarse runs of the standard case that differ only in a
# setting that moves the loads by < 1e-9 before the first remesh (25 December 2026, the
# quarter domain: dual_cfl 1000, 999.999 and 1000.001). Draft scatters about twice as
# much, medium less; one value per figure for all three.
SCATTER = {"dX_m": 3.5e-4, "dY_m": 8.1e-4, "dVx_m_s": 7.3e-4, "dVy_m_s": 6.1e-3, "r_rad_s": 1.7e-3,
           "yaw_deg": 1.8e-3}


def steady_of(run_dir: Path) -> dict:
    """The CFD's steady event's detail: the t0 mesh's cells and how its flow ended
    (iterations, residual_drop, stopped_on where the run recorded it)."""
    for rec in read_messages(run_dir / "run.mcap", ["events/cfd"]):
        if rec.message["kind"] == "steady":
            return dict(rec.message["detail"])
    raise ValueError(f"{run_dir}: no steady event of the CFD: not a coupled run")


def study(run_dirs: list[Path], scatter: float | None = None) -> dict:
    """The study of three runs, coarsest first; scatter: one relative scatter for every
    figure instead of SCATTER's."""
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
        figures[body] = {name: _figure(name, per_mesh, presets, cells,
                                       SCATTER.get(name, 0.0) if scatter is None else scatter)
                         for name in per_mesh[presets[0]]}
    return {"reference": "docs/verification.md#mesh-convergence", "fingerprint": prints.pop(),
            "presets": cells, "t0_flow": {p: {k: t0.get(k) for k in T0_KEYS} for p, t0 in steady.items()},
            "t_end_s": runs[0][1]["t_end"], "figures": figures,
            "commands": [f"jettison run {s['meta']['files'][-1]}" for s, _, _ in runs]}


def _figure(name: str, per_mesh: dict, presets: list[str], cells: dict, scatter: float) -> dict:
    coarse, medium, fine = presets  # coarsest first
    values = {p: per_mesh[p][name] for p in presets}
    finest_first = ((values[fine], values[medium], values[coarse]),
                    (cells[fine], cells[medium], cells[coarse]))
    result = three_mesh(*finest_first)
    if result is None:
        return {"values": values, "order": None, "extrapolated": None, "gci": {}, "oscillatory": False,
                "scatter_range": None}
    moved = scatter_range(*finest_first, scatter)
    return {"values": values, "order": result.order, "extrapolated": result.extrapolated,
            "gci": {fine: result.gci_fine, medium: result.gci_medium}, "oscillatory": result.oscillatory,
            "scatter_range": None if moved is None else {
                "scatter": scatter, "order": moved["order"],
                "gci": {fine: moved["gci_fine"], medium: moved["gci_medium"]}}}


def table(result: dict) -> str:
    presets = list(result["presets"])
    head = ("| body | figure | " + " | ".join(f"{p} ({result['presets'][p]} cells)" for p in presets)
            + " | p | extrapolated | GCI " + presets[1] + " | GCI " + presets[2]
            + " | p, GCI " + presets[1] + " with each value ± its scatter |")
    lines = [head, "|" + "---|" * (len(presets) + 7)]
    for body, figures in result["figures"].items():
        for name, f in figures.items():
            gci = [f["gci"].get(p) for p in presets[1:]]
            lines.append(f"| {body} | {name} | " + " | ".join(f"{f['values'][p]:.5g}" for p in presets)
                         + f" | {_g(f['order'], '.2f')}{' (osc.)' if f['oscillatory'] else ''}"
                         + f" | {_g(f['extrapolated'], '.5g')} | "
                         + " | ".join("–" if g is None else f"{100 * g:.2f} %" for g in gci)
                         + f" | {_moved(f, presets[1])} |")
    return "\n".join(lines)


def _moved(figure: dict, preset: str) -> str:
    moved = figure.get("scatter_range")
    if not moved:
        return "–"
    (p_lo, p_hi), (g_lo, g_hi) = moved["order"], moved["gci"][preset]
    return f"{p_lo:.2f} to {p_hi:.2f}, {100 * g_lo:.1f} to {100 * g_hi:.1f} % (±{100 * moved['scatter']:g} %)"


def _g(value, spec: str) -> str:
    return "–" if value is None else format(value, spec)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs=3, type=Path, help="run directories, coarsest preset first")
    parser.add_argument("--out", type=Path, default=ROOT / "config" / "verification" / "uncertainty.json")
    parser.add_argument("--scatter", type=float, default=None,
                        help="relative run-to-run scatter of every figure (default: SCATTER's, per figure)")
    args = parser.parse_args(argv)
    result = study(args.runs, args.scatter)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(table(result))
    for preset, t0 in result["t0_flow"].items():
        print(f"t0 flow {preset}: {t0['iterations']} iterations, {t0['residual_drop']} orders, "
              f"stopped on {t0['stopped_on'] or 'the residual or the cap (not recorded)'}")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
