"""Every stop is clean: a signal to `jettison run`, a killed recorder, a failed or killed
service. References: the process table (no process of the run left), the wall clock
(the 3 s promised, the second a killed recorder may lose), and the recorded file."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from processes import pids_of, wait_for

from jettison.interface.mcap_reader import is_complete, read_messages, read_metadata

DATA = Path(__file__).parent / "data"
SUPPORT = Path(__file__).parent / "support"
CONFIG = Path(__file__).parents[1] / "config"
pytestmark = pytest.mark.slow


def _scenario(tmp_path: Path, name: str, extra: str = "") -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text((DATA / f"{name}.toml").read_text().replace("../../config", str(CONFIG)) + extra)
    return path


def _start(scenario: Path, out: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(SUPPORT)}
    return subprocess.Popen([sys.executable, "-m", "jettison", "run", str(scenario), "--out", str(out)],
                            env=env, text=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)




def _under_way(out: Path, scenario: Path, min_bytes: int = 20_000) -> None:
    mcap = out / "run.mcap"
    assert wait_for(lambda: pids_of("jettison", "service slow", str(scenario)), 60)
    assert wait_for(lambda: mcap.exists() and mcap.stat().st_size > min_bytes, 60), "no steps recorded"


def _strict_json(path: Path) -> dict:
    return json.loads(path.read_text(), parse_constant=lambda c: pytest.fail(f"bare {c} in {path}"))


def _final_status(mcap: Path) -> dict:
    return [r.message for r in read_messages(mcap, ["coord/status"])][-1]


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_signal_to_jettison_run_stops_every_service_within_3_s(tmp_path, signum):
    scenario, out = _scenario(tmp_path, "bus_slow"), tmp_path / "run"
    launcher = _start(scenario, out)
    _under_way(out, scenario)
    assert len(pids_of("jettison", "service", str(scenario))) == 4  # recorder, 2 participants, coordinator
    os.kill(launcher.pid, signum)
    sent = time.monotonic()
    gone = wait_for(lambda: not pids_of("jettison", "service", str(scenario)), 10)
    stopped_after = time.monotonic() - sent
    output, _ = launcher.communicate(timeout=60)
    assert gone and stopped_after < 3.0, (stopped_after, output)
    assert launcher.returncode == 128 + signum, output
    assert "Traceback" not in output, output
    summary = _strict_json(out / "summary.json")
    assert summary["status"] == "interrupted"
    assert summary["error"] == f"interrupted by {signal.Signals(signum).name}", summary["error"]
    mcap = out / "run.mcap"
    assert is_complete(mcap)
    completeness = read_metadata(mcap)["completeness"]
    assert completeness["status"] == "interrupted" and completeness["expected_known"] == "True"
    assert json.loads(completeness["missing"]) == {}, completeness  # it drained before it stopped
    assert _final_status(mcap)["state"] == "interrupted"
    assert 0 < summary["steps"] < 30_000


def test_a_killed_recorder_loses_at_most_the_last_second(tmp_path):
    """At 50 steps/s (a 20 ms participant) a 256 KiB chunk holds seconds of messages; the
    recorder closes a chunk every 0.5 s, so what it received over a second before a
    SIGKILL is in the file."""
    scenario = _scenario(tmp_path, "bus_slow", "")
    scenario.write_text(scenario.read_text().replace("delay_s = 0.005", "delay_s = 0.02"))
    out = tmp_path / "run"
    launcher = _start(scenario, out)
    _under_way(out, scenario)  # steps recorded: the stepping has begun (its start-up varies)
    time.sleep(3.0)  # well into the stepping, before a 256 KiB chunk could have filled
    recorder = pids_of("jettison", "service recorder", str(scenario))
    os.kill(recorder[0], signal.SIGKILL)
    killed_ns = time.time_ns()
    output, _ = launcher.communicate(timeout=60)
    assert launcher.returncode == 1 and "recorder" in output, output
    records = list(read_messages(out / "run.mcap", on_damage=lambda err: None))
    done = [r.message["step"] for r in records if r.suffix == "participants/slow/done"]
    assert done == list(range(-1, len(done) - 1)) and len(done) > 50, done[-3:]
    lost_s = (killed_ns - records[-1].log_time_ns) / 1e9
    assert lost_s < 1.0, f"the last {lost_s:.2f} s before the kill are lost"


def test_on_a_failure_the_recorder_drains_before_it_is_stopped(tmp_path):
    """The final status and the counts are in the file on the failure path too."""
    scenario, out = _scenario(tmp_path, "bus_failing"), tmp_path / "run"
    launcher = _start(scenario, out)
    output, _ = launcher.communicate(timeout=120)
    assert launcher.returncode == 1, output
    mcap = out / "run.mcap"
    completeness = read_metadata(mcap)["completeness"]
    assert completeness["status"] == "failed" and completeness["expected_known"] == "True", completeness
    assert json.loads(completeness["missing"]) == {}
    final = _final_status(mcap)
    assert final["state"] == "failed" and "solver blew up" in final["error"]
    assert is_complete(mcap)


def test_a_killed_coordinator_is_named_with_its_signal(tmp_path):
    scenario, out = _scenario(tmp_path, "bus_slow"), tmp_path / "run"
    launcher = _start(scenario, out)
    _under_way(out, scenario)
    os.kill(pids_of("jettison", "service coordinator", str(scenario))[0], signal.SIGKILL)
    output, _ = launcher.communicate(timeout=60)
    assert launcher.returncode == 1
    assert "coordinator was killed by SIGKILL" in output, output
    assert "exit -9" not in output
    assert not pids_of("jettison", "service", str(scenario)), "processes left behind"
    assert _strict_json(out / "summary.json")["status"] == "failed"
