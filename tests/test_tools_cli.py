"""The `jettison` command line, run for real: the commands it lists, its exit codes and
error messages, and what `inspect` and `report` make of a small recorded run.

The expectations come from outside the CLI: the commands that the documentation tells
users to type, the file, key and value written into a bad scenario, and a falling point
(x = g t²/2 from rest, exact) written into a run file by the real recorder's code.
"""

from __future__ import annotations

import base64
import csv
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from tools_runs import write_run

from jettison.cli import main
from jettison.scenario import load_scenario

ROOT = Path(__file__).parents[1]
FALLING_POINT = ROOT / "config" / "examples" / "falling-point.toml"
G = 9.80665  # m/s², the falling-point scenario's gravity along +x
DT = 1e-3  # s, the scenario's coupling step
STEPS = 20  # recorded coupling steps after the initial stage


def jettison(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """`python -m jettison ARGS` in its own process, as a user runs it."""
    return subprocess.run([sys.executable, "-m", "jettison", *args], capture_output=True, text=True,
                          cwd=cwd, env={**os.environ, "PYTHONPATH": ""}, timeout=120)


def documented_commands() -> set[str]:
    """`jettison NAME` as the README and docs/ write it, in code spans and code blocks."""
    spans = re.compile(r"`jettison ([a-z][a-z-]*)")
    blocks = re.compile(r"^```[^\n]*\n(.*?)^```", re.S | re.M)
    command_line = re.compile(r"^\s*(?:\w+=\S+\s+)*jettison ([a-z][a-z-]*)", re.M)
    found: set[str] = set()
    for doc in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = doc.read_text()
        found |= set(spans.findall(text))
        for block in blocks.findall(text):
            found |= set(command_line.findall(block))
    return found


def test_help_lists_every_documented_command_and_each_has_its_own_help(capsys):
    done = jettison("--help")
    assert done.returncode == 0, done.stderr
    listed = set(re.search(r"\{([a-z,-]+)\}", done.stdout).group(1).split(","))
    assert listed == documented_commands()
    for name in sorted(listed):
        with pytest.raises(SystemExit) as exit_:
            main([name, "--help"])
        assert exit_.value.code == 0, name
        assert capsys.readouterr().out.startswith(f"usage: jettison {name}"), name


@pytest.mark.parametrize(("line", "key", "value", "problem"), [
    ("coupling_dt = -0.001", "run.coupling_dt", "-0.001", "must be > 0"),
    ("coupling_dtt = 0.001", "run.coupling_dtt", "0.001", "unknown key"),
])
def test_bad_scenario_exits_2_naming_file_key_and_value(tmp_path, line, key, value, problem):
    """The scenario is checked before anything starts: no run directory is made."""
    bad = tmp_path / "bad.toml"
    bad.write_text(f'extends = "{FALLING_POINT}"\n[run]\n{line}\n')
    done = jettison("run", str(bad), "--out", str(tmp_path / "run"), "--quiet")
    assert done.returncode == 2
    assert done.stderr.startswith(f"jettison: error: {bad}: {key} = {value}: {problem}")
    assert not (tmp_path / "run").exists()


def falling_point(t: float) -> dict:
    """BodyState of a point released at rest at the origin, gravity G along +x."""
    return {"body": "point", "position_world": [0.5 * G * t * t, 0, 0],
            "orientation_wxyz": [1, 0, 0, 0], "velocity_world": [G * t, 0, 0],
            "angular_velocity_world": [0, 0, 0], "angular_velocity_body": [0, 0, 0],
            "acceleration_world": [G, 0, 0], "angular_acceleration_world": [0, 0, 0]}


def recorded_run(path: Path, published_states: int | None = None) -> Path:
    """The initial stage and STEPS steps of the falling point, then a completed status
    claiming `published_states` states (default: as many as were recorded)."""
    states = [("state/point", "jettison.BodyState", n, (n + 1) * DT, falling_point((n + 1) * DT))
              for n in range(-1, STEPS)]
    claimed = len(states) if published_states is None else published_states
    status = {"state": "completed", "t_end": STEPS * DT, "progress": 1.0, "eta_s": 0.0,
              "error": "", "roster": [], "published": {"state/point": claimed, "coord/status": 1}}
    final = ("coord/status", "jettison.RunStatus", STEPS - 1, STEPS * DT, status)
    return write_run(path, load_scenario(FALLING_POINT), [*states, final])


def test_inspect_reports_what_was_recorded_and_exits_by_wholeness(tmp_path, capsys):
    """Exit 0, and the recorded keys, counts and final status, for a whole run; exit 1 when the
    coordinator counted messages that the file lacks (docs/tools.md)."""
    whole = recorded_run(tmp_path / "whole.mcap")
    assert main(["inspect", str(whole), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["topics"] == {
        "state/point": {"messages": STEPS + 1, "schema": "jettison.BodyState"},
        "coord/status": {"messages": 1, "schema": "jettison.RunStatus"}}
    assert report["final_status"] == {"state": "completed", "error": ""}
    lossy = recorded_run(tmp_path / "lossy.mcap", published_states=STEPS + 4)
    assert main(["inspect", str(lossy), "--quiet"]) == 1
    assert "MISSING 3 messages" in capsys.readouterr().out


def test_report_histories_are_the_recorded_motion(tmp_path, capsys):
    """histories.csv holds one row per recorded step with the closed-form position and
    velocity (the reference is the world: the scenario names no reference body); the
    self-contained HTML page embeds exactly the PNG files that were written."""
    run = recorded_run(tmp_path / "run.mcap")
    out = tmp_path / "report"
    assert main(["report", str(run), "--out", str(out), "--quiet"]) == 0
    with open(out / "histories.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    steps = np.array([int(r["step"]) for r in rows])
    t = np.array([float(r["t [s]"]) for r in rows])
    np.testing.assert_array_equal(steps, np.arange(-1, STEPS))
    np.testing.assert_allclose(t, (steps + 1) * DT, rtol=0, atol=1e-15)
    np.testing.assert_allclose([float(r["point.dX [m]"]) for r in rows], 0.5 * G * t**2, rtol=1e-12)
    np.testing.assert_allclose([float(r["point.dVx [m/s]"]) for r in rows], G * t, rtol=1e-12)
    pngs = {p.stem: p.read_bytes() for p in out.glob("*.png")}
    embedded = {alt: base64.b64decode(data) for alt, data in re.findall(
        r'<img alt="([^"]+)" src="data:image/png;base64,([^"]+)"', (out / "report.html").read_text())}
    assert pngs and embedded == pngs
