"""The steady-flow cache (services/cfd/steady_case/cache.py): an unchanged mesh, [flow], [cfd] and
solver code hit and return exactly what was stored; a change of any of them misses;
the code fingerprinted is every module the solver imports, as Python itself loads
them (checked in a fresh interpreter); a damaged file is ignored, not trusted."""

import json
import subprocess
import sys
import textwrap
import zipfile

import numpy as np
import pytest

from jettison.services.cfd.mesh.boxmesh import box_mesh
from jettison.services.cfd.steady_case import cache
from jettison.services.cfd.steady_case.source_closure import import_closure

FLOW = {"mach": 1.6, "pressure": 4728.9, "temperature": 217.65}
CFD = {"preset": "draft", "order": 1}
# The modules the t0 solve is made of (coupled/flow.py converge_steady): the operator,
# the pseudo-time solver, the [cfd] settings, the free stream, RawMesh -> FVMesh.
# time.settled: the loads stop, which decides where a t0 solve stopped on its loads ends
# (it was once left out, so a change to it reused flows that the new stop ends elsewhere).
STEADY_SOLVE_MODULES = ("euler.residual", "time.steady", "time.settled", "settings", "euler.gas",
                        "mesh.finite_volume")


@pytest.fixture
def raw(tmp_path, monkeypatch):
    monkeypatch.setenv("JETTISON_CACHE_DIR", str(tmp_path))
    return box_mesh((3, 3, 3), jitter=0.1, seed=1)


def _stored(raw):
    """A flow stored under the key of (raw, FLOW, CFD) and the current solver code."""
    U = np.random.default_rng(0).uniform(1.0, 2.0, (raw.tets.shape[0], 5))
    cache.store_steady(cache.steady_key(raw, FLOW, CFD), U, {"iterations": 7})
    return U


def test_round_trip_is_exact(raw, tmp_path):
    U = _stored(raw)
    key = cache.steady_key(raw, FLOW, CFD)
    assert sorted(p.name for p in (tmp_path / "steady").iterdir()) == [f"{key}.npz"]
    U_back, record = cache.load_steady(key, raw.tets.shape[0])
    np.testing.assert_array_equal(U_back, U)
    assert record == {"iterations": 7}


def test_unchanged_inputs_hit_and_any_changed_setting_or_mesh_misses(raw):
    U = _stored(raw)
    n = raw.tets.shape[0]
    same = box_mesh((3, 3, 3), jitter=0.1, seed=1)  # rebuilt, equal arrays
    hit = cache.load_steady(cache.steady_key(same, dict(reversed(FLOW.items())), dict(CFD)), n)
    assert hit is not None and np.array_equal(hit[0], U)  # key order in a table does not matter
    misses = [(box_mesh((3, 3, 3), jitter=0.1, seed=2), FLOW, CFD),
              (raw, {**FLOW, "mach": 1.7}, CFD),
              (raw, FLOW, {**CFD, "order": 2}),
              (raw, FLOW, {**CFD, "gradient_stencil": "face"})]
    for mesh, flow, cfd in misses:
        assert cache.load_steady(cache.steady_key(mesh, flow, cfd), n) is None, (flow, cfd)


def test_a_change_of_any_fingerprinted_source_misses(raw, tmp_path, monkeypatch):
    """Each file's bytes reach the key: one byte changed in any of them is another solver."""
    _stored(raw)
    key = cache.steady_key(raw, FLOW, CFD)
    sources = cache.solver_sources()
    edited = tmp_path / "edited.py"
    for name, path in sources.items():
        source = path.read_bytes()
        edited.write_bytes(source[:-1] + bytes([source[-1] ^ 1]) if source else b"#")  # one byte changed
        monkeypatch.setattr(cache, "solver_sources", lambda name=name: {**sources, name: edited})
        changed = cache.steady_key(raw, FLOW, CFD)
        assert changed != key, name
        assert cache.load_steady(changed, raw.tets.shape[0]) is None
    copy = tmp_path / "copy.py"
    residual = "jettison.services.cfd.euler.residual"
    copy.write_bytes(sources[residual].read_bytes())
    monkeypatch.setattr(cache, "solver_sources", lambda: {**sources, residual: copy})
    assert cache.steady_key(raw, FLOW, CFD) == key  # the same bytes elsewhere: the same solver


def _write(root, files):
    for relative, text in files.items():
        path = root / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))


def test_a_module_the_solver_comes_to_import_is_covered(tmp_path, monkeypatch):
    """A toy package whose import graph is known by construction: the closure holds what
    the entry reaches (relative, absolute, package-level and function-level imports,
    and the packages above), not the module nobody imports, until someone imports it."""
    _write(tmp_path, {
        "toysolver/__init__.py": "",
        "toysolver/residual.py": """
            import os
            from .flux import roe
            from . import gas
            from .gas import GAMMA
            """,
        "toysolver/flux/__init__.py": "",
        "toysolver/flux/roe.py": "import toysolver.flux.euler\n",
        "toysolver/flux/euler.py": "",
        "toysolver/gas.py": "GAMMA = 1.4\n",
        "toysolver/unused.py": "X = 1\n",
    })
    monkeypatch.syspath_prepend(str(tmp_path))
    reached = {"toysolver", "toysolver.residual", "toysolver.flux", "toysolver.flux.roe",
               "toysolver.flux.euler", "toysolver.gas"}
    closure = import_closure(["toysolver.residual"])
    assert set(closure) == reached
    assert closure["toysolver.flux.roe"] == tmp_path / "toysolver" / "flux" / "roe.py"
    before = cache.solver_fingerprint(closure)
    _write(tmp_path, {"toysolver/gas.py": """
        GAMMA = 1.4

        def later():
            from .unused import X
            return X
        """})
    closure = import_closure(["toysolver.residual"])
    assert set(closure) == reached | {"toysolver.unused"}
    assert cache.solver_fingerprint(closure) != before
    assert "toysolver" not in sys.modules  # found by reading, nothing was imported


def test_every_module_the_steady_solve_loads_is_fingerprinted():
    """Reference: Python's own import system. A fresh interpreter imports the steady
    solve's modules; every project module it then holds (sys.modules) must be
    fingerprinted, from the same file."""
    script = textwrap.dedent(f"""
        import importlib, json, sys
        for name in {STEADY_SOLVE_MODULES!r}:
            importlib.import_module("jettison.services.cfd." + name)
        print(json.dumps({{n: getattr(m, "__file__", None) for n, m in sys.modules.items()
                          if n == "jettison" or n.startswith("jettison.")}}))
    """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    loaded = json.loads(out.stdout.splitlines()[-1])
    sources = cache.solver_sources()
    assert set(loaded) - set(sources) == set()
    assert all(str(sources[name]) == file for name, file in loaded.items() if file is not None)
    assert len(loaded) > len(STEADY_SOLVE_MODULES)  # their imports were followed


def test_damaged_or_mismatched_entries_are_ignored(raw, tmp_path):
    U = _stored(raw)
    key = cache.steady_key(raw, FLOW, CFD)
    n = raw.tets.shape[0]
    path = tmp_path / "steady" / f"{key}.npz"
    good = path.read_bytes()
    assert cache.load_steady(key, n + 1) is None  # another mesh's cell count
    flipped = bytearray(good)
    flipped[len(good) // 2] ^= 0xFF
    for damaged in (b"not a zip", good[: len(good) // 2], bytes(flipped)):
        path.write_bytes(damaged)
        assert cache.load_steady(key, n) is None
    cache.store_steady(key, np.full((n, 5), np.nan), {})
    assert cache.load_steady(key, n) is None  # not a flow
    with zipfile.ZipFile(path, "w") as archive:  # a zip without the record
        with archive.open("U.npy", "w") as member:
            np.save(member, U)
    assert cache.load_steady(key, n) is None
    cache.store_steady(key, U, {"iterations": 7})  # a damaged entry is overwritten
    assert np.array_equal(cache.load_steady(key, n)[0], U)
