"""The results table: one row per case, read from each case's summary.json.

Columns:
- `case`, `status` (completed | failed), `error`, `host` (where it ran), `wall_s`.
- `in:<key>` for each input, as the study names it: the value a sweep set, or a Monte
  Carlo draw (the offset or fraction for `apply = "offset" | "relative"`).
- `t_end_s`, `steps`.
- per body other than the reference body, at the final time and relative to the
  reference body in its frame (summary.json's `bodies`): `<body>.dX_m`, `dY_m`, `dZ_m`,
  `dVx_m_s`, `dVy_m_s`, `dVz_m_s`, the body rates `p_rad_s`, `q_rad_s`, `r_rad_s`
  (body frame) and `yaw_deg`.
- `min_clearance_m`, `min_clearance_t_s`, `min_clearance_pair`: the least clearance
  of any pair and when; `clearance.<pair>.min_m`, `.t_s` for each pair.
- `recontact`: a contact event was logged (a pair that had begun to separate touched
  again), `contacts`: how many; empty where no clearance is watched (no pair of joined
  bodies of revolution), since there no contact could be seen.
- `event.<kind>.<name>.t_s`: the time of each event's first occurrence.

Written as DIR/results.csv and DIR/results.parquet (pyarrow).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

FIGURES = {"position": ("dX_m", "dY_m", "dZ_m"), "velocity": ("dVx_m_s", "dVy_m_s", "dVz_m_s"),
           "angular_velocity": ("p_rad_s", "q_rad_s", "r_rad_s")}
BODY_FIGURES = (*FIGURES["position"], *FIGURES["velocity"], *FIGURES["angular_velocity"], "yaw_deg")
INPUT = "in:"


def row(case_id: str, inputs: dict, record: dict, reference_body: str | None) -> dict:
    out = {"case": case_id, "status": record["status"], "error": record.get("error", ""),
           "host": record.get("host", ""), "wall_s": record.get("wall_s")}
    out.update({INPUT + k: v for k, v in inputs.items()})
    summary = record.get("summary") or {}
    out["t_end_s"], out["steps"] = summary.get("t_end"), summary.get("steps")
    for name, body in sorted(summary.get("bodies", {}).items()):
        if name != reference_body:
            out.update(body_figures(name, body))
    out.update(clearance_figures(summary.get("min_clearance", {})))
    # Contact is watched only where clearance is (joined bodies of revolution): elsewhere unknown.
    watched = bool(summary.get("min_clearance"))
    contacts = [e for e in summary.get("events", []) if e["kind"] == "contact"]
    out["recontact"] = bool(contacts) if watched else None
    out["contacts"] = len(contacts) if watched else None
    for event in summary.get("events", []):
        out.setdefault(f"event.{event['kind']}.{event['name']}.t_s", event["t"])
    return out


def body_figures(name: str, body: dict) -> dict:
    out = {}
    for field, columns in FIGURES.items():
        out.update({f"{name}.{c}": float(v) for c, v in zip(columns, body[field], strict=True)})
    out[f"{name}.yaw_deg"] = float(body["yaw_deg"])
    return out


def clearance_figures(pairs: dict) -> dict:
    out: dict[str, Any] = {"min_clearance_m": None, "min_clearance_t_s": None, "min_clearance_pair": None}
    for pair, best in sorted(pairs.items()):
        out[f"clearance.{pair}.min_m"], out[f"clearance.{pair}.t_s"] = best["value"], best["t"]
        if out["min_clearance_m"] is None or best["value"] < out["min_clearance_m"]:
            out.update(min_clearance_m=best["value"], min_clearance_t_s=best["t"], min_clearance_pair=pair)
    return out


def table(rows: list[dict]) -> dict[str, list]:
    """Columns (in first-seen order) of equal length; a value a row lacks is None, numbers
    of one column share one type, and array values are JSON text."""
    names: list[str] = []
    for r in rows:
        names += [k for k in r if k not in names]
    columns = {n: [_cell(r.get(n)) for r in rows] for n in names}
    for name, values in columns.items():
        numbers = [v for v in values if v is not None]
        kinds = {type(v) for v in numbers}
        if kinds <= {int, float} and float in kinds:
            columns[name] = [None if v is None else float(v) for v in values]
        elif len(kinds) > 1:  # mixed (a set of values of several types): one type, text
            columns[name] = [None if v is None else str(v) for v in values]
    return columns


def _cell(value: Any) -> Any:
    return json.dumps(value) if isinstance(value, (list, dict)) else value


def write(rows: list[dict], out_dir: Path) -> dict[str, list]:
    columns = table(rows)
    write_csv(columns, out_dir / "results.csv")
    write_parquet(columns, out_dir / "results.parquet")
    return columns


def write_csv(columns: dict[str, list], path: Path) -> None:
    n = len(next(iter(columns.values()), []))
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(columns)
        for i in range(n):
            writer.writerow(["" if c[i] is None else _csv_value(c[i]) for c in columns.values()])


def _csv_value(v: Any) -> Any:
    return repr(v) if isinstance(v, float) and math.isfinite(v) else v


def write_parquet(columns: dict[str, list], path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    pq.write_table(pa.table(columns), path)
