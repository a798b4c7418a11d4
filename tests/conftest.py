import os
import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).parent
sys.path.insert(0, str(TESTS / "support"))


@pytest.fixture
def support_on_path(monkeypatch):
    """Subprocesses started by the launcher can import tests/support participants."""
    paths = [str(TESTS / "support"), os.environ.get("PYTHONPATH", "")]
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(p for p in paths if p))
