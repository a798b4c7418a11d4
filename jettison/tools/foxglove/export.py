"""`jettison export-foxglove RUN.mcap OUT.mcap`: a run as Foxglove can play it in 3D.

Foxglove does not decode msgpack, so the export writes JSON channels with the
Foxglove schemas (schemas.py), log_time = publish_time = the simulation time in ns:
  /tf      foxglove.FrameTransform, one per body per recorded step: parent "world",
           child the body's name, translation = CM position (world, m), rotation =
           the body -> world quaternion as {x, y, z, w}.
  /bodies  foxglove.SceneUpdate: each body's shape as a triangle list in its own
           frame (frame_locked), at the first step and every `scene_period_s`
           (so that seeking finds it).
  /loads   foxglove.SceneUpdate, where loads/* were recorded: per body an arrow for
           the force (red) and for the moment (blue), tail at the CM, in "world";
           lengths scaled so that the largest of the run is `arrow_max_m`.
  /events  foxglove.Log, one per event at its located time.
A body that publishes no state (a fixed reference) gets one transform at the first
step, from the scenario's pose.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType, Writer

from jettison.interface.shapes import revolution_from_scenario

from ..progress import Progress
from ..runfile import (
    check_readable,
    iter_decoded,
    iter_raw,
    message_counts,
    read_scenario,
    split_key,
    total_messages,
)
from .mesh import DEFAULT_AROUND, revolution_mesh
from .schemas import schema_bytes

READ = ("state/*", "loads/*", "events/*")
BODY_COLOR = {"r": 0.75, "g": 0.75, "b": 0.8, "a": 1.0}
FORCE_COLOR = {"r": 0.9, "g": 0.2, "b": 0.1, "a": 1.0}
MOMENT_COLOR = {"r": 0.1, "g": 0.3, "b": 0.9, "a": 1.0}
UNUSED_PRIMITIVES = ("cubes", "spheres", "cylinders", "lines", "texts", "models")
IDENTITY = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
CHANNELS = {"/tf": "foxglove.FrameTransform", "/bodies": "foxglove.SceneUpdate",
            "/loads": "foxglove.SceneUpdate", "/events": "foxglove.Log"}


@dataclass
class ExportOptions:
    scene_period_s: float = 0.1
    arrow_max_m: float = 5.0
    n_around: int = DEFAULT_AROUND
    show_progress: bool = True


def time_ns(t: float) -> int:
    return int(round(t * 1e9))


def stamp(t: float) -> dict:
    sec, nsec = divmod(time_ns(t), 1_000_000_000)
    return {"sec": int(sec), "nsec": int(nsec)}


def xyz(v) -> dict:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def quat_xyzw(q_wxyz) -> dict:
    """jettison's (w, x, y, z), scalar first, as Foxglove's {x, y, z, w}."""
    return {"x": float(q_wxyz[1]), "y": float(q_wxyz[2]), "z": float(q_wxyz[3]),
            "w": float(q_wxyz[0])}


def frame_transform(t: float, body: str, position_world, orientation_wxyz) -> dict:
    return {"timestamp": stamp(t), "parent_frame_id": "world", "child_frame_id": body,
            "translation": xyz(position_world), "rotation": quat_xyzw(orientation_wxyz)}


def body_entities(scenario: dict, t: float, n_around: int) -> list[dict]:
    """One entity per body with a revolution shape: its mesh, in its own frame."""
    out = []
    for name, body in scenario["bodies"].items():
        shape = body.get("shape")
        if not shape or shape.get("kind") != "revolution":
            continue
        mesh = revolution_mesh(revolution_from_scenario(shape, body["cm_world"]), n_around)
        triangles = {"pose": {"position": xyz((0, 0, 0)), "orientation": IDENTITY},
                     "points": [xyz(p) for p in mesh.points], "color": BODY_COLOR,
                     "colors": [], "indices": [int(i) for i in mesh.triangles.reshape(-1)]}
        out.append(_entity(t, name, name, frame_locked=True, triangles=[triangles]))
    return out


def _entity(t: float, frame: str, entity_id: str, frame_locked: bool, triangles=(),
            arrows=()) -> dict:
    entity = {"timestamp": stamp(t), "frame_id": frame, "id": entity_id,
              "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": frame_locked, "metadata": []}
    entity.update({kind: [] for kind in UNUSED_PRIMITIVES})  # viewers may expect every list
    entity.update(arrows=list(arrows), triangles=list(triangles))
    return entity


def rotation_from_x(direction) -> dict:
    """Quaternion {x, y, z, w} turning +x onto `direction` (Foxglove arrows point +x)."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    half = np.array([1.0, 0.0, 0.0]) + d
    if np.linalg.norm(half) < 1e-12:  # opposite to +x: half a turn about z
        return {"x": 0.0, "y": 0.0, "z": 1.0, "w": 0.0}
    half /= np.linalg.norm(half)
    axis = np.cross([1.0, 0.0, 0.0], half)
    return {"x": float(axis[0]), "y": float(axis[1]), "z": float(axis[2]),
            "w": float(np.dot([1.0, 0.0, 0.0], half))}


def arrow(tail_world, vector, scale: float, color: dict) -> dict | None:
    length = float(np.linalg.norm(vector)) * scale
    if length <= 0.0:
        return None
    head = min(0.3 * length, 0.5)
    return {"pose": {"position": xyz(tail_world), "orientation": rotation_from_x(vector)},
            "shaft_length": length - head, "shaft_diameter": 0.05, "head_length": head,
            "head_diameter": 0.15, "color": color}


class FoxgloveWriter:
    """The output file: JSON channels registered once, messages appended."""

    def __init__(self, path: Path):
        self.stream = open(path, "wb")
        self.writer = Writer(self.stream, compression=CompressionType.ZSTD)
        self.writer.start(profile="", library="jettison export-foxglove")
        schema_ids = {name: self.writer.register_schema(name, "jsonschema", schema_bytes(name))
                      for name in set(CHANNELS.values())}
        self.channels = {topic: self.writer.register_channel(topic, "json", schema_ids[name])
                         for topic, name in CHANNELS.items()}
        self.counts = {topic: 0 for topic in CHANNELS}

    def write(self, topic: str, t: float, message: dict) -> None:
        self.counts[topic] += 1
        self.writer.add_message(self.channels[topic], log_time=time_ns(t),
                                publish_time=time_ns(t), sequence=self.counts[topic],
                                data=json.dumps(message).encode())

    def close(self) -> None:
        self.writer.finish()
        self.stream.close()


def _scales(path: Path, arrow_max_m: float) -> tuple[float, float]:
    """m per N and m per N m so that the run's largest force / moment is arrow_max_m."""
    f_max = m_max = 0.0
    for _suffix, m in iter_decoded(path, ["loads/*"], on_damage=lambda err: None):
        f_max = max(f_max, float(np.linalg.norm(m["force_world"])))
        m_max = max(m_max, float(np.linalg.norm(m["moment_world"])))
    return (arrow_max_m / f_max if f_max else 0.0), (arrow_max_m / m_max if m_max else 0.0)


@dataclass
class _State:
    positions: dict  # body -> latest CM position (world), tails of the load arrows
    silent: set  # bodies without a state topic: one transform from the scenario
    next_scene_t: float | None = None
    first_t: float | None = None


def _on_state(out: FoxgloveWriter, st: _State, m: dict, scenario: dict, opt: ExportOptions):
    t = m["t"]
    if st.first_t is None:
        st.first_t = t
        _static_bodies(out, scenario, t, st.silent)
    if st.next_scene_t is None or t >= st.next_scene_t - 1e-12:
        entities = body_entities(scenario, t, opt.n_around)
        if entities:
            out.write("/bodies", t, {"deletions": [], "entities": entities})
        st.next_scene_t = t + opt.scene_period_s
    st.positions[m["body"]] = m["position_world"]
    out.write("/tf", t, frame_transform(t, m["body"], m["position_world"], m["orientation_wxyz"]))


def _static_bodies(out: FoxgloveWriter, scenario: dict, t: float, silent: set[str]) -> None:
    for name in sorted(silent):
        body = scenario["bodies"][name]
        out.write("/tf", t, frame_transform(t, name, body["cm_world"], body["orientation_wxyz"]))


def _on_loads(out: FoxgloveWriter, st: _State, m: dict, scales: tuple[float, float]) -> None:
    tail = st.positions.get(m["body"])
    if tail is None:
        return
    arrows = [a for a in (arrow(tail, m["force_world"], scales[0], FORCE_COLOR),
                          arrow(tail, m["moment_world"], scales[1], MOMENT_COLOR)) if a]
    entity = _entity(m["t"], "world", f"loads/{m['body']}", frame_locked=False, arrows=arrows)
    out.write("/loads", m["t"], {"deletions": [], "entities": [entity]})


def _on_event(out: FoxgloveWriter, m: dict) -> None:
    text = f"{m['kind']} {m['name']} (bodies {', '.join(m['bodies'])})"
    out.write("/events", m["event_t"], {"timestamp": stamp(m["event_t"]), "level": 2,
                                        "message": text, "name": m["sender"], "file": "",
                                        "line": 0})


def _silent_bodies(path: Path, scenario: dict) -> set[str]:
    counts = message_counts(path)
    keys = counts.keys() if counts is not None else {
        r.topic for r in iter_raw(path, ["state/*"], on_damage=lambda err: None)}
    publishing = {split_key(k)[1].split("/", 1)[1] for k in keys
                  if split_key(k)[1].startswith("state/")}
    return set(scenario["bodies"]) - publishing


def export(path: str | Path, out_path: str | Path, options: ExportOptions | None = None) -> dict:
    """Write the Foxglove file; returns the number of messages per output topic."""
    options = options or ExportOptions()
    path = check_readable(path)
    scenario = read_scenario(path)
    scales = _scales(path, options.arrow_max_m)
    out, st = FoxgloveWriter(Path(out_path)), _State({}, _silent_bodies(path, scenario))
    progress = Progress("export-foxglove", total_messages(path, READ), options.show_progress)
    try:
        for n, (suffix, message) in enumerate(iter_decoded(path, READ), start=1):
            kind = suffix.split("/", 1)[0]
            if kind == "state":
                _on_state(out, st, message, scenario, options)
            elif kind == "loads":
                _on_loads(out, st, message, scales)
            else:
                _on_event(out, message)
            progress.update(n)
    finally:
        out.close()
        progress.close()
    return dict(out.counts)
