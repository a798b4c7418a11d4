"""Run messages as Foxglove messages: the one home of the conversion.

Both ways of watching a run in Foxglove use it: the export (export.py: a recorded
run.mcap into a Foxglove MCAP file) and the live view (services/live: the bus, as
the run goes, over the SDK's WebSocket server). Each takes the run's messages
(decoded msgpack bodies) in order and hands them to a `Converter`, which writes
Foxglove messages (foxglove.messages, the SDK's own classes) to a `Channels` sink,
one channel per topic, log_time = the simulation time in ns:

  /tf       foxglove.FrameTransform, one per body state: parent "world", child the
            body's name, translation = CM position (world, m), rotation = the body ->
            world quaternion (jettison's (w, x, y, z) as x, y, z, w).
  /bodies   foxglove.SceneUpdate: each body's shape in its own frame (frame_locked,
            scene.py), at the first state and every `scene_period_s` of simulated time.
  /loads    foxglove.SceneUpdate: per loads/* message an arrow for the force (red) and
            the moment (blue), tail at the body's CM, in "world"; the largest drawn
            `arrow_max_m` long.
  /field/<source>/<name>  foxglove.SceneUpdate per field/* snapshot with points and
            triangles: the triangles in "world", each vertex coloured by Cp on a
            diverging map (white = free-stream pressure), on ±max |Cp|; Pa where the
            scenario has no free stream.
  /events   foxglove.Log, one per event at its located time.

The scales (arrow lengths, colour range) come from `Scales`: over the whole run where
the run is known in advance (the export's first pass), or the largest so far (live).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from foxglove import channels
from foxglove import messages as fm

from ..report.fields import POINT_WORDS, find_array, free_stream_pressures
from .colour import diverging
from .scene import body_entities, entity, scene_update

READ = ("state/*", "loads/*", "events/*", "field/**")  # what the conversion uses
FORCE_COLOR = fm.Color(r=0.9, g=0.2, b=0.1, a=1.0)
MOMENT_COLOR = fm.Color(r=0.1, g=0.3, b=0.9, a=1.0)
LOG_INFO = fm.LogLevel.Info
BASE_TOPICS = ("/tf", "/bodies", "/loads", "/events")  # every run may have them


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


def channel_kind(topic: str):
    return {"/tf": channels.FrameTransformChannel, "/events": channels.LogChannel}.get(
        topic, channels.SceneUpdateChannel)


class Channels:
    """One SDK channel per topic on `context` (made when first written, or up front with
    `open`), messages logged at the simulation time; whichever sinks the context has (an
    MCAP writer, a WebSocket server) get them."""

    def __init__(self, context):
        self.context = context
        self.channels: dict[str, object] = {}
        self.counts: dict[str, int] = {"/tf": 0, "/bodies": 0, "/loads": 0, "/events": 0}

    def open(self, topic: str):
        if topic not in self.channels:
            self.channels[topic] = channel_kind(topic)(topic, context=self.context)
        return self.channels[topic]

    def write(self, topic: str, t: float, message) -> None:
        self.open(topic).log(message, log_time=time_ns(t))
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def close_channels(self) -> None:
        for channel in self.channels.values():
            channel.close()


def field_geometry(message: dict):
    """(points, triangles, pressure) of a Field message, or None if it lacks one."""
    arrays = {k: np.asarray(v) for k, v in message["arrays"].items()}
    points, tris = find_array(arrays, POINT_WORDS), find_array(
        {k: v for k, v in arrays.items() if v.dtype.kind in "iu"}, ("tri",))
    values = find_array({k: v for k, v in arrays.items() if points and len(v) == len(arrays[points])
                         and v.ndim == 1}, ("pressure",))
    if points is None or tris is None or values is None:
        return None
    return arrays[points], arrays[tris], arrays[values]


def field_values(pressure: np.ndarray, free) -> np.ndarray:
    """Cp of the scenario's free stream, or the pressure in Pa without one."""
    return np.asarray(pressure, float) if free is None else free.cp(pressure)


@dataclass
class Scales:
    """The largest force, moment and |Cp| (or |p|) per field topic seen so far: the export
    shows it every message of the run first, the live view each message as it comes."""

    arrow_max_m: float = 5.0
    force_max_n: float = 0.0
    moment_max_nm: float = 0.0
    field_max: dict[str, float] = field(default_factory=dict)  # topic -> max |Cp| (or |p|)

    def see(self, suffix: str, message: dict, free) -> None:
        if suffix.startswith("loads/"):
            self.force_max_n = max(self.force_max_n, float(np.linalg.norm(message["force_world"])))
            self.moment_max_nm = max(self.moment_max_nm, float(np.linalg.norm(message["moment_world"])))
        elif suffix.startswith("field/") and (geometry := field_geometry(message)) is not None:
            top = float(np.nanmax(np.abs(field_values(geometry[2], free)), initial=0.0))
            topic = f"/{suffix}"
            self.field_max[topic] = max(self.field_max.get(topic, 0.0), top)

    @property
    def force_m_per_n(self) -> float:
        return self.arrow_max_m / self.force_max_n if self.force_max_n else 0.0

    @property
    def moment_m_per_nm(self) -> float:
        return self.arrow_max_m / self.moment_max_nm if self.moment_max_nm else 0.0


@dataclass
class ConvertOptions:
    scene_period_s: float = 0.1  # s of simulated time between repeats of the body meshes
    n_around: int = 32  # angles of a revolution mesh
    grow_scales: bool = False  # live: widen the scales with each message before drawing it


class Converter:
    """Turns the run's messages, in order, into Foxglove messages on `out`.

    `silent`: the bodies that publish no state (a fixed reference); each gets one
    transform, from the scenario's pose, at the first state (and again after `resend`)
    unless a state of its own has come by then."""

    def __init__(self, scenario: dict, out: Channels, scales: Scales, silent: set[str],
                 options: ConvertOptions | None = None):
        self.scenario, self.out, self.scales, self.silent = scenario, out, scales, set(silent)
        self.options = options or ConvertOptions()
        self.free = free_stream_pressures(scenario)
        self.positions: dict[str, list] = {}  # body -> latest CM position (world): load arrow tails
        self.next_scene_t: float | None = None
        self.one_offs_due = True  # the silent transforms, at the next state
        self.last_field: dict[str, tuple[float, fm.SceneUpdate]] = {}  # topic -> latest drawn

    def convert(self, suffix: str, message: dict) -> None:
        if self.options.grow_scales:
            self.scales.see(suffix, message, self.free)
        kind = suffix.split("/", 1)[0]
        if kind == "state":
            self.on_state(message)
        elif kind == "loads":
            self.on_loads(message)
        elif kind == "field":
            self.on_field(suffix, message)
        elif kind == "events":
            self.on_event(message)

    def resend(self) -> None:
        """The one-off messages (silent transforms, body meshes) again at the next state:
        for a viewer that came later."""
        self.one_offs_due, self.next_scene_t = True, None

    def on_state(self, m: dict) -> None:
        t = m["t"]
        if self.one_offs_due:
            self.one_offs_due = False
            for name in sorted(self.silent - set(self.positions) - {m["body"]}):
                body = self.scenario["bodies"][name]
                self.out.write("/tf", t, frame_transform(t, name, body["cm_world"], body["orientation_wxyz"]))
        if self.next_scene_t is None or t >= self.next_scene_t - 1e-12:
            entities = body_entities(self.scenario, stamp(t), self.options.n_around)
            if entities:
                self.out.write("/bodies", t, scene_update(entities))
            self.next_scene_t = t + self.options.scene_period_s
        self.positions[m["body"]] = m["position_world"]
        self.out.write("/tf", t, frame_transform(t, m["body"], m["position_world"], m["orientation_wxyz"]))

    def on_loads(self, m: dict) -> None:
        tail = self.positions.get(m["body"])
        if tail is None:
            return
        scales = self.scales
        arrows = [a for a in (arrow(tail, m["force_world"], scales.force_m_per_n, FORCE_COLOR),
                              arrow(tail, m["moment_world"], scales.moment_m_per_nm, MOMENT_COLOR)) if a]
        self.out.write("/loads", m["t"], scene_update([entity(stamp(m["t"]), "world", f"loads/{m['body']}",
                                                              frame_locked=False, arrows=arrows)]))

    def on_field(self, suffix: str, m: dict) -> None:
        geometry = field_geometry(m)
        if geometry is None:
            return
        points, triangles, pressure = geometry
        topic, what = f"/{suffix}", "Cp" if self.free is not None else "p [Pa]"
        top = self.scales.field_max.get(topic, 0.0)
        colours = diverging(field_values(pressure, self.free), top)
        surface = fm.TriangleListPrimitive(
            pose=fm.Pose(position=vector3((0, 0, 0)), orientation=fm.Quaternion(x=0, y=0, z=0, w=1)),
            points=[fm.Point3(x=float(x), y=float(y), z=float(z)) for x, y, z in points],
            colors=[fm.Color(r=float(r), g=float(g), b=float(b), a=1.0) for r, g, b in colours],
            indices=[int(i) for i in np.asarray(triangles).reshape(-1)])
        metadata = [fm.KeyValuePair(key="colour",
                                    value=f"{what}: blue -{top:.4g} .. white 0 .. red +{top:.4g}")]
        update = scene_update([entity(stamp(m["t"]), "world", f"{m['source']}/{m['name']}",
                                      frame_locked=False, triangles=[surface], metadata=metadata)])
        self.last_field[topic] = (m["t"], update)
        self.out.write(topic, m["t"], update)

    def on_event(self, m: dict) -> None:
        text = f"{m['kind']} {m['name']} (bodies {', '.join(m['bodies'])})"
        self.out.write("/events", m["event_t"], fm.Log(timestamp=stamp(m["event_t"]), level=LOG_INFO,
                                                       message=text, name=m["sender"], file="", line=0))
