"""A run's time histories as arrays, one row per coupling step.

Rows are the coupling steps n that have body states, led by the initial stage
(step -1: the states at t_start) where the run has one; every value is the one
recorded for step n (the state at t_n+1 = t_n + dt, the loads held over the next
step, the spring and joint states, the clearance). A key without a message at some
step holds NaN there.

Relative motion is the paper's: a body's CM relative to the reference body's CM
(scenario run.reference_body, the world when there is none), in the reference
body's frame, as seen from that rotating frame: position, velocity and yaw from
jettison.interface.frames.relative_motion, acceleration from
frames.relative_acceleration (the formulas are in that module's docstring).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from jettison.interface import frames, topics
from jettison.interface.frames import relative_acceleration
from jettison.summary import WORLD_STATE, fixed_reference

from ..progress import Progress
from ..runfile import check_readable, iter_decoded, read_scenario, total_messages

INITIAL_STEP = -1  # the initial stage: states (and loads) at t_start, before step 0
READ = ("state/*", "loads/*", "springs/*", "joints/*", "clearance/*", "events/*", "field/**")
STATE_VECTORS = ("position_world", "velocity_world", "acceleration_world", "angular_velocity_world",
                 "angular_velocity_body", "angular_acceleration_world")


@dataclass
class BodyHistory:
    position_world: np.ndarray  # (n, 3) m
    orientation_wxyz: np.ndarray  # (n, 4) body -> world, scalar first
    velocity_world: np.ndarray  # (n, 3) m/s
    acceleration_world: np.ndarray  # (n, 3) m/s²
    angular_velocity_world: np.ndarray  # (n, 3) rad/s
    angular_velocity_body: np.ndarray  # (n, 3) rad/s: p, q, r
    angular_acceleration_world: np.ndarray  # (n, 3) rad/s²


@dataclass
class Relative:
    position: np.ndarray  # (n, 3) m, in the reference body's frame
    velocity: np.ndarray  # (n, 3) m/s
    acceleration: np.ndarray  # (n, 3) m/s²
    yaw_deg: np.ndarray  # (n,)


@dataclass
class RunHistory:
    path: Path
    scenario: dict
    label: str
    steps: np.ndarray  # (n,) coupling step indices
    t: np.ndarray  # (n,) s
    bodies: dict[str, BodyHistory] = field(default_factory=dict)
    relative: dict[str, Relative] = field(default_factory=dict)  # moving bodies only
    loads: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)  # force/moment_world
    springs: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)  # force, extension
    joints: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    clearance: dict[str, np.ndarray] = field(default_factory=dict)  # pair -> distance (n,)
    events: list[dict] = field(default_factory=list)  # {t, kind, name}
    fields: list[dict] = field(default_factory=list)  # jettison.Field messages, in order

    @property
    def reference_body(self) -> str | None:
        return self.scenario["run"]["reference_body"]

    def shape_of(self, body: str) -> dict | None:
        return self.scenario["bodies"].get(body, {}).get("shape")


def _collect(path: Path, show_progress: bool) -> dict:
    """Latest message per (suffix, step), the events and the field messages."""
    by_key: dict[str, dict[int, dict]] = {}
    events, fields = [], []
    progress = Progress(f"reading {path.name}", total_messages(path, READ), show_progress)
    for n, (suffix, m) in enumerate(iter_decoded(path, READ), start=1):
        if topics.matches("events/*", suffix):
            events.append({"t": m["event_t"], "kind": m["kind"], "name": m["name"]})
        elif topics.matches("field/**", suffix):
            fields.append(m)
        elif m.get("step", -2) >= INITIAL_STEP:
            by_key.setdefault(suffix, {})[m["step"]] = m
        progress.update(n)
    progress.close()
    return {"by_key": by_key, "events": sorted(events, key=lambda e: e["t"]), "fields": fields}


def _column(rows: dict[int, dict], steps: np.ndarray, name: str, width: int | None) -> np.ndarray:
    shape = (len(steps),) if width is None else (len(steps), width)
    out = np.full(shape, np.nan)
    for i, n in enumerate(steps):
        if n in rows:
            out[i] = rows[n][name]
    return out


def _body(rows: dict[int, dict], steps: np.ndarray) -> BodyHistory:
    vectors = {name: _column(rows, steps, name, 3) for name in STATE_VECTORS}
    return BodyHistory(orientation_wxyz=_column(rows, steps, "orientation_wxyz", 4), **vectors)


def _state_at(history: BodyHistory, i: int) -> dict:
    return {"position_world": history.position_world[i], "velocity_world": history.velocity_world[i],
            "acceleration_world": history.acceleration_world[i],
            "angular_velocity_world": history.angular_velocity_world[i],
            "angular_acceleration_world": history.angular_acceleration_world[i],
            "orientation_wxyz": history.orientation_wxyz[i]}


def _reference_states(run: RunHistory) -> list[dict]:
    """The reference body's state at each row: recorded, fixed where the scenario put
    it when it publishes none, or the world frame when there is no reference body."""
    name = run.reference_body
    if name in run.bodies:
        return [_state_at(run.bodies[name], i) for i in range(len(run.t))]
    base = fixed_reference(run.scenario["bodies"][name]) if name else WORLD_STATE
    still = {**base, "acceleration_world": np.zeros(3), "angular_acceleration_world": np.zeros(3)}
    return [still] * len(run.t)


def _relative(run: RunHistory, body: str, refs: list[dict]) -> Relative:
    n = len(run.t)
    pos, vel, acc, yaw = np.full((n, 3), np.nan), np.full((n, 3), np.nan), \
        np.full((n, 3), np.nan), np.full(n, np.nan)
    for i, ref in enumerate(refs):
        state = _state_at(run.bodies[body], i)
        if np.isnan(state["position_world"]).any() or np.isnan(ref["position_world"]).any():
            continue
        rel = frames.relative_motion(ref, state)
        pos[i], vel[i], yaw[i] = rel["position"], rel["velocity"], rel["yaw_deg"]
        acc[i] = relative_acceleration(ref, state)
    return Relative(pos, vel, acc, yaw)


def _vector_group(by_key: dict, pattern: str, steps: np.ndarray, vectors: tuple, scalars: tuple):
    out = {}
    for suffix, rows in sorted(by_key.items()):
        if topics.matches(pattern, suffix):
            name = suffix.split("/", 1)[1]
            out[name] = {v: _column(rows, steps, v, 3) for v in vectors}
            out[name].update({s: _column(rows, steps, s, None) for s in scalars})
    return out


def load_history(path: str | Path, label: str | None = None,
                 show_progress: bool = False) -> RunHistory:
    path = check_readable(path)
    scenario = read_scenario(path)
    found = _collect(path, show_progress)
    by_key = found["by_key"]
    state_keys = sorted(k for k in by_key if topics.matches("state/*", k))
    steps = np.array(sorted({n for k in state_keys for n in by_key[k]}), dtype=np.int64)
    t = np.full(len(steps), np.nan)
    for k in state_keys:
        for i, n in enumerate(steps):
            if n in by_key[k]:
                t[i] = by_key[k][n]["t"]
    run = RunHistory(path, scenario, label or scenario["run"]["name"], steps, t,
                     events=found["events"], fields=found["fields"])
    run.bodies = {k.split("/", 1)[1]: _body(by_key[k], steps) for k in state_keys}
    refs = _reference_states(run)
    run.relative = {b: _relative(run, b, refs) for b in run.bodies if b != run.reference_body}
    run.loads = _vector_group(by_key, "loads/*", steps, ("force_world", "moment_world"), ())
    run.springs = _vector_group(by_key, "springs/*", steps, (), ("force", "extension"))
    run.joints = _vector_group(by_key, "joints/*", steps,
                               ("reaction_force_world", "reaction_moment_world"), ("engaged",))
    run.clearance = {name: group["distance"] for name, group in _vector_group(
        by_key, "clearance/*", steps, (), ("distance",)).items()}
    return run


def unique_labels(runs: list[RunHistory]) -> None:
    """Label runs by scenario name; add the file's folder where two names clash."""
    names = [r.label for r in runs]
    for r in runs:
        if names.count(r.label) > 1:
            r.label = f"{r.label} ({r.path.parent.name or r.path.stem})"
    seen: dict[str, int] = {}
    for r in runs:  # still equal (same folder names): number them
        seen[r.label] = seen.get(r.label, 0) + 1
        if seen[r.label] > 1:
            r.label = f"{r.label} #{seen[r.label]}"
