"""`jettison export-foxglove`: transforms, meshes, arrows and their JSON schemas."""

from __future__ import annotations

import json
from collections import Counter, defaultdict

import numpy as np
import pytest
from mcap.reader import make_reader
from tools_runs import short_standard_run, still_state, write_run

from jettison.interface.mcap_reader import read_messages
from jettison.interface.shapes import revolution_from_scenario
from jettison.tools.foxglove.export import ExportOptions, export, rotation_from_x, time_ns
from jettison.tools.foxglove.mesh import revolution_mesh
from jettison.tools.runfile import read_scenario


def _exported(path):
    """topic -> [(log_time, decoded JSON, schema dict)]"""
    out = defaultdict(list)
    with open(path, "rb") as f:
        for schema, channel, msg in make_reader(f).iter_messages(log_time_order=True):
            assert channel.message_encoding == "json" and schema.encoding == "jsonschema"
            out[channel.topic].append((msg.log_time, json.loads(msg.data), json.loads(schema.data)))
    return out


def _check(instance, schema, where="$"):
    """A small JSON Schema check: type, required, properties, items, enum, min/max."""
    kind = schema.get("type")
    types = {"object": dict, "array": list, "string": str, "boolean": bool}
    if kind in types:
        assert isinstance(instance, types[kind]), f"{where}: {type(instance).__name__} is not {kind}"
    elif kind == "integer":
        assert isinstance(instance, int) and not isinstance(instance, bool), where
    elif kind == "number":
        assert isinstance(instance, (int, float)) and not isinstance(instance, bool), where
    if "enum" in schema:
        assert instance in schema["enum"], where
    if "minimum" in schema:
        assert instance >= schema["minimum"], where
    if "maximum" in schema:
        assert instance <= schema["maximum"], where
    for key in schema.get("required", []):
        assert key in instance, f"{where}: required {key!r} missing"
    for key, sub in schema.get("properties", {}).items():
        if isinstance(instance, dict) and key in instance:
            _check(instance[key], sub, f"{where}.{key}")
    if kind == "array" and "items" in schema:
        for k, item in enumerate(instance):
            _check(item, schema["items"], f"{where}[{k}]")


@pytest.fixture(scope="module")
def standard_export(tmp_path_factory):
    out = tmp_path_factory.mktemp("fox") / "fox.mcap"
    export(short_standard_run(), out, ExportOptions(show_progress=False))
    return _exported(out)


def test_one_transform_per_body_per_step_with_the_recorded_pose(standard_export):
    """Reference: the recorded states. One FrameTransform per state message, at
    log_time = t in ns, translation = CM position, rotation = (x, y, z, w) of the
    recorded (w, x, y, z): the same doubles (JSON round-trips them exactly)."""
    recorded = [r.message for r in read_messages(short_standard_run(), ["state/*"])]
    tf = standard_export["/tf"]
    assert Counter(m["child_frame_id"] for _t, m, _s in tf) == Counter(m["body"] for m in recorded)
    by_key = {(m["child_frame_id"], log_time): m for log_time, m, _s in tf}
    assert len(by_key) == len(tf)  # no body twice at one time
    for state in recorded:
        m = by_key[(state["body"], time_ns(state["t"]))]
        assert m["parent_frame_id"] == "world"
        assert [m["translation"][a] for a in "xyz"] == list(state["position_world"])
        w, x, y, z = state["orientation_wxyz"]
        assert [m["rotation"][a] for a in "xyzw"] == [x, y, z, w]
        assert m["timestamp"]["sec"] * 10**9 + m["timestamp"]["nsec"] == time_ns(state["t"])


def test_every_message_validates_against_its_schema(standard_export):
    """Each JSON message has the required fields and types of the schema stored with
    its channel; the events come out as Log messages at their located times."""
    for topic, messages in standard_export.items():
        for _t, message, schema in messages:
            _check(message, schema, topic)
    events = [r.message for r in read_messages(short_standard_run(), ["events/*"])]
    assert [t for t, _m, _s in standard_export["/events"]] == [time_ns(e["event_t"]) for e in events]


def test_body_meshes_are_the_scenario_shapes(standard_export):
    """The booster's mesh in its body frame spans the scenario's geometry: nose at
    x = 7.0 - 12.5 = -5.5 m from the CM, base at -5.5 + 10.5 = 5.0 m, radius 0.5 m
    (vertices lie on the circles: exact up to rounding, 1e-12)."""
    _t, update, _s = standard_export["/bodies"][0]
    entities = {e["id"]: e for e in update["entities"]}
    assert set(entities) == {"core", "booster_right", "booster_left"}
    booster = entities["booster_right"]
    assert booster["frame_id"] == "booster_right" and booster["frame_locked"] is True
    points = np.array([[p[a] for a in "xyz"] for p in booster["triangles"][0]["points"]])
    assert points[:, 0].min() == pytest.approx(-5.5, abs=1e-12)
    assert points[:, 0].max() == pytest.approx(5.0, abs=1e-12)
    assert np.hypot(points[:, 1], points[:, 2]).max() == pytest.approx(0.5, abs=1e-12)
    assert len(booster["triangles"][0]["indices"]) % 3 == 0


@pytest.mark.parametrize("segments", [
    [{"kind": "cone", "length": 1.5, "radius_start": 0.0, "radius_end": 0.5},
     {"kind": "cylinder", "length": 9.0, "radius": 0.5}],
    [{"kind": "ogive", "length": 2.0, "radius_end": 0.6},
     {"kind": "cone", "length": 1.0, "radius_start": 0.4, "radius_end": 0.8}],
])
def test_mesh_is_closed_outward_and_has_the_inscribed_volume(segments):
    """Reference: the exact volume of the solid with regular N-gon sections inscribed
    in the circles, (N/2π) sin(2π/N) × the profile's volume (frustums: prismatoid
    formula, exact), for N = 5 and 24, to 1e-12; every edge shared by exactly two
    triangles in opposite directions (closed, consistently wound); positive volume
    (normals outward). The second shape has an ogive and a step in radius."""
    shape = revolution_from_scenario({"kind": "revolution", "nose_world": [0.0, 1.0, 0.0],
                                      "axis_world": [1.0, 0.2, 0.1], "segments": segments},
                                     np.array([3.0, 1.0, 0.0]))
    for n in (5, 24):
        mesh = revolution_mesh(shape, n)
        ratio = n / (2.0 * np.pi) * np.sin(2.0 * np.pi / n)
        assert mesh.volume() == pytest.approx(ratio * shape.volume(), rel=1e-12)
        edges = Counter()
        for a, b, c in mesh.triangles:
            edges.update([(a, b), (b, c), (c, a)])
        assert all(count == 1 and edges[(b, a)] == 1 for (a, b), count in edges.items())


def _rotate(q, v):
    """v rotated by the unit quaternion {x, y, z, w}: v' = v + 2w (u × v) + 2 u × (u × v)."""
    u, w = np.array([q["x"], q["y"], q["z"]]), q["w"]
    return v + 2.0 * w * np.cross(u, v) + 2.0 * np.cross(u, np.cross(u, v))


@pytest.mark.parametrize("direction", [(1, 0, 0), (-1, 0, 0), (0, 3, 0), (1, -2, 0.5), (-1, 1e-9, 0)])
def test_arrow_orientation_turns_x_onto_the_direction(direction):
    """Foxglove arrows point along +x of their pose; the quaternion must map +x onto
    the load's direction (unit, 1e-12), including the opposite direction."""
    q = rotation_from_x(direction)
    assert np.linalg.norm([q["x"], q["y"], q["z"], q["w"]]) == pytest.approx(1.0, abs=1e-12)
    d = np.asarray(direction, float)
    np.testing.assert_allclose(_rotate(q, np.array([1.0, 0, 0])), d / np.linalg.norm(d), atol=1e-9)


def test_load_arrows_from_a_synthetic_run(tmp_path):
    """Loads on a body: one arrow entity per loads message, tail at the body's CM, the
    largest force drawn at arrow_max_m (shaft + head), the others in proportion."""
    scenario = {"run": {"name": "synthetic", "reference_body": None},
                "bodies": {"b": {"cm_world": [0, 0, 0], "orientation_wxyz": [1, 0, 0, 0]}}}
    msgs = []
    for n, force in enumerate(([0.0, 100.0, 0.0], [0.0, 0.0, 400.0])):
        t = 0.1 * (n + 1)
        msgs.append(("state/b", "jettison.BodyState", n, t, still_state("b", [t, 2.0, 0])))
        msgs.append(("loads/b", "jettison.BodyLoads", n, t, {
            "body": "b", "force_world": force, "moment_world": [0.0, 0.0, 0.0]}))
    path = write_run(tmp_path / "loads.mcap", scenario, msgs)
    assert read_scenario(path)["run"]["name"] == "synthetic"
    out = tmp_path / "fox.mcap"
    counts = export(path, out, ExportOptions(arrow_max_m=4.0, show_progress=False))
    assert counts["/loads"] == 2 and counts["/bodies"] == 0
    arrows = [m["entities"][0]["arrows"] for _t, m, _s in _exported(out)["/loads"]]
    assert [len(a) for a in arrows] == [1, 1]  # zero moments draw nothing
    lengths = [a[0]["shaft_length"] + a[0]["head_length"] for a in arrows]
    assert lengths == pytest.approx([1.0, 4.0], rel=1e-12)
    assert arrows[1][0]["pose"]["position"] == {"x": 0.2, "y": 2.0, "z": 0.0}
