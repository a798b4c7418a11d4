"""`jettison inspect`: counts, spans, participants and completeness of run files."""

from __future__ import annotations

import json
from collections import Counter

import pytest
from tools_runs import falling_point_run, write_run

from jettison.interface.mcap_reader import read_messages
from jettison.tools import inspect as inspect_tool
from jettison.tools._main import main as tools_main
from jettison.tools.runfile import RunFileError


def test_counts_span_and_participants_of_a_real_run():
    """Reference: the falling-point scenario (t_end 1 s, dt 1e-3: exactly 1000 coupling
    steps, one state per step command, the initial stage included) and an independent
    count through the interface's reader. Counts are integers: exact."""
    path = falling_point_run()
    report = inspect_tool.scan(path)
    counted = Counter(rec.suffix for rec in read_messages(path))
    assert {k: t["messages"] for k, t in report["topics"].items()} == dict(counted)
    steps = [r.message["step"] for r in read_messages(path, ["coord/step"])]
    assert sum(1 for n in steps if n >= 0) == 1000
    assert report["topics"]["state/point"] == {"messages": len(steps), "schema": "jettison.BodyState"}
    assert report["sim_time_s"] == pytest.approx([0.0, 1.0], abs=1e-12)
    assert set(report["participants"]) == {"point_mass", "recorder"}
    assert report["participants"]["recorder"]["observer"] is True
    assert report["participants"]["point_mass"]["stage"] == 0
    assert report["scenario"]["run"]["name"] == "falling-point"
    assert report["final_status"]["state"] == "completed"
    assert report["complete"] and report["completeness"]["missing"] == {}
    assert inspect_tool.is_whole(report)
    text = inspect_tool.format_report(report)
    assert "every published message recorded" in text and "state/point" in text


def test_truncated_file_is_reported_incomplete(tmp_path):
    """A file cut in the middle (a recorder killed mid-run) has no summary or footer:
    inspect must still read what is there and say the file is not finished."""
    data = falling_point_run().read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    report = inspect_tool.scan(cut)
    assert not report["complete"] and not inspect_tool.is_whole(report)
    assert 0 < report["messages"] < sum(1 for _ in read_messages(falling_point_run()))
    assert "NOT finished" in inspect_tool.format_report(report)


def test_missing_messages_from_the_completeness_record(tmp_path):
    """The recorder's completeness record compares its received counts with the
    coordinator's final `published` map: two state messages published but never
    received must show as missing 2 (integer counts: exact)."""
    scenario = {"run": {"name": "synthetic", "t_start": 0.0, "t_end": 0.003, "coupling_dt": 1e-3,
                        "reference_body": None}, "bodies": {}}
    state = {"body": "p", "position_world": [0, 0, 0], "orientation_wxyz": [1, 0, 0, 0],
             "velocity_world": [0, 0, 0], "angular_velocity_world": [0, 0, 0],
             "angular_velocity_body": [0, 0, 0], "acceleration_world": [0, 0, 0],
             "angular_acceleration_world": [0, 0, 0]}
    status = {"state": "completed", "t_end": 0.003, "progress": 1.0, "eta_s": 0.0, "error": "",
              "roster": [], "published": {"state/p": 3, "coord/status": 1}}
    path = write_run(tmp_path / "lost.mcap", scenario, [
        ("state/p", "jettison.BodyState", 0, 0.001, state),
        ("coord/status", "jettison.RunStatus", 0, 0.003, status)])
    report = inspect_tool.scan(path)
    assert report["complete"]
    assert report["completeness"]["missing"] == {"state/p": 2}
    assert not inspect_tool.is_whole(report)
    assert "MISSING 2 messages" in inspect_tool.format_report(report)


def test_cli_exit_codes_and_json(tmp_path, capsys):
    """Exit 0 for a whole run with --json that parses; 2 with a clear message for a
    file that is not MCAP (the ValueError path of the CLI)."""
    assert tools_main(["inspect", str(falling_point_run()), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["topics"]["state/point"]["messages"] >= 1000 and "scenario" not in out
    bad = tmp_path / "not.mcap"
    bad.write_text("hello")
    with pytest.raises(RunFileError, match="not an MCAP file"):
        inspect_tool.scan(bad)
    assert tools_main(["inspect", str(bad)]) == 2
    assert "not an MCAP file" in capsys.readouterr().err
