"""The no-air standard case through docker compose, against `jettison run` on the host.

Reference: the same scenario run by the local launcher (`jettison run --no-aero`)
from the same checkout. The image installs the same code (a wheel of this
checkout) on the same dependency versions (docker/build.sh pins the image to this
environment's `pip freeze`, and the wheels are the same files), and runs on the
same CPU; the lockstep fixes the order of every computation. So every physics
value (state/*, springs/*, joints/*, events/*) must be equal, its numbers to
round-off: numpy's OpenBLAS may pick other kernels in the container than on the
host (it did on the CI machine: SkylakeX against Haswell), so the small matrix
products round differently (mcap_compare.FLOAT_REL_TOL, with the measured sizes).
Only the header fields (run_id, sender, sent_ns) may differ.

Message counts must match on every topic except the three whose count is set by
the wall clock, not by the computation: coord/status (progress, at a wall-clock
rate), participants/*/ready (repeated every 0.25 s until the run starts) and
participants/*/leave (sent while the recorder itself leaves, so it may or may not
be recorded).

Runs only through docker/ci.sh (JETTISON_DOCKER_TESTS=1): root, Debian's archive
and PyPI, a few minutes.
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest
from docker_env import (
    COMPOSE_FILE,
    TEST_IMAGE,
    build_images,
    compose_command,
    docker_lines,
    install_missing_packages,
    run,
    start_engine,
    stop_engine,
    timed,
)
from mcap_compare import first_difference, topic_counts, values_by_topic

from jettison.interface import topics, transport
from jettison.interface.mcap_reader import is_complete, read_messages
from jettison.scenario import builtin_scenario_path

pytestmark = pytest.mark.slow

WALL_CLOCK_TOPICS = ("coord/status", "participants/*/ready", "participants/*/leave")
RUN_TIMEOUT_S = 240.0


@pytest.fixture(scope="module")
def engine():
    """Packages, engine and images; the engine is stopped again if this started it."""
    assert os.geteuid() == 0, "the docker tests need root (apt-get, dockerd)"
    install_missing_packages()
    started = start_engine()
    try:
        networks = sorted(docker_lines("network", "ls", "-q"))
        build_images()
        yield {"compose": compose_command(), "networks": networks}
    finally:
        if started:
            stop_engine()
            alive = subprocess.run(["docker", "info"], capture_output=True).returncode == 0
            assert not alive, "the docker engine this test started still answers"


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("launcher") / "run"
    with timed("reference run (jettison run --no-aero)"):
        run([sys.executable, "-m", "jettison", "run", "--no-aero", "--quiet", "--out", str(out)],
            timeout=RUN_TIMEOUT_S)
    return out / "run.mcap"


class ComposeRun:
    """One compose project: its own name, router port, run id and output folder."""

    def __init__(self, engine: dict, out: Path, mode: str):
        self.compose = engine["compose"]
        self.project = f"jettison-test-{mode}-{os.getpid()}"
        self.run_id = f"docker-{mode}-{os.getpid()}"
        self.router = f"tcp/127.0.0.1:{transport.free_tcp_port()}"
        self.out = out
        self.mcap = out / f"{self.run_id}.mcap"
        self.env = {**os.environ, "JETTISON_IMAGE": TEST_IMAGE, "JETTISON_OUT": str(out),
                    "JETTISON_RUN_ID": self.run_id, "JETTISON_SCENARIO": "standard",
                    "JETTISON_NO_AERO": "1", "JETTISON_ZENOH_MODE": mode,
                    "JETTISON_ZENOH_CONNECT": self.router, "JETTISON_ROUTER_LISTEN": self.router}

    def command(self, *args: str) -> list[str]:
        return [*self.compose, "-p", self.project, "-f", str(COMPOSE_FILE), *args]

    def up(self, *services: str) -> subprocess.Popen:
        return subprocess.Popen(self.command("up", "--no-color", *services), env=self.env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)

    def exit_codes(self) -> dict[str, int]:
        ids = run(self.command("ps", "-a", "-q"), timeout=60, env=self.env).stdout.split()
        lines = docker_lines("inspect", "-f", "{{.Name}}={{.State.ExitCode}}", *ids) if ids else []
        return {line.split("=")[0].strip("/"): int(line.split("=")[1]) for line in lines}

    def down(self) -> None:
        run(self.command("down", "--remove-orphans"), timeout=120, env=self.env)

    def leftovers(self) -> list[str]:
        return docker_lines("ps", "-a", "-q", "--filter",
                            f"label=com.docker.compose.project={self.project}")


def wait(proc: subprocess.Popen, what: str) -> str:
    try:
        out, _ = proc.communicate(timeout=RUN_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
        pytest.fail(f"{what} did not finish within {RUN_TIMEOUT_S} s:\n{out[-4000:]}")
    assert proc.returncode == 0, f"{what} exited {proc.returncode}:\n{out[-4000:]}"
    return out


def wait_for_port(endpoint: str, timeout_s: float = 120.0) -> None:
    host, port = endpoint.split("/")[1].rsplit(":", 1)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            socket.create_connection((host, int(port)), 1.0).close()
            return
        except OSError:
            time.sleep(0.2)
    pytest.fail(f"nothing listens on {endpoint} after {timeout_s} s")


def counts_without_wall_clock(path: Path) -> Counter:
    return Counter({k: n for k, n in topic_counts(path).items()
                    if not any(topics.matches(p, k) for p in WALL_CLOCK_TOPICS)})


def assert_same_run(mcap: Path, reference: Path, run_id: str) -> None:
    assert is_complete(mcap), f"{mcap} has no summary: the recorder did not finish it"
    assert counts_without_wall_clock(mcap) == counts_without_wall_clock(reference)
    assert first_difference(values_by_topic(mcap), values_by_topic(reference)) == ""
    assert {rec.message["run_id"] for rec in read_messages(mcap)} == {run_id}


def run_all_in_compose(engine: dict, out: Path, mode: str) -> ComposeRun:
    run_ = ComposeRun(engine, out, mode)
    try:
        log = wait(run_.up(), f"compose up ({mode})")
        codes = run_.exit_codes()
        assert sorted(codes.values()) == [0, 0, 0, 0], f"exit codes {codes}:\n{log[-4000:]}"
    finally:
        run_.down()
    return run_


@pytest.mark.parametrize("mode", ["peer", "client"])
def test_compose_run_equals_the_launcher_run(engine, reference, tmp_path, mode):
    """Router, coordinator, recorder and dynamics in containers, services in `mode`:
    `up` ends by itself, every container exits 0, the MCAP on the host equals the
    launcher's (see the module docstring), and `down` leaves no container and no
    network behind."""
    with timed(f"compose run ({mode})"):
        run_ = run_all_in_compose(engine, tmp_path, mode)
    assert_same_run(run_.mcap, reference, run_.run_id)
    assert run_.leftovers() == []
    assert sorted(docker_lines("network", "ls", "-q")) == engine["networks"]


def test_recorder_on_the_host_joins_the_containers(engine, reference, tmp_path):
    """The recorder runs on the host (this environment's `jettison service`), the
    router, coordinator and dynamics in containers: same run, same MCAP."""
    run_ = ComposeRun(engine, tmp_path, "client")
    compose = run_.up("router", "coordinator", "dynamics")
    try:
        wait_for_port(run_.router)
        recorder = subprocess.Popen(
            [sys.executable, "-m", "jettison", "service", "recorder",
             "--scenario", str(builtin_scenario_path("standard")), "--no-aero",
             "--run-id", run_.run_id, "--connect", run_.router, "--out", str(run_.mcap)],
            env=run_.env,
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        wait(recorder, "the host's recorder")
        wait(compose, "compose up (router, coordinator, dynamics)")
        assert sorted(run_.exit_codes().values()) == [0, 0, 0]
    finally:
        if compose.poll() is None:
            compose.kill()
        run_.down()
    assert_same_run(run_.mcap, reference, run_.run_id)
    assert run_.leftovers() == []


def test_image_holds_a_regular_install(engine):
    """The image's jettison is a wheel installed into site-packages, not an editable
    link to a source tree (pip records `dir_info.editable` for those)."""
    code = ("import json, jettison, importlib.metadata as m; "
            "print(json.dumps([jettison.__file__, m.distribution('jettison').read_text("
            "'direct_url.json')]))")
    out = run(["docker", "run", "--rm", "--network", "none", "--entrypoint", "python",
               TEST_IMAGE, "-c", code], timeout=120).stdout
    path, direct_url = json.loads(out.strip().splitlines()[-1])
    assert "/site-packages/jettison/" in path
    assert "editable" not in (direct_url or "")
