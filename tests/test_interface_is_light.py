"""A solver author's environment stays small: the interface imports no solver library."""

from __future__ import annotations

import json
import pkgutil
import subprocess
import sys

import jettison.interface

HEAVY = ("dartpy", "numba", "gmsh", "llvmlite")


def test_interface_imports_no_dart_numba_or_gmsh():
    modules = [f"jettison.interface.{m.name}" for m in pkgutil.iter_modules(jettison.interface.__path__)]
    code = ("import importlib, json, sys\n"
            f"for m in {modules!r}: importlib.import_module(m)\n"
            "print(json.dumps(sorted(sys.modules)))")
    loaded = json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True,
                                       text=True, check=True).stdout)
    assert len(modules) >= 8
    assert not [m for m in loaded if m.split(".")[0] in HEAVY]
