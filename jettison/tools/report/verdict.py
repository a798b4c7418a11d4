"""The answer first: did anything touch, how close, how fast apart, how much yaw.

Per run:
  re-contact     yes when the dynamics logged a `contact` event or any recorded
                 clearance/* distance is <= 0 (the bodies start apart: a touch is a
                 re-contact); the [safety] min_clearance margin is checked beside it;
  min clearance  the smallest recorded clearance/* distance over every pair and step,
                 its time, its pair (pairs equal to 1e-9 m named together) and where on
                 the bodies (closest.py, at that step's
                 poses: the station from each nose);
  per moving body at the last recorded step, relative to the reference body (the core)
                 in its frame, exactly as summary.json reports them
                 (frames.relative_motion): ΔX, ΔY [m], ΔVy [m/s], yaw [deg] and the
                 yaw rate r [rad/s] (body rate about the body's own z);
  uncertainty    the `uncertainty` entry of summary.json beside the MCAP, when the run
                 carries one (e.g. a grid-convergence band per figure), shown as given.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from .closest import ClosestPoints, closest_points
from .histories import RunHistory

TIE_M = 1e-9  # pairs whose minima differ by less are equally close (mirror symmetry)

# Per moving body: (key, label, unit, value from the last row)
BODY_FIGURES = (
    ("dX", "ΔX", "m", lambda run, b: run.relative[b].position[-1, 0]),
    ("dY", "ΔY", "m", lambda run, b: run.relative[b].position[-1, 1]),
    ("dVy", "ΔVy", "m/s", lambda run, b: run.relative[b].velocity[-1, 1]),
    ("yaw_deg", "yaw", "deg", lambda run, b: run.relative[b].yaw_deg[-1]),
    ("r", "yaw rate r", "rad/s", lambda run, b: run.bodies[b].angular_velocity_body[-1, 2]),
)


@dataclass
class MinClearance:
    pair: str
    value_m: float
    t: float
    where: ClosestPoints | None = None


@dataclass
class Verdict:
    label: str
    t_end: float
    recontact: bool
    contacts: list[dict]  # the contact events, and the first step at or below 0 per pair
    threshold_m: float  # [safety] min_clearance
    min_clearance: MinClearance | None
    bodies: dict[str, dict[str, float]] = field(default_factory=dict)  # body -> key -> value
    uncertainty: object = None
    reference: str = "the world"  # what the body figures are relative to

    @property
    def safe_margin(self) -> bool | None:
        if self.min_clearance is None:
            return None
        return self.min_clearance.value_m >= self.threshold_m and not self.recontact


def _pose(run: RunHistory, body: str, i: int):
    if body in run.bodies:
        history = run.bodies[body]
        return history.position_world[i], history.orientation_wxyz[i]
    table = run.scenario["bodies"][body]  # a reference body that publishes no state
    return table["cm_world"], table["orientation_wxyz"]


def _min_clearance(run: RunHistory) -> MinClearance | None:
    """The smallest recorded distance; pairs within TIE_M of it (a mirror-symmetric run)
    are named together, and the location is given for the first of them."""
    lowest = {}
    for pair, distance in sorted(run.clearance.items()):
        finite = np.where(np.isnan(distance), np.inf, distance)
        if np.isfinite(finite).any():
            i = int(np.argmin(finite))
            lowest[pair] = (float(finite[i]), i)
    if not lowest:
        return None
    value = min(v for v, _i in lowest.values())
    tied = [p for p, (v, _i) in lowest.items() if v - value <= TIE_M]
    pair, i = tied[0], lowest[tied[0]][1]
    names = tuple(pair.split("-", 1))
    where = None
    if len(names) == 2 and all(n in run.scenario["bodies"] for n in names):
        where = closest_points(run.scenario, names, {n: _pose(run, n, i) for n in names})
    return MinClearance(", ".join(tied), lowest[pair][0], float(run.t[i]), where)


def _touches(run: RunHistory) -> list[dict]:
    found = [{"t": e["t"], "pair": e["name"], "how": "contact event"}
             for e in run.events if e["kind"] == "contact"]
    for pair, distance in sorted(run.clearance.items()):
        touching = np.nonzero(distance <= 0.0)[0]
        if len(touching):
            found.append({"t": float(run.t[touching[0]]), "pair": pair,
                          "how": f"clearance {distance[touching[0]]:.4g} m"})
    return sorted(found, key=lambda c: c["t"])


def read_uncertainty(run: RunHistory):
    """summary.json's `uncertainty` beside the MCAP (None without one or when unreadable)."""
    path = run.path.parent / "summary.json"
    try:
        return json.loads(path.read_text()).get("uncertainty")
    except (OSError, ValueError, AttributeError):
        return None


def verdict(run: RunHistory) -> Verdict:
    contacts = _touches(run)
    threshold = float((run.scenario.get("safety") or {}).get("min_clearance", 0.0))
    t_end = float(run.t[-1]) if len(run.t) else float("nan")
    out = Verdict(run.label, t_end, bool(contacts), contacts, threshold, _min_clearance(run),
                  uncertainty=read_uncertainty(run), reference=run.reference_body or "the world")
    if len(run.t):
        out.bodies = {b: {key: float(get(run, b)) for key, _l, _u, get in BODY_FIGURES}
                      for b in sorted(run.relative)}
    return out


@dataclass(frozen=True)
class Row:
    """One line of the verdict table: a value per run (numbers where comparable) and,
    with several runs, each run's difference from the first."""

    label: str
    cells: list[str]
    values: list[float | None]
    alarm: list[bool] = field(default_factory=list)  # cells to mark (a re-contact)

    def differences(self) -> list[float | None]:
        first = self.values[0]
        return [None if first is None or v is None else v - first for v in self.values[1:]]


def _number(value: float | None, fmt: str) -> str:
    return "–" if value is None or not np.isfinite(value) else format(value, fmt)


def _recontact_cell(v: Verdict) -> str:
    if not v.recontact:
        return "no"
    first = v.contacts[0]
    return f"YES: {first['pair']} at t = {first['t']:.4f} s ({first['how']})"


def _clearance_rows(verdicts: list[Verdict]) -> list[Row]:
    mins = [v.min_clearance for v in verdicts]
    value = [None if m is None else m.value_m for m in mins]
    when = [None if m is None else m.t for m in mins]
    margin = ["–" if v.safe_margin is None else
              (f"met (≥ {v.threshold_m:g} m)" if v.safe_margin else f"NOT met (< {v.threshold_m:g} m)")
              for v in verdicts]
    return [
        Row("minimum clearance [m]", [_number(x, ".4f") for x in value], value),
        Row("  at t [s]", [_number(x, ".4f") for x in when], when),
        Row("  pair", ["–" if m is None else m.pair for m in mins], [None] * len(mins)),
        Row("  where", ["not known" if m is None or m.where is None else m.where.describe()
                        for m in mins], [None] * len(mins)),
        Row("[safety] min_clearance", margin, [None] * len(mins),
            [v.safe_margin is False for v in verdicts]),
    ]


def _body_rows(verdicts: list[Verdict]) -> list[Row]:
    rows = []
    bodies = sorted({b for v in verdicts for b in v.bodies})
    for body in bodies:
        for key, label, unit, _get in BODY_FIGURES:
            values = [v.bodies.get(body, {}).get(key) for v in verdicts]
            rows.append(Row(f"{body} {label} [{unit}]", [_number(x, ".4f") for x in values], values))
    return rows


def _flatten(value, prefix: str = "") -> dict[str, str]:
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            out.update(_flatten(v, f"{prefix}{k} / "))
        return out
    return {prefix.rstrip(" /") or "band": json.dumps(value)}


def _uncertainty_rows(verdicts: list[Verdict]) -> list[Row]:
    flat = [_flatten(v.uncertainty) if v.uncertainty is not None else {} for v in verdicts]
    keys = sorted({k for f in flat for k in f})
    return [Row(f"uncertainty: {k}", [f.get(k, "–") for f in flat], [None] * len(flat)) for k in keys]


def verdict_rows(verdicts: list[Verdict], with_bodies: bool = True) -> list[Row]:
    """The verdict table, top to bottom: the answer, then (with_bodies) the figures per
    body, then the uncertainty bands."""
    ends = [v.t_end for v in verdicts]
    return ([Row("re-contact", [_recontact_cell(v) for v in verdicts], [None] * len(verdicts),
                 [v.recontact for v in verdicts])]
            + _clearance_rows(verdicts)
            + [Row("t_end [s]", [_number(x, ".4f") for x in ends], ends)]
            + (_body_rows(verdicts) if with_bodies else []) + _uncertainty_rows(verdicts))


def headline(v: Verdict) -> str:
    """One sentence: the answer for one run."""
    touch = "RE-CONTACT" if v.recontact else "no re-contact"
    m = v.min_clearance
    if m is None:
        return f"{v.label}: {touch}; no clearance recorded"
    return f"{v.label}: {touch}; minimum clearance {m.value_m:.4f} m at t = {m.t:.4f} s ({m.pair})"
