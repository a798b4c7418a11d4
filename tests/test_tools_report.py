"""`jettison report`: the CSV, the figures' data and the HTML page against the MCAP.

Tests check data, not pixels: the CSV and the figure series are compared with the
recorded messages (and, for the falling point, with the closed-form answer), the
outlines with the shapes' analytic planform areas, and the page is parsed.
"""

from __future__ import annotations

import base64
import csv
from html.parser import HTMLParser

import numpy as np
import pytest
from tools_runs import falling_point_run, short_standard_run, still_state, write_run

from jettison.interface.frames import quat_to_matrix
from jettison.interface.mcap_reader import read_messages
from jettison.tools.report import make_report
from jettison.tools.report.figures import all_figures, final_positions, relative_position
from jettison.tools.report.histories import load_history, relative_acceleration
from jettison.tools.report.render import png_bytes

G = 9.80665


def _read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    return header, {name: np.array([float(r[k]) for r in rows[1:]]) for k, name in enumerate(header)}


def _states(path, body):
    return {r.message["step"]: r.message for r in read_messages(path, [f"state/{body}"])}


@pytest.fixture(scope="module")
def falling_report(tmp_path_factory):
    return make_report(falling_point_run(), out=tmp_path_factory.mktemp("fp-report"))


@pytest.fixture(scope="module")
def standard_history():
    return load_history(short_standard_run())


@pytest.fixture(scope="module")
def standard_report(tmp_path_factory):
    """The short standard case overlaid on itself: the parametric-study layout."""
    path = short_standard_run()
    return make_report(path, compare=[path], out=tmp_path_factory.mktemp("std-report"))


def test_csv_equals_the_recorded_and_closed_form_falling_point(falling_report):
    """No reference body: relative = world. One row per state message (the initial
    stage's included, sorted by step). At chosen steps the CSV holds the recorded
    doubles exactly (written with repr), and they follow x = g t²/2, v = g t, a = g
    (closed form; the participant evaluates it directly, so only rounding: 1e-12)."""
    header, cols = _read_csv(falling_report.csv[0])
    assert header[:3] == ["t [s]", "step", "point.dX [m]"]
    assert "point.dVx [m/s]" in header and "point.dAx [m/s^2]" in header
    states = _states(falling_point_run(), "point")
    assert len(cols["t [s]"]) == len(states) >= 1000  # and the initial state, if published
    for i in (0, 1, 499, len(states) - 1):
        m = states[int(cols["step"][i])]
        assert cols["t [s]"][i] == m["t"]
        assert cols["point.dX [m]"][i] == m["position_world"][0]
        assert cols["point.dVx [m/s]"][i] == m["velocity_world"][0]
        assert cols["point.dAx [m/s^2]"][i] == m["acceleration_world"][0]
    t = cols["t [s]"]
    np.testing.assert_allclose(cols["point.dX [m]"], 0.5 * G * t**2, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(cols["point.dVx [m/s]"], G * t, rtol=1e-12)
    np.testing.assert_allclose(cols["point.dAx [m/s^2]"], G, rtol=1e-12)


def test_csv_relative_motion_and_mechanisms_of_the_standard_case(standard_history, standard_report):
    """Boosters relative to the core, in the core's frame, recomputed here from the raw
    messages with an independent rotation (R from the quaternion by scipy): equal to
    1e-12 m (rounding of ~10 m values). Spring forces, joint reactions and clearances
    are copies of the recorded doubles: exact."""
    from scipy.spatial.transform import Rotation

    path, run = short_standard_run(), standard_history
    _header, cols = _read_csv(standard_report.csv[0])
    core, right = _states(path, "core"), _states(path, "booster_right")
    springs = {r.message["step"]: r.message for r in read_messages(path, ["springs/S3"])}
    joints = {r.message["step"]: r.message for r in read_messages(path, ["joints/J2"])}
    gaps = {r.message["step"]: r.message for r in read_messages(path, ["clearance/booster_right-core"])}
    for i in (0, 150, 170, len(run.t) - 1):
        n = int(cols["step"][i])
        q = core[n]["orientation_wxyz"]
        r_core = Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix()
        expected = r_core.T @ (right[n]["position_world"] - core[n]["position_world"])
        got = [cols[f"booster_right.d{a} [m]"][i] for a in "XYZ"]
        np.testing.assert_allclose(got, expected, atol=1e-12)
        assert cols["booster_right.r [rad/s]"][i] == right[n]["angular_velocity_body"][2]
        assert cols["S3.force [N]"][i] == springs[n]["force"]
        assert cols["J2.Rx_world [N]"][i] == joints[n]["reaction_force_world"][0]
        assert cols["J2.engaged [0/1]"][i] == float(joints[n]["engaged"])
        assert cols["booster_right-core.clearance [m]"][i] == gaps[n]["distance"]


def test_relative_acceleration_in_a_rotating_reference_frame():
    """Kinematics identities: a point fixed in a frame spinning at ω has zero
    acceleration seen from that frame; a point at rest in the world, seen from a frame
    spinning about z, moves on a circle: a_rel = -ω² r_rel (centripetal). 1e-12."""
    omega = np.array([0.0, 0.0, 0.7])
    q = np.array([np.cos(0.2), 0.0, 0.0, np.sin(0.2)])  # 0.4 rad about z, (w, x, y, z)
    ref = {"position_world": np.array([1.0, 2.0, 0.0]), "velocity_world": np.array([0.3, 0.0, 0.0]),
           "acceleration_world": np.zeros(3), "angular_velocity_world": omega,
           "angular_acceleration_world": np.zeros(3), "orientation_wxyz": q}
    r = np.array([2.0, -1.0, 0.0])
    attached = {"position_world": ref["position_world"] + r,
                "velocity_world": ref["velocity_world"] + np.cross(omega, r),
                "acceleration_world": np.cross(omega, np.cross(omega, r))}
    np.testing.assert_allclose(relative_acceleration(ref, attached), 0.0, atol=1e-12)
    at_rest = {"position_world": ref["position_world"] + r, "velocity_world": np.zeros(3),
               "acceleration_world": np.zeros(3)}
    still_ref = {**ref, "velocity_world": np.zeros(3)}
    c, s = np.cos(0.4), np.sin(0.4)
    r_rel = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]]) @ r
    np.testing.assert_allclose(relative_acceleration(still_ref, at_rest), -0.49 * r_rel, atol=1e-12)


def _shoelace(ring):
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * abs(np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1]))


def test_figure_data_and_final_outlines(standard_history):
    """The ΔX series is the relative position; the final outlines enclose the analytic
    planform area 2∫r ds (core: cone 3 x 0.75 plus cylinder 16 x 0.75 -> 26.25 m²;
    booster: 0.75 + 9 = 9.75 m², invariant under the booster's rotation; exact up to
    rounding, 1e-9) and pass through the nose point p + R nose_body."""
    run = standard_history
    fig = relative_position([run])
    series = {s.label: s for s in fig.panels[0].series}
    np.testing.assert_array_equal(series["standard: booster_right"].y,
                                  run.relative["booster_right"].position[:, 0])
    outlines = {s.label: np.column_stack([s.x, s.y]) for s in final_positions([run]).panels[0].series}
    assert _shoelace(outlines["standard: core"]) == pytest.approx(26.25, rel=1e-9)
    assert _shoelace(outlines["standard: booster_right"]) == pytest.approx(9.75, rel=1e-9)
    state = {k: v[-1] for k, v in vars(run.bodies["booster_right"]).items()}
    nose = state["position_world"] + quat_to_matrix(state["orientation_wxyz"]) @ np.array([-5.5, 0, 0])
    assert np.min(np.linalg.norm(outlines["standard: booster_right"] - nose[:2], axis=1)) < 1e-12


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.images, self.figure_ids, self.links = {}, [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "figure":
            self.figure_ids.append(a["id"])
        elif tag == "img":
            self.images[a["alt"]] = a["src"]
        elif tag == "a":
            self.links.append(a["href"])


def test_overlay_page_references_every_figure(standard_history, standard_report):
    """Two runs (the short standard case against itself) overlay: twice the series,
    labels kept apart. The HTML parses, has one figure per PNG written, and each
    embedded data URI decodes to exactly that PNG file's bytes."""
    report = standard_report
    single = relative_position([standard_history])
    both = relative_position([standard_history, standard_history])
    assert len(both.panels[0].series) == 2 * len(single.panels[0].series)
    page = _Page()
    text = report.html.read_text(encoding="utf-8")
    page.feed(text)
    assert text.count("<td>complete</td>") == 2  # both recordings whole (inspect's checks)
    assert sorted(page.figure_ids) == sorted(report.figures) == sorted(page.images)
    for name, src in page.images.items():
        head, data = src.split(",", 1)
        assert head == "data:image/png;base64"
        assert base64.b64decode(data) == report.figures[name].read_bytes()
    assert {"relative_position", "relative_velocity", "relative_acceleration", "body_rates",
            "spring_forces", "joint_reactions", "clearance", "final_positions"} <= set(report.figures)
    assert [p.name for p in report.csv] == ["histories.csv", f"histories-{_label(report, 1)}.csv"]
    assert {"histories.csv"} <= set(page.links)


def _label(report, index):
    return report.csv[index].name[len("histories-"):-len(".csv")]


def _synthetic_with_loads_and_fields(path):
    """Three steps of one moving body with loads, a surface-pressure field with
    triangles, and a field whose arrays the report cannot read."""
    scenario = {"run": {"name": "synthetic", "reference_body": None}, "bodies": {"b": {
        "cm_world": [0.0, 0.0, 0.0], "orientation_wxyz": [1.0, 0.0, 0.0, 0.0]}}}
    msgs = []
    for n in range(3):
        t = 0.1 * (n + 1)
        msgs.append(("state/b", "jettison.BodyState", n, t, still_state("b", [t, 0, 0])))
        msgs.append(("loads/b", "jettison.BodyLoads", n, t, {
            "body": "b", "force_world": [10.0 * n, -3.0, 0.5], "moment_world": [0.0, 0.0, 2.0 * n]}))
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)
    msgs.append(("field/cfd/surface", "jettison.Field", 2, 0.3, {
        "source": "cfd", "name": "surface", "kind": "surface_pressure",
        "arrays": {"points_world_m": points, "pressure_pa": np.array([1e4, 2e4, 3e4, 4e4]),
                   "triangles": np.array([[0, 1, 2], [1, 3, 2]], np.int32)}}))
    msgs.append(("field/cfd/odd", "jettison.Field", 2, 0.3, {
        "source": "cfd", "name": "odd", "kind": "slice", "arrays": {"rho": np.ones(3)}}))
    return write_run(path, scenario, msgs), points


def test_loads_and_pressure_fields_from_a_synthetic_run(tmp_path):
    """No solver writes loads with fields yet: a synthetic run written by the
    recorder's code. The force figure and CSV hold the recorded loads exactly; the
    pressure figure's dots are the field's points and pressures; the unreadable field
    is named in the notes, not fatal; the figures draw."""
    path, points = _synthetic_with_loads_and_fields(tmp_path / "synthetic.mcap")
    run = load_history(path)
    figures, notes = all_figures([run])
    by_name = {f.name: f for f in figures}
    fx = by_name["aero_forces"].panels[0].series[0]
    np.testing.assert_array_equal(fx.y, [0.0, 10.0, 20.0])
    field = by_name["field_0_cfd_surface"].panels[0].series[0]
    np.testing.assert_array_equal(np.column_stack([field.x, field.y]), points[:, :2])
    np.testing.assert_array_equal(field.values, [1e4, 2e4, 3e4, 4e4])
    assert field.triangles.shape == (2, 3)
    assert any("cfd/odd" in n and "pressure" in n for n in notes)
    assert png_bytes(by_name["field_0_cfd_surface"], 1)[:8] == b"\x89PNG\r\n\x1a\n"
    report = make_report(path, out=tmp_path / "out")
    _header, cols = _read_csv(report.csv[0])
    np.testing.assert_array_equal(cols["b.Mz_world [N m]"], [0.0, 2.0, 4.0])
    assert "field_0_cfd_surface" in report.figures


def test_a_run_without_fields_says_so(falling_report):
    """Absence is handled: no field figures, a note saying there were no field/* messages."""
    assert not any(name.startswith("field_") for name in falling_report.figures)
    assert any("no field/* messages" in n for n in falling_report.notes)


# --- The verdict first --------------------------------------------------------------------

def test_verdict_equals_summary_json(standard_history, tmp_path):
    """Reference: summary.json, which jettison.summary builds from the same MCAP by its own
    pass (the last state message per body). The verdict's ΔX, ΔY, ΔVy, yaw and r per
    booster equal it to rounding (1e-12), its minimum clearance is summary's smallest
    min_clearance (value and time exact; both pairs named, the case being mirror-symmetric),
    and nothing touched. The page shows the
    verdict before the runs and the events, with those numbers."""
    import json

    from jettison.tools.report.verdict import verdict

    summary = json.loads((short_standard_run().parent / "summary.json").read_text())
    v = verdict(standard_history)
    assert set(v.bodies) == {"booster_left", "booster_right"}
    for body, figures in v.bodies.items():
        s = summary["bodies"][body]
        expected = {"dX": s["position"][0], "dY": s["position"][1], "dVy": s["velocity"][1],
                    "yaw_deg": s["yaw_deg"], "r": s["angular_velocity"][2]}
        for key, value in expected.items():
            assert figures[key] == pytest.approx(value, rel=1e-12, abs=1e-12), (body, key)
    best = min(c["value"] for c in summary["min_clearance"].values())
    tied = sorted(p for p, c in summary["min_clearance"].items() if c["value"] - best <= 1e-9)
    assert len(tied) == 2  # the no-air case is mirror-symmetric: both boosters equally close
    assert v.min_clearance.pair == ", ".join(tied) and v.min_clearance.value_m == best
    assert v.min_clearance.t == summary["min_clearance"][tied[0]]["t"]
    assert not v.recontact and v.contacts == []
    assert v.t_end == pytest.approx(summary["t_end"], abs=1e-12)
    report = make_report(short_standard_run(), out=tmp_path)
    text = report.html.read_text(encoding="utf-8")
    assert text.index("id=\"verdict-table\"") < text.index("<h2>Runs</h2>") < text.index("<h2>Events")
    assert f"{v.bodies['booster_right']['dVy']:.4f}" in text and "no re-contact" in text


def test_where_the_minimum_clearance_lies():
    """Analytic case: two cylinders r = 1, length 10 along x, A at the origin, B 3 m
    above in y and yawed by θ = 0.1 rad about its CM, so that its nose rim comes
    closest: distance 2 − 5 sin θ − cos θ = 0.5058 m, at station 0 of B and, on A,
    below B's nose rim corner: x = 5 − 5 cos θ + sin θ = 0.1248 m. Dense sampling then
    local refinement: the distance to 0.1 mm (the recorded clearance's own accuracy),
    the stations to 5 mm."""
    from jettison.tools.report.closest import closest_points

    def body(cm):
        return {"cm_world": cm, "orientation_wxyz": [1, 0, 0, 0], "shape": {
            "kind": "revolution", "nose_world": [cm[0] - 5.0, cm[1], 0.0], "axis_world": [1, 0, 0],
            "segments": [{"kind": "cone", "length": 1e-9, "radius_start": 1.0, "radius_end": 1.0},
                         {"kind": "cylinder", "length": 10.0, "radius": 1.0}]}}

    theta = 0.1
    scenario = {"bodies": {"A": body([5.0, 0.0, 0.0]), "B": body([5.0, 3.0, 0.0])}}
    poses = {"A": ([5.0, 0.0, 0.0], [1, 0, 0, 0]),
             "B": ([5.0, 3.0, 0.0], [np.cos(theta / 2), 0, 0, np.sin(theta / 2)])}
    found = closest_points(scenario, ("A", "B"), poses)
    assert found.distance_m == pytest.approx(2 - 5 * np.sin(theta) - np.cos(theta), abs=1e-4)
    assert found.on_b.station_m == pytest.approx(0.0, abs=5e-3)
    assert found.on_a.station_m == pytest.approx(5 - 5 * np.cos(theta) + np.sin(theta), abs=5e-3)
    assert "B 0.00 m aft of its nose" in found.describe()


def test_where_agrees_with_the_recorded_clearance(standard_history):
    """Second method: at the step of the standard case's minimum clearance, the dense
    search's distance equals the recorded clearance (the bus's own refined search,
    accurate to 0.1 mm) to 0.1 mm, and its two points are that far apart."""
    from jettison.tools.report.verdict import verdict

    m = verdict(standard_history).min_clearance
    assert m.where is not None
    assert m.where.distance_m == pytest.approx(m.value_m, abs=1e-4)
    gap = np.linalg.norm(m.where.on_a.point_world - m.where.on_b.point_world)
    assert gap == pytest.approx(m.value_m, abs=1e-4)


def _two_synthetic_runs(tmp_path):
    """Two runs of a body `b` beside a fixed body `a`: the second drifts 0.5 m further in
    x and its clearance dips below 0 (a re-contact) at step 2; remesh events repeat."""
    scenario = {"run": {"name": "synthetic", "reference_body": None}, "safety": {"min_clearance": 0.02},
                "bodies": {"a": {"cm_world": [0, 0, 0], "orientation_wxyz": [1, 0, 0, 0]},
                           "b": {"cm_world": [0, 0, 0], "orientation_wxyz": [1, 0, 0, 0]}}}
    paths = []
    for k, (shift, distances) in enumerate(((0.0, (0.2, 0.1, 0.05)), (0.5, (0.2, 0.1, -0.01)))):
        msgs = []
        for n in range(3):
            t = 0.1 * (n + 1)
            msgs.append(("state/b", "jettison.BodyState", n, t, still_state("b", [t + shift, 1.0, 0])))
            msgs.append(("clearance/a-b", "jettison.Clearance", n, t,
                         {"pair": "a-b", "distance": distances[n]}))
            msgs.append(("events/cfd", "jettison.Event", n, t, {
                "kind": "remesh", "name": "cfd", "event_t": t, "bodies": [], "detail": {}}))
        folder = tmp_path / f"run{k}"
        folder.mkdir()
        paths.append(write_run(folder / "run.mcap", {**scenario, "run": {
            "name": f"case{k}", "reference_body": None}}, msgs))
    return paths


def test_compare_verdicts_side_by_side_with_differences(tmp_path):
    """Two synthetic runs: the second's ΔX is 0.5 m larger (its states say so), it
    touches (clearance −0.01 m at t = 0.3 s: re-contact yes, the [safety] margin not
    met); the table's differences are the second minus the first; three remeshes are
    one events row with count 3 and the span 0.1 – 0.3 s; a summary.json uncertainty
    band is shown as given."""
    import json

    from jettison.tools.report.page import grouped_events
    from jettison.tools.report.verdict import verdict_rows

    first, second = _two_synthetic_runs(tmp_path)
    (second.parent / "summary.json").write_text(json.dumps(
        {"uncertainty": {"preset": "coarse", "b": {"dVy": [1.8, 1.95]}}}))
    report = make_report(first, compare=[second], out=tmp_path / "out")
    v0, v1 = report.verdicts
    assert (v0.recontact, v1.recontact) == (False, True)
    assert v1.contacts[0]["t"] == pytest.approx(0.3) and v1.contacts[0]["pair"] == "a-b"
    assert (v0.safe_margin, v1.safe_margin) == (True, False)
    assert v0.min_clearance.where is None  # bodies without shapes: not known
    rows = {r.label: r for r in verdict_rows([v0, v1])}
    assert rows["b ΔX [m]"].differences()[0] == pytest.approx(0.5, abs=1e-12)
    assert rows["minimum clearance [m]"].differences()[0] == pytest.approx(-0.06, abs=1e-12)
    assert rows["uncertainty: b / dVy"].cells == ["–", "[1.8, 1.95]"]
    assert rows["  where"].cells == ["not known", "not known"]
    groups = grouped_events(load_history(first).events)
    assert [(g["kind"], g["count"], g["t_first"], g["t_last"]) for g in groups] == \
        [("remesh", 3, pytest.approx(0.1), pytest.approx(0.3))]
    text = report.html.read_text(encoding="utf-8")
    assert "RE-CONTACT" in text and "case1 − case0" in text and text.count(">remesh<") == 2


def test_round_off_panels_are_said_not_plotted():
    """A panel spanning less than 1e-9 of the figure's largest value (ΔZ of 1e-16 m beside
    ΔX of metres) goes into the note with its values; a small but real signal (1e-3 m)
    stays; a figure of zeros keeps only its note and draws no PNG."""
    from jettison.tools.report.figures import Figure, Panel, Series, drop_round_off

    t = np.linspace(0, 1, 50)
    noise = 1e-16 * np.sin(37 * t)

    def fig(*ys):
        return Figure("f", "f", [Panel(f"y{k} [m]", [Series("s", t, y, 0)]) for k, y in enumerate(ys)])

    out = drop_round_off(fig(3.0 * t, 1e-3 * t, noise))
    assert [p.ylabel for p in out.panels] == ["y0 [m]", "y1 [m]"]
    assert "y2 [m]: 0 to round-off" in out.note and "not plotted" in out.note
    offset = drop_round_off(fig(3.0 * t, 2.0 + noise))
    assert [p.ylabel for p in offset.panels] == ["y0 [m]"] and "y1 [m]: 2 to round-off" in offset.note
    empty = drop_round_off(fig(0 * t, 0 * t))
    assert empty.panels == [] and png_bytes(empty, 1) is None and "identically 0" in empty.note


def test_standard_case_delta_z_is_round_off(standard_report):
    """The no-air standard case is planar (the boosters move in x-y): ΔZ, ΔVz, ΔAz and
    the rates p, q are zero to round-off, said in the notes; ΔX, ΔY and r are drawn."""
    history = load_history(short_standard_run())
    figures = {f.name: f for f in all_figures([history])[0]}
    position = figures["relative_position"]
    assert [p.ylabel for p in position.panels] == ["ΔX [m]", "ΔY [m]"] and "ΔZ [m]" in position.note
    assert [p.ylabel for p in figures["body_rates"].panels] == ["r [rad/s]"]


def test_pressure_fields_in_cp_with_a_diverging_map(tmp_path):
    """Cp = (p − p∞) / q∞ with q∞ = γ p∞ M² / 2 (the ideal-gas identity, independent of
    the solver's ρ and |V|): the figure's values are the recorded pressures in Cp to
    1e-12; the colour map is diverging, and the view is zoomed on the body (its outline
    with a margin), not the whole slice."""
    path, points = _synthetic_with_loads_and_fields(tmp_path / "synthetic.mcap")
    run = load_history(path)
    flow = {"mach": 2.0, "pressure": 2.0e4, "temperature": 250.0, "gamma": 1.4, "gas_constant": 287.0}
    run.scenario = {**run.scenario, "flow": flow, "bodies": {"b": {
        "cm_world": [0.0, 0.0, 0.0], "orientation_wxyz": [1.0, 0.0, 0.0, 0.0], "shape": {
            "kind": "revolution", "nose_world": [0.0, 0.5, 0.0], "axis_world": [1.0, 0.0, 0.0],
            "segments": [{"kind": "cylinder", "length": 1.0, "radius": 0.1}]}}}}
    by_name = {f.name: f for f in all_figures([run])[0]}
    panel = by_name["field_0_cfd_surface"].panels[0]
    q_inf = 0.5 * 1.4 * 2.0e4 * 2.0**2
    np.testing.assert_allclose(panel.series[0].values, (np.array([1e4, 2e4, 3e4, 4e4]) - 2e4) / q_inf,
                               rtol=1e-12)
    assert panel.diverging and panel.colorbar.startswith("Cp")
    x0, x1, y0, y1 = panel.limits  # the body at the last state (x = 0.3 .. 1.3, y = 0.4 .. 0.6)
    assert x0 < 0.3 < 1.3 < x1 and y0 < 0.4 < 0.6 < y1 and (x1 - x0) < 1.6
    assert png_bytes(by_name["field_0_cfd_surface"], 1)[:4] == b"\x89PNG"
