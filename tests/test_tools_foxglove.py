"""`jettison export-foxglove`: transforms, meshes, arrows, pressure surfaces and STL models,
decoded with the protobuf classes built from the foxglove-sdk's own schema definitions."""

from __future__ import annotations

from collections import Counter, defaultdict

import numpy as np
import pytest
from foxglove_schemas import sdk_class
from mcap.reader import make_reader
from tools_runs import short_standard_run, still_state, write_run

from jettison.interface.mcap_reader import read_messages
from jettison.interface.shapes import revolution_from_scenario
from jettison.tools.foxglove.export import ExportOptions, export, rotation_from_x, time_ns
from jettison.tools.foxglove.mesh import revolution_mesh
from jettison.tools.runfile import read_scenario


def _exported(path):
    """topic -> [(log_time, message decoded with the SDK's classes)]; every channel's
    schema is the SDK's own, byte for byte."""
    out, classes = defaultdict(list), {}
    with open(path, "rb") as f:
        for schema, channel, msg in make_reader(f).iter_messages(log_time_order=True):
            if schema.name not in classes:
                classes[schema.name] = sdk_class(schema.name)
            cls, sdk_schema = classes[schema.name]
            assert channel.message_encoding == "protobuf" and schema.encoding == "protobuf"
            assert schema.data == sdk_schema.data, f"{channel.topic}: not the SDK's {schema.name}"
            out[channel.topic].append((msg.log_time, cls.FromString(msg.data), schema.name))
    return out


def _xyz(v):
    return [v.x, v.y, v.z]


@pytest.fixture(scope="module")
def standard_export(tmp_path_factory):
    out = tmp_path_factory.mktemp("fox") / "fox.mcap"
    export(short_standard_run(), out, ExportOptions(show_progress=False))
    return _exported(out)


def test_one_transform_per_body_per_step_with_the_recorded_pose(standard_export):
    """Reference: the recorded states. One FrameTransform per state message, at
    log_time = t in ns, translation = CM position, rotation = (x, y, z, w) of the
    recorded (w, x, y, z): the same doubles (protobuf doubles round-trip exactly)."""
    recorded = [r.message for r in read_messages(short_standard_run(), ["state/*"])]
    tf = standard_export["/tf"]
    assert {name for _t, _m, name in tf} == {"foxglove.FrameTransform"}
    assert Counter(m.child_frame_id for _t, m, _n in tf) == Counter(m["body"] for m in recorded)
    by_key = {(m.child_frame_id, log_time): m for log_time, m, _n in tf}
    assert len(by_key) == len(tf)  # no body twice at one time
    for state in recorded:
        m = by_key[(state["body"], time_ns(state["t"]))]
        assert m.parent_frame_id == "world"
        assert _xyz(m.translation) == list(state["position_world"])
        w, x, y, z = state["orientation_wxyz"]
        assert [m.rotation.x, m.rotation.y, m.rotation.z, m.rotation.w] == [x, y, z, w]
        assert m.timestamp.seconds * 10**9 + m.timestamp.nanos == time_ns(state["t"])


def test_every_channel_is_an_sdk_schema_and_events_are_logs(standard_export):
    """Every channel carries the SDK's schema and each message parses with the class
    built from it (_exported checks both); the events come out as Log messages at
    their located times, in order."""
    names = {topic: {n for _t, _m, n in msgs} for topic, msgs in standard_export.items()}
    assert names == {"/tf": {"foxglove.FrameTransform"}, "/bodies": {"foxglove.SceneUpdate"},
                     "/events": {"foxglove.Log"}}
    events = [r.message for r in read_messages(short_standard_run(), ["events/*"])]
    assert [t for t, _m, _n in standard_export["/events"]] == [time_ns(e["event_t"]) for e in events]
    kinds = [m.message.split(" ")[0] for _t, m, _n in standard_export["/events"]]
    assert kinds == [e["kind"] for e in events]


def test_body_meshes_are_the_scenario_shapes(standard_export):
    """The booster's mesh in its body frame spans the scenario's geometry: nose at
    x = 7.0 - 12.5 = -5.5 m from the CM, base at -5.5 + 10.5 = 5.0 m, radius 0.5 m
    (vertices lie on the circles: exact up to rounding, 1e-12)."""
    _t, update, _n = standard_export["/bodies"][0]
    entities = {e.id: e for e in update.entities}
    assert set(entities) == {"core", "booster_right", "booster_left"}
    booster = entities["booster_right"]
    assert booster.frame_id == "booster_right" and booster.frame_locked is True
    points = np.array([_xyz(p) for p in booster.triangles[0].points])
    assert points[:, 0].min() == pytest.approx(-5.5, abs=1e-12)
    assert points[:, 0].max() == pytest.approx(5.0, abs=1e-12)
    assert np.hypot(points[:, 1], points[:, 2]).max() == pytest.approx(0.5, abs=1e-12)
    assert len(booster.triangles[0].indices) % 3 == 0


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
    """v rotated by the unit quaternion (x, y, z, w): v' = v + 2w (u × v) + 2 u × (u × v)."""
    u, w = np.asarray(q[:3], float), q[3]
    return v + 2.0 * w * np.cross(u, v) + 2.0 * np.cross(u, np.cross(u, v))


@pytest.mark.parametrize("direction", [(1, 0, 0), (-1, 0, 0), (0, 3, 0), (1, -2, 0.5), (-1, 1e-9, 0)])
def test_arrow_orientation_turns_x_onto_the_direction(direction):
    """Foxglove arrows point along +x of their pose; the quaternion must map +x onto
    the load's direction (unit, 1e-12), including the opposite direction."""
    q = rotation_from_x(direction)
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12)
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
    arrows = [m.entities[0].arrows for _t, m, _n in _exported(out)["/loads"]]
    assert [len(a) for a in arrows] == [1, 1]  # zero moments draw nothing
    lengths = [a[0].shaft_length + a[0].head_length for a in arrows]
    assert lengths == pytest.approx([1.0, 4.0], rel=1e-12)
    assert _xyz(arrows[1][0].pose.position) == [0.2, 2.0, 0.0]


FLOW = {"mach": 2.0, "pressure": 2.0e4, "temperature": 250.0, "gamma": 1.4, "gas_constant": 287.0}


def test_pressure_surfaces_coloured_by_cp(tmp_path):
    """A surface field (points, triangles, pressure per point) becomes a triangle list in
    "world" with the recorded points (exact) and triangles as indices; each vertex's
    colour is the diverging map of Cp = (p − p∞) / q∞, q∞ = γ p∞ M² / 2, on ±max |Cp|
    over the run: the largest |Cp| of the run is fully red (or blue), p = p∞ is white."""
    from jettison.tools.foxglove.colour import COOL, WARM, WHITE

    scenario = {"run": {"name": "fields", "reference_body": None}, "flow": FLOW,
                "bodies": {"b": {"cm_world": [0, 0, 0], "orientation_wxyz": [1, 0, 0, 0]}}}
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.5]], float)
    triangles = np.array([[0, 1, 2], [1, 3, 2]], np.int32)
    q_inf = 0.5 * 1.4 * 2.0e4 * 4.0
    pressures = [np.array([2.0e4, 2.0e4 + 0.5 * q_inf, 2.0e4 - 0.25 * q_inf, 2.0e4]),
                 np.array([2.0e4, 2.0e4 + 0.2 * q_inf, 2.0e4, 2.0e4 - 0.1 * q_inf])]
    msgs = [("state/b", "jettison.BodyState", 0, 0.1, still_state("b", [0, 0, 0]))]
    for n, p in enumerate(pressures):
        msgs.append(("field/cfd/surface_pressure", "jettison.Field", n, 0.1 * (n + 1), {
            "source": "cfd", "name": "surface_pressure", "kind": "surface_pressure",
            "arrays": {"points_m": points, "triangles": triangles, "pressure_pa": p}}))
    path = write_run(tmp_path / "fields.mcap", scenario, msgs)
    out = tmp_path / "fox.mcap"
    assert export(path, out, ExportOptions(show_progress=False))["/field/cfd/surface_pressure"] == 2
    updates = _exported(out)["/field/cfd/surface_pressure"]
    assert [t for t, _m, _n in updates] == [time_ns(0.1), time_ns(0.2)]
    first = updates[0][1].entities[0]
    assert first.frame_id == "world" and first.id == "cfd/surface_pressure"
    surface = first.triangles[0]
    np.testing.assert_array_equal([_xyz(p) for p in surface.points], points)
    assert list(surface.indices) == triangles.reshape(-1).tolist()
    colours = np.array([[c.r, c.g, c.b] for c in surface.colors])
    np.testing.assert_allclose(colours, [WHITE, WARM, 0.5 * WHITE + 0.5 * COOL, WHITE], atol=1e-12)
    second = np.array([[c.r, c.g, c.b] for c in updates[1][1].entities[0].triangles[0].colors])
    np.testing.assert_allclose(second[1], 0.6 * WHITE + 0.4 * WARM, atol=1e-12)  # 0.2 of 0.5
    assert "Cp" in first.metadata[0].value


def test_stl_shape_is_the_file_posed_into_the_body_frame(tmp_path):
    """An STL body: the model is the file's bytes (model/stl), and its pose and scale
    carry the file's vertices v (world at t = 0, file units) to the body frame:
    p = R0ᵀ (scale v − cm). Checked by applying the exported quaternion and offset to
    the vertices (rotation by scipy) against that formula, 1e-12."""
    from scipy.spatial.transform import Rotation

    vertices = np.array([[10.0, 0, 0], [12, 0, 0], [10, 2, 0], [10, 0, 2]])
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    text = "solid t\n" + "".join(
        "facet normal 0 0 0\nouter loop\n" + "".join(f"vertex {' '.join(map(str, vertices[i]))}\n"
                                                      for i in f) + "endloop\nendfacet\n"
        for f in faces) + "endsolid t\n"
    stl = tmp_path / "part.stl"
    stl.write_text(text)
    q0 = [np.cos(0.3), 0.0, 0.0, np.sin(0.3)]  # 0.6 rad about z, (w, x, y, z)
    scenario = {"run": {"name": "stl", "reference_body": None}, "bodies": {"p": {
        "cm_world": [0.011, 0.0005, 0.0005], "orientation_wxyz": q0,
        "shape": {"kind": "stl", "file": str(stl), "scale": 1e-3}}}}
    path = write_run(tmp_path / "stl.mcap", scenario,
                     [("state/p", "jettison.BodyState", 0, 0.1, still_state("p", [0.011, 0.0005, 0.0005]))])
    out = tmp_path / "fox.mcap"
    export(path, out, ExportOptions(show_progress=False))
    model = _exported(out)["/bodies"][0][1].entities[0].models[0]
    assert model.media_type == "model/stl" and model.data == stl.read_bytes()
    assert _xyz(model.scale) == [1e-3] * 3
    o = model.pose.orientation
    posed = Rotation.from_quat([o.x, o.y, o.z, o.w]).apply(1e-3 * vertices) + _xyz(model.pose.position)
    r0 = Rotation.from_quat([q0[1], q0[2], q0[3], q0[0]]).as_matrix()
    expected = (1e-3 * vertices - scenario["bodies"]["p"]["cm_world"]) @ r0  # rows: R0ᵀ (s v − cm)
    np.testing.assert_allclose(posed, expected, atol=1e-12)
