"""`jettison run --live`: the run served over Foxglove's WebSocket server as it goes.

A client speaking the SDK's protocol (tests/support/foxglove_viewer.py, on the
`websockets` package) connects as the Foxglove app does, checks the advertised
channels, subscribes, and decodes the messages with protobuf classes built from the
SDK's own schema definitions (tests/support/foxglove_schemas.py)."""

from __future__ import annotations

import json
import threading

import numpy as np
import pytest
from foxglove_schemas import sdk_class
from foxglove_viewer import Viewer
from tools_runs import ROOT, falling_point_run, still_state

from jettison.interface import messages
from jettison.interface.participant import RunContext
from jettison.interface.transport import free_tcp_port
from jettison.launcher import Launcher, LiveOptions, check_live
from jettison.services.live.participant import LiveSettings, LiveView
from jettison.tools.foxglove.colour import COOL, WARM, WHITE

FALLING = ROOT / "config" / "examples" / "falling-point.toml"
G = 9.80665  # m/s², the falling-point scenario's gravity along +x
STEPS = 1000  # t_end 1 s at coupling_dt 1e-3


def _decoded(viewer: Viewer, topic: str) -> list[tuple[int, object]]:
    cls, _schema = sdk_class(viewer.channels[topic]["schemaName"])
    return [(log_time, cls.FromString(data)) for log_time, data in viewer.messages[topic]]


def _check_advertised(viewer: Viewer, topic: str, schema_name: str) -> None:
    """The channel carries the SDK's own schema, byte for byte, protobuf-encoded."""
    import base64

    channel = viewer.channels[topic]
    _cls, schema = sdk_class(schema_name)
    assert channel["schemaName"] == schema_name and channel["encoding"] == "protobuf"
    assert base64.b64decode(channel["schema"]) == schema.data


def test_live_run_serves_every_state_and_ends_as_the_plain_run(tmp_path):
    """Reference: the closed form x = g t² / 2 of the falling point (exact in the
    participant, so to round-off here) at each transform's own time, and the plain run
    (no --live) for the summary. With --live-wait the run starts once the viewer has
    subscribed, so the viewer sees every state: t0 and the 1000 steps."""
    port = free_tcp_port()
    launcher = Launcher(FALLING, tmp_path / "live", show_progress=False, live=LiveOptions(port, wait=True))
    results = []
    runner = threading.Thread(target=lambda: results.append(launcher.run()))
    runner.start()
    try:
        with Viewer(port) as viewer:
            assert viewer.until(lambda: {"/tf", "/bodies", "/loads", "/events"} <= set(viewer.channels), 60)
            assert "time" in viewer.server_info["capabilities"]
            _check_advertised(viewer, "/tf", "foxglove.FrameTransform")
            _check_advertised(viewer, "/events", "foxglove.Log")
            viewer.subscribe("/tf")
            viewer.drain(120)  # until the run is over and the server closes
    finally:
        runner.join(120)
    result = results[0]
    assert result.status == "completed", result.error

    transforms = _decoded(viewer, "/tf")
    times = [m.timestamp.seconds + 1e-9 * m.timestamp.nanos for _log, m in transforms]
    assert [log for log, _m in transforms] == [round(t * 1e9) for t in times]
    np.testing.assert_allclose(times, np.arange(STEPS + 1) * 1e-3, atol=1e-12)
    for t, (_log, m) in zip(times, transforms, strict=True):
        assert (m.parent_frame_id, m.child_frame_id) == ("world", "point")
        assert m.translation.x == pytest.approx(0.5 * G * t * t, rel=1e-12, abs=1e-15)
        assert (m.translation.y, m.translation.z) == (0.0, 0.0)
        assert (m.rotation.w, m.rotation.x, m.rotation.y, m.rotation.z) == (1.0, 0.0, 0.0, 0.0)
    assert viewer.times == sorted(viewer.times) and viewer.times[-1] == 10**9  # the clock: t_end

    plain = json.loads((falling_point_run().parent / "summary.json").read_text())
    same = ("status", "t_end", "steps", "events", "bodies", "min_clearance", "remeshes")
    assert {k: result.summary[k] for k in same} == {k: plain[k] for k in same}
    assert result.summary["recording"]["complete"]


FLOW = {"mach": 2.0, "pressure": 2.0e4, "temperature": 250.0, "gamma": 1.4, "gas_constant": 287.0}
P_INF, Q_INF = 2.0e4, 0.5 * 1.4 * 2.0e4 * 2.0**2  # q∞ = γ p∞ M² / 2


def _encoded(suffix: str, schema: str, step: int, t: float, fields: dict) -> tuple[str, bytes]:
    message = messages.stamp(messages.make(schema, **fields), "live-test", "test", step, t)
    return suffix, messages.encode(message)


def _surface(step: int, t: float, cp) -> tuple[str, bytes]:
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    return _encoded("field/cfd/surface_pressure", "jettison.Field", step, t, {
        "source": "cfd", "name": "surface_pressure", "kind": "surface_pressure",
        "arrays": {"points_m": points, "triangles": np.array([[0, 1, 2]], np.int32),
                   "pressure_pa": P_INF + Q_INF * np.asarray(cp, float)}})


def _colours(update) -> np.ndarray:
    return np.array([[c.r, c.g, c.b] for c in update.entities[0].triangles[0].colors])


def _subscribe(view: LiveView, viewer: Viewer, topic: str) -> None:
    """Subscribe, and wait until the server has taken the subscription (its callback)."""
    view.viewers.subscribed.clear()
    viewer.subscribe(topic)
    assert view.viewers.subscribed.wait(10)


def _watch_two_steps(view: LiveView, viewer: Viewer) -> None:
    assert viewer.until(lambda: "/loads" in viewer.channels, 10)
    _subscribe(view, viewer, "/loads")
    for suffix, payload in [_encoded("state/b", "jettison.BodyState", 0, 0.1, still_state("b", [0, 0, 0])),
                            _encoded("loads/b", "jettison.BodyLoads", 0, 0.1, {
                                "body": "b", "force_world": [100.0, 0, 0], "moment_world": [0, 0, 0]}),
                            _surface(0, 0.1, [0.0, 0.5, -0.25])]:
        view.on_sample(suffix, payload)
    assert viewer.until(lambda: "/field/cfd/surface_pressure" in viewer.channels
                        and viewer.messages["/loads"], 10)
    _check_advertised(viewer, "/field/cfd/surface_pressure", "foxglove.SceneUpdate")
    _subscribe(view, viewer, "/field/cfd/surface_pressure")  # late: the surface is already drawn
    assert viewer.until(lambda: viewer.messages["/field/cfd/surface_pressure"], 10)
    for suffix, payload in [_encoded("state/b", "jettison.BodyState", 1, 0.2, still_state("b", [0.1, 0, 0])),
                            _encoded("loads/b", "jettison.BodyLoads", 1, 0.2, {
                                "body": "b", "force_world": [0, 400.0, 0], "moment_world": [0, 0, 0]}),
                            _surface(1, 0.2, [0.0, 1.0, 0.0])]:
        view.on_sample(suffix, payload)
    assert viewer.until(lambda: len(viewer.messages["/field/cfd/surface_pressure"]) == 2
                        and len(viewer.messages["/loads"]) == 2, 10)


def test_live_scales_grow_and_a_late_viewer_gets_the_latest_surface():
    """Without the bus: messages handed to the observer as the runner would. Reference:
    Cp = (p − p∞)/q∞ on the diverging map over ±(largest |Cp| so far): the first surface
    (Cp 0, 0.5, −0.25) is white, red, half blue; the second (Cp 0, 1, 0) is drawn on the
    grown scale ±1. The force arrows: each the largest so far, so both at arrow_max (5 m).
    A viewer subscribing after a surface was drawn gets that surface at once."""
    scenario = {"run": {"name": "live", "reference_body": None, "join_timeout_s": 10.0}, "flow": FLOW,
                "bodies": {"b": {"cm_world": [0, 0, 0], "orientation_wxyz": [1, 0, 0, 0]}}}
    view = LiveView(LiveSettings(port=free_tcp_port()))
    view.setup(RunContext(run_id="live-test", name="live", scenario=scenario, t_start=0.0, t_end=0.2,
                          dt=0.1, stage=0, options={}))
    try:
        with Viewer(view.server.server.port) as viewer:
            _watch_two_steps(view, viewer)
    finally:
        view.teardown("completed")
    decoded = _decoded(viewer, "/field/cfd/surface_pressure")
    assert [log for log, _m in decoded] == [10**8, 2 * 10**8]  # the first one sent again on subscribing
    surfaces = [m for _log, m in decoded]
    np.testing.assert_allclose(_colours(surfaces[0]), [WHITE, WARM, 0.5 * WHITE + 0.5 * COOL], atol=1e-12)
    np.testing.assert_allclose(_colours(surfaces[1]), [WHITE, WARM, WHITE], atol=1e-12)
    assert [s.entities[0].metadata[0].value for s in surfaces] == [
        "Cp: blue -0.5 .. white 0 .. red +0.5", "Cp: blue -1 .. white 0 .. red +1"]
    arrows = [m.entities[0].arrows[0] for _log, m in _decoded(viewer, "/loads")]
    assert [a.shaft_length + a.head_length for a in arrows] == pytest.approx([5.0, 5.0], rel=1e-12)
    assert [a.pose.position.x for a in arrows] == [0.0, 0.1]  # tails at the CM of that step
    assert not view.failures


def test_live_refuses_a_port_in_use_before_anything_starts(tmp_path, capsys):
    """A clear error naming the option and the port, exit 2, and no run directory: nothing
    started."""
    import socket

    from jettison.cli import main

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        with pytest.raises(ValueError, match=f"--live-port {port}: 127.0.0.1:{port} cannot be listened on"):
            check_live(LiveOptions(port))
        assert main(["run", str(FALLING), "--out", str(tmp_path / "run"), "--live-port", str(port)]) == 2
    assert f"--live-port {port}" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()
    assert main(["run", str(FALLING), "--out", str(tmp_path / "run"), "--live-port", "0"]) == 2
    assert "must be a port number, 1 to 65535" in capsys.readouterr().err
