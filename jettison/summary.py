"""summary.json: what scripts read after a run, built from the recorded MCAP.

Keys: scenario, status, error, t_end, steps, wall_time_s, events [{t, kind, name}],
bodies {NAME: {t, position, velocity, angular_velocity, yaw_deg}} where position and
velocity are the CM's relative to the reference body (the core where there is one,
else the world) in that body's frame, angular_velocity the body rates (p, q, r) in
rad/s in the body's own frame, all at the final time; min_clearance {"A-B":
{value, t}}; uncertainty (the mesh study's GCI band per booster figure where the run's
setup was studied, else null: jettison/verification/uncertainty.py); recording {complete,
messages, skipped}; timing {<participant>_s: wall
time spent in its steps, initial_stage_s, stepping_s, bus_s, and for a CFD run cfd_t0_s,
cfd_flow_s, cfd_mesh_motion_s, cfd_remesh_s (see `timing`)}; remeshes (the number of
remesh events).

`steps` counts the steps every stepping participant finished (a failed step is not
one). The file is strict JSON (`to_json`): a figure that is not finite (a run that
blew up) is written as null, and `non_finite` lists the dotted keys where that was so.
Times are given to 12 significant digits, so that t_end = 1.1 does not read
1.0999999999999999 after 1100 additions of the step.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from jettison.interface import frames, topics
from jettison.interface.mcap_reader import is_complete, read_messages
from jettison.verification import uncertainty

WORLD_STATE = {"position_world": np.zeros(3), "velocity_world": np.zeros(3),
               "angular_velocity_world": np.zeros(3),
               "orientation_wxyz": np.array([1.0, 0.0, 0.0, 0.0])}


class Collector:
    """What summary.json is made of, gathered message by message in the recorded order:
    from the MCAP (`build`), or live by an in-process run, which has every message decoded
    already and so need not read its recording back."""

    KINDS = ("state/*", "events/*", "clearance/*", "participants/*/done")

    def __init__(self) -> None:
        self.found = {"states": {}, "events": [], "clearance": {}, "done": {}, "count": 0,
                      "compute_s": {}, "skipped": {}, "initial_s": {}, "sent_ns": [], "initial_sent_ns": [],
                      "cfd_timing": {}}
        self._kind: dict[str, str | None] = {}  # key -> the first of KINDS it matches

    def kind_of(self, suffix: str) -> str | None:
        if suffix not in self._kind:
            self._kind[suffix] = next((k for k in self.KINDS if topics.matches(k, suffix)), None)
        return self._kind[suffix]

    def add(self, suffix: str, m: dict) -> None:
        found = self.found
        found["count"] += 1
        kind = self.kind_of(suffix)
        if kind == "state/*":
            found["states"][m["body"]] = m
        elif kind == "events/*":
            found["events"].append({"t": m["event_t"], "kind": m["kind"], "name": m["name"]})
            if m["kind"] == "cfd_timing":
                found["cfd_timing"] = m["detail"]
        elif kind == "clearance/*":
            best = found["clearance"].get(m["pair"])
            if best is None or m["distance"] < best["value"]:
                found["clearance"][m["pair"]] = {"value": m["distance"], "t": m["t"]}
        elif kind == "participants/*/done":
            _count_done(found, suffix.split("/")[1], m)


def _collect(mcap_path: Path) -> dict:
    collector = Collector()
    for rec in read_messages(mcap_path, skipped=collector.found["skipped"]):
        collector.add(rec.suffix, rec.message)
    return collector.found


def _count_done(found: dict, name: str, done: dict) -> None:
    found["compute_s"][name] = found["compute_s"].get(name, 0.0) + done["compute_s"]
    found["done"].setdefault(name, set()).add(done["step"])
    if done["step"] < 0:
        found["initial_s"][name] = done["compute_s"]
        found["initial_sent_ns"].append(done["sent_ns"])
    else:
        found["sent_ns"].append(done["sent_ns"])


def timing(found: dict) -> dict:
    """Wall time inside each participant's steps (`<name>_s`, the initial stage included),
    and the split of the run: the initial stage (the slowest participant's, e.g. the t0
    flow), the stepping's wall time, the part of it in no participant's step (bus and
    waiting), and the CFD's own parts (flow, mesh motion, and mesh generation: the t0 mesh,
    made in setup, and the remeshes; from its timing event)."""
    out = {f"{name}_s": round(v, 3) for name, v in sorted(found["compute_s"].items())}
    sent = found["sent_ns"]
    if sent:
        # From the end of the initial stage (no step starts before every participant has
        # finished it), so that the first step's own time counts; a recording without
        # the initial stage's dones starts at the first step's.
        start = max(found["initial_sent_ns"], default=min(sent))
        stepping = (max(sent) - start) / 1e9
        in_steps = sum(found["compute_s"].values()) - sum(found["initial_s"].values())
        out.update(initial_stage_s=round(max(found["initial_s"].values(), default=0.0), 3),
                   stepping_s=round(stepping, 3), bus_s=round(max(stepping - in_steps, 0.0), 3))
    cfd = found["cfd_timing"]
    if cfd:
        out.update(cfd_t0_s=cfd["steady_s"], cfd_flow_s=cfd["cfd_s"], cfd_mesh_motion_s=cfd["motion_s"],
                   cfd_remesh_s=cfd["remesh_s"])
    return out


def steps_finished(done: dict[str, set[int]]) -> int:
    """Steps (>= 0: the initial stage is -1) that every stepping participant reported done."""
    if not done:
        return 0
    return len(set.intersection(*done.values()) - {-1})


def tidy_time(t: float | None) -> float | None:
    """t to 12 significant digits: the sum of n steps carries round-off in its last bits."""
    return None if t is None or not math.isfinite(t) else float(f"{t:.12g}")


def body_entry(state: dict, ref: dict) -> dict:
    rel = frames.relative_motion(ref, state)
    return {"t": tidy_time(state["t"]), "position": rel["position"].tolist(),
            "velocity": rel["velocity"].tolist(),
            "angular_velocity": np.asarray(state["angular_velocity_body"]).tolist(),
            "yaw_deg": rel["yaw_deg"]}


def build(mcap_path: Path, scenario: dict, status: str, error: str, wall_s: float,
          collected: Collector | None = None) -> dict:
    """summary.json's content from the recording (or from what `collected` gathered of the
    same messages as they were recorded)."""
    out = {"scenario": scenario["run"]["name"], "status": status, "error": error,
           "t_end": None, "steps": 0, "wall_time_s": wall_s, "events": [], "bodies": {},
           "min_clearance": {}, "recording": {"complete": False, "messages": 0, "skipped": {}}}
    if not mcap_path.exists():
        out["error"] = error or "no recording was written"
        return out
    found = collected.found if collected is not None else _collect(mcap_path)
    ref_name = scenario["run"]["reference_body"]
    ref = WORLD_STATE
    if ref_name:
        ref = found["states"].get(ref_name) or fixed_reference(scenario["bodies"][ref_name])
    out["bodies"] = {n: body_entry(s, ref) for n, s in sorted(found["states"].items())}
    out["t_end"] = tidy_time(max((s["t"] for s in found["states"].values()), default=None))
    out["steps"] = steps_finished(found["done"])
    out["events"] = sorted(found["events"], key=lambda e: e["t"])
    out["min_clearance"] = found["clearance"]
    out["recording"] = {"complete": is_complete(mcap_path), "messages": found["count"],
                        "skipped": found["skipped"]}
    out["timing"] = timing(found)
    out["remeshes"] = sum(1 for e in found["events"] if e["kind"] == "remesh")
    out["uncertainty"] = uncertainty.for_run(scenario)
    return out


def fixed_reference(body: dict) -> dict:
    """A reference body that publishes no state stays where the scenario put it."""
    return {**WORLD_STATE, "position_world": np.asarray(body["cm_world"], float),
            "orientation_wxyz": np.asarray(body["orientation_wxyz"], float)}


def to_json(summary: dict) -> str:
    """summary.json's text: strict JSON, every non-finite number null and named in
    `non_finite` (json.dumps would write bare NaN, which no JSON reader accepts)."""
    bad: list[str] = []
    clean = _finite_or_null(summary, "", bad)
    if bad:
        clean["non_finite"] = bad
    return json.dumps(clean, indent=2, allow_nan=False)


def _finite_or_null(value, path: str, bad: list[str]):
    if isinstance(value, dict):
        return {k: _finite_or_null(v, f"{path}.{k}" if path else str(k), bad) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite_or_null(v, f"{path}[{i}]", bad) for i, v in enumerate(value)]
    if isinstance(value, float | np.floating) and not math.isfinite(value):
        bad.append(path)
        return None
    return value.item() if isinstance(value, np.generic) else value
