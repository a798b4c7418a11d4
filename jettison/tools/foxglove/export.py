"""`jettison export-foxglove RUN.mcap OUT.mcap`: a run as Foxglove plays it in 3D.

Built on Foxglove's own SDK (`foxglove-sdk`): its message classes (foxglove.messages,
protobuf-encoded with the schemas the SDK ships) and its MCAP writer, with
log_time = the simulation time in ns. Topics:
  /tf       foxglove.FrameTransform, one per body per recorded step: parent "world",
            child the body's name, translation = CM position (world, m), rotation =
            the body -> world quaternion (jettison's (w, x, y, z) as x, y, z, w).
  /bodies   foxglove.SceneUpdate: each body's shape in its own frame (frame_locked):
            a revolution shape as a closed triangle mesh (mesh.py), an STL shape as
            the file itself (a ModelPrimitive, model/stl, posed and scaled from the
            file's t = 0 world coordinates into the body frame); at the first step
            and every `scene_period_s` (so that seeking finds them).
  /loads    foxglove.SceneUpdate, where loads/* were recorded: per body an arrow for
            the force (red) and the moment (blue), tail at the CM, in "world";
            the run's largest drawn `arrow_max_m` long.
  /field/<source>/<name>  foxglove.SceneUpdate per recorded field/* snapshot with
            points and triangles (the CFD's surface_pressure and slice_z0): the
            triangles in "world", each vertex coloured by Cp on a diverging map
            (blue < 0 < red, white = free-stream pressure), the scale fixed over the
            run (±max |Cp|, in the entity's metadata); Pa where the scenario has no
            free stream.
  /events   foxglove.Log, one per event at its located time.
A body that publishes no state (a fixed reference) gets one transform at the first
step, from the scenario's pose.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import foxglove
import numpy as np
from foxglove import channels
from foxglove import messages as fm

from ..progress import Progress
from ..report.fields import POINT_WORDS, find_array, free_stream_pressures
from ..runfile import (
    check_readable,
    iter_decoded,
    iter_raw,
    message_counts,
    read_scenario,
    split_key,
    total_messages,
)
from .colour import diverging
from .scene import body_entities, entity, scene_update

READ = ("state/*", "loads/*", "events/*", "field/**")
FORCE_COLOR = fm.Color(r=0.9, g=0.2, b=0.1, a=1.0)
MOMENT_COLOR = fm.Color(r=0.1, g=0.3, b=0.9, a=1.0)
LOG_INFO = fm.LogLevel.Info


@dataclass
class ExportOptions:
    scene_period_s: float = 0.1
    arrow_max_m: float = 5.0
    n_around: int = 32
    show_progress: bool = True


def time_ns(t: float) -> int:
    return int(round(t * 1e9))


def stamp(t: float) -> fm.Timestamp:
    sec, nsec = divmod(time_ns(t), 1_000_000_000)
    return fm.Timestamp(sec=int(sec), nsec=int(nsec))


def vector3(v) -> fm.Vector3:
    return fm.Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def quat_xyzw(q_wxyz) -> fm.Quaternion:
    """jettison's (w, x, y, z), scalar first, as Foxglove's (x, y, z, w)."""
    return fm.Quaternion(x=float(q_wxyz[1]), y=float(q_wxyz[2]), z=float(q_wxyz[3]), w=float(q_wxyz[0]))


def frame_transform(t: float, body: str, position_world, orientation_wxyz) -> fm.FrameTransform:
    return fm.FrameTransform(timestamp=stamp(t), parent_frame_id="world", child_frame_id=body,
                             translation=vector3(position_world), rotation=quat_xyzw(orientation_wxyz))


def rotation_from_x(direction) -> np.ndarray:
    """Quaternion (x, y, z, w) turning +x onto `direction` (Foxglove arrows point +x)."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    half = np.array([1.0, 0.0, 0.0]) + d
    if np.linalg.norm(half) < 1e-12:  # opposite to +x: half a turn about z
        return np.array([0.0, 0.0, 1.0, 0.0])
    half /= np.linalg.norm(half)
    axis = np.cross([1.0, 0.0, 0.0], half)
    return np.array([axis[0], axis[1], axis[2], half[0]])


def arrow(tail_world, vector, scale: float, color: fm.Color) -> fm.ArrowPrimitive | None:
    length = float(np.linalg.norm(vector)) * scale
    if length <= 0.0:
        return None
    head = min(0.3 * length, 0.5)
    x, y, z, w = rotation_from_x(vector)
    pose = fm.Pose(position=vector3(tail_world), orientation=fm.Quaternion(x=x, y=y, z=z, w=w))
    return fm.ArrowPrimitive(pose=pose, shaft_length=length - head, shaft_diameter=0.05,
                             head_length=head, head_diameter=0.15, color=color)


class FoxgloveWriter:
    """The output file: the SDK's MCAP writer on a context of its own, one channel per
    topic (made when first written), messages logged at the simulation time."""

    KINDS = {"/tf": channels.FrameTransformChannel, "/events": channels.LogChannel}

    def __init__(self, path: Path):
        self.context = foxglove.Context()
        self.writer = foxglove.open_mcap(path, allow_overwrite=True, context=self.context)
        self.channels: dict[str, object] = {}
        self.counts: dict[str, int] = {"/tf": 0, "/bodies": 0, "/loads": 0, "/events": 0}

    def write(self, topic: str, t: float, message) -> None:
        if topic not in self.channels:
            kind = self.KINDS.get(topic, channels.SceneUpdateChannel)
            self.channels[topic] = kind(topic, context=self.context)
        self.channels[topic].log(message, log_time=time_ns(t))
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def close(self) -> None:
        for channel in self.channels.values():
            channel.close()
        self.writer.close()


@dataclass
class _Scales:
    force_m_per_n: float = 0.0
    moment_m_per_nm: float = 0.0
    field_max: dict[str, float] = field(default_factory=dict)  # topic -> max |Cp| (or |p|)


def _field_geometry(message: dict):
    arrays = {k: np.asarray(v) for k, v in message["arrays"].items()}
    points, tris = find_array(arrays, POINT_WORDS), find_array(
        {k: v for k, v in arrays.items() if v.dtype.kind in "iu"}, ("tri",))
    values = find_array({k: v for k, v in arrays.items() if points and len(v) == len(arrays[points])
                         and v.ndim == 1}, ("pressure",))
    if points is None or tris is None or values is None:
        return None
    return arrays[points], arrays[tris], arrays[values]


def _field_values(pressure: np.ndarray, free) -> np.ndarray:
    return np.asarray(pressure, float) if free is None else free.cp(pressure)


def _scales(path: Path, arrow_max_m: float, free) -> _Scales:
    """The loads' and fields' largest values over the run (one pass before the export)."""
    f_max = m_max = 0.0
    out = _Scales()
    for suffix, m in iter_decoded(path, ["loads/*", "field/**"], on_damage=lambda err: None):
        if suffix.startswith("loads/"):
            f_max = max(f_max, float(np.linalg.norm(m["force_world"])))
            m_max = max(m_max, float(np.linalg.norm(m["moment_world"])))
        elif (geometry := _field_geometry(m)) is not None:
            top = float(np.nanmax(np.abs(_field_values(geometry[2], free)), initial=0.0))
            out.field_max[f"/{suffix}"] = max(out.field_max.get(f"/{suffix}", 0.0), top)
    out.force_m_per_n = arrow_max_m / f_max if f_max else 0.0
    out.moment_m_per_nm = arrow_max_m / m_max if m_max else 0.0
    return out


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
        for name in sorted(st.silent):
            body = scenario["bodies"][name]
            out.write("/tf", t, frame_transform(t, name, body["cm_world"], body["orientation_wxyz"]))
    if st.next_scene_t is None or t >= st.next_scene_t - 1e-12:
        entities = body_entities(scenario, stamp(t), opt.n_around)
        if entities:
            out.write("/bodies", t, scene_update(entities))
        st.next_scene_t = t + opt.scene_period_s
    st.positions[m["body"]] = m["position_world"]
    out.write("/tf", t, frame_transform(t, m["body"], m["position_world"], m["orientation_wxyz"]))


def _on_loads(out: FoxgloveWriter, st: _State, m: dict, scales: _Scales) -> None:
    tail = st.positions.get(m["body"])
    if tail is None:
        return
    arrows = [a for a in (arrow(tail, m["force_world"], scales.force_m_per_n, FORCE_COLOR),
                          arrow(tail, m["moment_world"], scales.moment_m_per_nm, MOMENT_COLOR)) if a]
    out.write("/loads", m["t"], scene_update([entity(stamp(m["t"]), "world", f"loads/{m['body']}",
                                                     frame_locked=False, arrows=arrows)]))


def _on_field(out: FoxgloveWriter, suffix: str, m: dict, scales: _Scales, free) -> None:
    geometry = _field_geometry(m)
    if geometry is None:
        return
    points, triangles, pressure = geometry
    topic, what = f"/{suffix}", "Cp" if free is not None else "p [Pa]"
    top = scales.field_max.get(topic, 0.0)
    colours = diverging(_field_values(pressure, free), top)
    surface = fm.TriangleListPrimitive(
        pose=fm.Pose(position=vector3((0, 0, 0)), orientation=fm.Quaternion(x=0, y=0, z=0, w=1)),
        points=[fm.Point3(x=float(x), y=float(y), z=float(z)) for x, y, z in points],
        colors=[fm.Color(r=float(r), g=float(g), b=float(b), a=1.0) for r, g, b in colours],
        indices=[int(i) for i in np.asarray(triangles).reshape(-1)])
    metadata = [fm.KeyValuePair(key="colour", value=f"{what}: blue -{top:.4g} .. white 0 .. red +{top:.4g}")]
    out.write(topic, m["t"], scene_update([entity(stamp(m["t"]), "world", f"{m['source']}/{m['name']}",
                                                  frame_locked=False, triangles=[surface],
                                                  metadata=metadata)]))


def _on_event(out: FoxgloveWriter, m: dict) -> None:
    text = f"{m['kind']} {m['name']} (bodies {', '.join(m['bodies'])})"
    out.write("/events", m["event_t"], fm.Log(timestamp=stamp(m["event_t"]), level=LOG_INFO,
                                              message=text, name=m["sender"], file="", line=0))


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
    free = free_stream_pressures(scenario)
    scales = _scales(path, options.arrow_max_m, free)
    out, st = FoxgloveWriter(Path(out_path)), _State({}, _silent_bodies(path, scenario))
    progress = Progress("export-foxglove", total_messages(path, READ), options.show_progress)
    try:
        for n, (suffix, message) in enumerate(iter_decoded(path, READ), start=1):
            kind = suffix.split("/", 1)[0]
            if kind == "state":
                _on_state(out, st, message, scenario, options)
            elif kind == "loads":
                _on_loads(out, st, message, scales)
            elif kind == "field":
                _on_field(out, suffix, message, scales, free)
            else:
                _on_event(out, message)
            progress.update(n)
    finally:
        out.close()
        progress.close()
    return dict(out.counts)
