"""The docker tests need root, Debian's archive, PyPI and minutes: docker/ci.sh runs
them (it sets JETTISON_DOCKER_TESTS=1); a plain `pytest` does not collect them."""

import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))


def pytest_ignore_collect(collection_path, config):
    if os.environ.get("JETTISON_DOCKER_TESTS") != "1":
        return True
    return None


def pytest_terminal_summary(terminalreporter):
    from docker_env import TIMINGS

    for step, seconds in TIMINGS.items():
        terminalreporter.write_line(f"docker: {step}: {seconds:.0f} s")
