"""What the docker tests need from the machine: Debian's docker packages, a running
engine (started here when none runs, stopped again by whoever started it), the
compose command of this machine, and the project's image built from the checkout."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
DOCKER = REPO / "docker"
COMPOSE_FILE = DOCKER / "docker-compose.yml"
BASE_IMAGE = "jettison-base:bookworm"
TEST_IMAGE = "jettison:test"
# Debian's packages: docker.io is the engine and CLI; bookworm's docker-compose is
# compose v1 (python), trixie's is v2; neither ships docker-compose-plugin.
DEBIAN_PACKAGES = {"dockerd": "docker.io", "docker": "docker.io", "debootstrap": "debootstrap"}


# Seconds per provisioning step, printed at the end of the session (conftest.py).
TIMINGS: dict[str, float] = {}


@contextmanager
def timed(step: str):
    started = time.monotonic()
    try:
        yield
    finally:
        TIMINGS[step] = time.monotonic() - started


def run(cmd: list[str], timeout: float, **kwargs) -> subprocess.CompletedProcess:
    """Runs cmd, raising with its output when it fails (so the test log says why)."""
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, **kwargs)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}:\n"
                           f"{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}")
    return proc


def compose_command() -> list[str] | None:
    """`docker compose` (v2 plugin) where it exists, else the docker-compose program."""
    if shutil.which("docker") and subprocess.run(
            ["docker", "compose", "version"], capture_output=True).returncode == 0:
        return ["docker", "compose"]
    if shutil.which("docker-compose"):
        return ["docker-compose"]
    return None


def install_missing_packages() -> None:
    missing = sorted({pkg for prog, pkg in DEBIAN_PACKAGES.items() if not shutil.which(prog)})
    if compose_command() is None:
        missing.append("docker-compose")
    if missing:
        env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
        with timed(f"apt-get install {' '.join(missing)}"):
            run(["apt-get", "update", "-q"], timeout=300, env=env)
            run(["apt-get", "install", "-y", "-q", *missing], timeout=600, env=env)


def start_engine() -> bool:
    """True when this call started dockerd (and so must stop it)."""
    with timed("engine start"):
        out = run([str(DOCKER / "engine.sh"), "start"], timeout=60).stdout.split()
    return out[-1] == "started"


def stop_engine() -> None:
    run([str(DOCKER / "engine.sh"), "stop"], timeout=60)


def build_images() -> None:
    with timed("base image (build-base.sh)"):
        run([str(DOCKER / "build-base.sh"), BASE_IMAGE], timeout=900)
    with timed("service image (build.sh)"):
        run([str(DOCKER / "build.sh"), "--base", BASE_IMAGE, "--tag", TEST_IMAGE], timeout=900,
            env={**os.environ, "PYTHON": sys.executable})


def docker_lines(*args: str) -> list[str]:
    return run(["docker", *args], timeout=60).stdout.split()
