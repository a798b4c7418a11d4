"""Every snippet of docs/attach-a-solver.md, run in order in an empty folder."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
DOC = ROOT / "docs" / "attach-a-solver.md"
FENCE = re.compile(r"^```(\w+)([^\n]*)\n(.*?)^```", re.S | re.M)
pytestmark = pytest.mark.slow


def snippets() -> list[tuple[str, dict, str]]:
    out = []
    for lang, flags, body in FENCE.findall(DOC.read_text()):
        words = dict(w.split("=", 1) if "=" in w else (w, True) for w in flags.split())
        if "file" in words or "run" in words:
            out.append((lang, words, body))
    return out


def test_doc_has_the_promised_snippets():
    kinds = [(lang, "file" in w, "run" in w) for lang, w, _ in snippets()]
    assert sum(f for _, f, _ in kinds) >= 3 and sum(r for _, _, r in kinds) >= 4


def test_every_snippet_runs(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(tmp_path),
           "PATH": os.pathsep.join([str(Path(sys.executable).parent), os.environ["PATH"]])}
    for lang, words, body in snippets():
        body = body.replace("STANDARD", str(ROOT / "config" / "standard.toml"))
        if "file" in words:
            (tmp_path / words["file"]).write_text(body)
            continue
        command = ["bash", "-euo", "pipefail", "-c", body] if lang == "sh" else [
            sys.executable, "-c", body]
        done = subprocess.run(command, cwd=tmp_path, env=env, capture_output=True, text=True,
                              timeout=300)
        assert done.returncode == 0, f"snippet failed:\n{body}\n{done.stdout}\n{done.stderr}"
