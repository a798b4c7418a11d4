"""A study's statistics (DIR/stats.json), over its completed cases.

- `samples`, `completed`, `failed`: case counts.
- `recontacts`, `p_recontact`: the completed cases with a contact event, and their
  fraction of `recontact_watched`, the completed cases whose clearance was watched.
- `p_recontact_ci95` [low, high]: the Clopper–Pearson ("exact") 95 % interval of the
  re-contact probability: with k of n, low is the 2.5 % quantile of Beta(k, n - k + 1)
  and high the 97.5 % quantile of Beta(k + 1, n - k) (0 and 1 at the ends). It holds
  its coverage for every n and p, where the normal approximation fails for the small
  p a safe design has; 0 re-contacts in n cases gives [0, 1 - 0.025^(1/n)].
- `min_clearance_m` {p1, p5, p50, p95, p99, min, max}: the least clearance of each
  case, its percentiles (linear interpolation between order statistics).
- `bodies` {body: {figure: percentiles}}: the same for each body's figure at t_end
  (results.py: ΔX, ΔY, ΔZ, ΔV, rates, yaw).
- `rank_correlation_min_clearance` {input: {rho, p_value, n}}: Spearman's rank
  correlation of each numeric input with the min clearance; None where an input does
  not vary.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .results import BODY_FIGURES, INPUT

PERCENTILES = (1, 5, 50, 95, 99)


def clopper_pearson(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    from scipy.stats import beta

    if n <= 0:
        return 0.0, 1.0
    tail = (1.0 - confidence) / 2.0
    low = 0.0 if k == 0 else float(beta.ppf(tail, k, n - k + 1))
    high = 1.0 if k == n else float(beta.ppf(1.0 - tail, k + 1, n - k))
    return low, high


def percentiles(values: list) -> dict | None:
    data = np.array([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if data.size == 0:
        return None
    out = {f"p{p}": float(q) for p, q in zip(PERCENTILES, np.percentile(data, PERCENTILES), strict=True)}
    return {**out, "min": float(data.min()), "max": float(data.max())}


def study_stats(columns: dict[str, list]) -> dict:
    n_cases = len(columns.get("case", []))
    done = [i for i, s in enumerate(columns.get("status", [])) if s == "completed"]

    def completed(name: str) -> list:
        values = columns.get(name, [None] * n_cases)
        return [values[i] for i in done]

    watched = [v for v in completed("recontact") if v is not None]
    recontacts = sum(1 for v in watched if v)
    low, high = clopper_pearson(recontacts, len(watched))
    return {
        "samples": n_cases, "completed": len(done), "failed": n_cases - len(done),
        "recontacts": recontacts, "recontact_watched": len(watched),
        "p_recontact": recontacts / len(watched) if watched else None,
        "p_recontact_ci95": [low, high] if watched else None,
        "min_clearance_m": percentiles(completed("min_clearance_m")),
        "bodies": body_percentiles(columns, completed),
        "rank_correlation_min_clearance": rank_correlations(columns, completed),
    }


def body_percentiles(columns: dict[str, list], completed) -> dict:
    out: dict[str, dict] = {}
    for name in columns:
        body, _, figure = name.rpartition(".")
        if figure in BODY_FIGURES and body and not name.startswith(INPUT):
            out.setdefault(body, {})[figure] = percentiles(completed(name))
    return out


def rank_correlations(columns: dict[str, list], completed) -> dict:
    from scipy.stats import spearmanr

    clearance = completed("min_clearance_m")
    out: dict[str, Any] = {}
    for name in columns:
        if not name.startswith(INPUT):
            continue
        pairs = [(x, y) for x, y in zip(completed(name), clearance, strict=True)
                 if _number(x) and _number(y)]
        xs, ys = (np.array(v, dtype=float) for v in zip(*pairs, strict=True)) if pairs else ([], [])
        if len(pairs) < 3 or np.ptp(xs) == 0 or np.ptp(ys) == 0:
            out[name[len(INPUT):]] = None
            continue
        result = spearmanr(xs, ys)
        out[name[len(INPUT):]] = {"rho": float(result.statistic), "p_value": float(result.pvalue),
                                  "n": len(pairs)}
    return out


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def describe(stats: dict) -> str:
    """The statistics as the command prints them at the end."""
    lines = [f"{stats['samples']} cases: {stats['completed']} completed, {stats['failed']} failed"]
    if stats["p_recontact"] is not None:
        low, high = stats["p_recontact_ci95"]
        lines.append(f"re-contact in {stats['recontacts']} of {stats['recontact_watched']}: "
                     f"P = {stats['p_recontact']:.4g}, 95 % interval [{low:.4g}, {high:.4g}] "
                     "(Clopper-Pearson)")
    if stats["min_clearance_m"]:
        q = stats["min_clearance_m"]
        lines.append("min clearance m: " + ", ".join(f"{k} {v:.4g}" for k, v in q.items()))
    for body, figures in stats["bodies"].items():
        shown = {f: q for f, q in figures.items() if q and f in ("dY_m", "dVy_m_s", "yaw_deg", "r_rad_s")}
        for figure, q in shown.items():
            lines.append(f"{body}.{figure}: p5 {q['p5']:.4g}, p50 {q['p50']:.4g}, p95 {q['p95']:.4g}")
    strongest = sorted(((abs(c["rho"]), k, c["rho"]) for k, c in
                        stats["rank_correlation_min_clearance"].items() if c), reverse=True)[:5]
    if strongest:
        lines.append("rank correlation with min clearance: "
                     + ", ".join(f"{k} {rho:+.3f}" for _, k, rho in strongest))
    return "\n".join(lines)
