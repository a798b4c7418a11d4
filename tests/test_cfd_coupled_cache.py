"""The steady-flow cache: a hit returns exactly what was stored, any change of the mesh
, of the [flow]/[cfd] settings or of the solver's code misses, and a damaged file is ignored, not trusted."""

import numpy as np
import pytest

from jettison.services.cfd import cache
from jettison.services.cfd.boxmesh import box_mesh

FLOW = {"mach": 1.6, "pressure": 4728.9, "temperature": 217.65}
CFD = {"preset": "draft", "order": 1}


@pytest.fixture
def raw(tmp_path, monkeypatch):
    monkeypatch.setenv("JETTISON_CACHE_DIR", str(tmp_path))
    return box_mesh((3, 3, 3), jitter=0.1, seed=1)


def test_round_trip_is_exact(raw, tmp_path):
    key = cache.steady_key(raw, FLOW, CFD)
    U = np.random.default_rng(0).uniform(1.0, 2.0, (raw.tets.shape[0], 5))
    path = cache.store_steady(key, U, {"iterations": 7})
    assert path.parent == tmp_path / "steady"
    U_back, record = cache.load_steady(key, raw.tets.shape[0])
    np.testing.assert_array_equal(U_back, U)
    assert record == {"iterations": 7}


def test_any_change_misses(raw):
    key = cache.steady_key(raw, FLOW, CFD)
    moved = box_mesh((3, 3, 3), jitter=0.1, seed=2)
    assert cache.steady_key(moved, FLOW, CFD) != key
    assert cache.steady_key(raw, {**FLOW, "mach": 1.7}, CFD) != key
    assert cache.steady_key(raw, FLOW, {**CFD, "order": 2}) != key
    assert cache.steady_key(raw, dict(reversed(FLOW.items())), CFD) == key  # order-free
    assert cache.load_steady(key, raw.tets.shape[0]) is None


def test_a_changed_discretisation_misses(raw, monkeypatch):
    """A flow converged by other solver code is another solution: its key differs."""
    key = cache.steady_key(raw, FLOW, CFD)
    monkeypatch.setattr(cache, "solver_fingerprint", lambda: "some other residual.py")
    assert cache.steady_key(raw, FLOW, CFD) != key


def test_the_fingerprint_covers_the_gradients_and_the_wall():
    """Every named source exists (a renamed module must not silently drop out)."""
    from pathlib import Path

    here = Path(cache.__file__).parent
    assert all((here / name).exists() for name in cache.SOLVER_SOURCES)
    assert len(cache.solver_fingerprint()) == 64


def test_damaged_or_mismatched_entries_are_ignored(raw, tmp_path):
    key = cache.steady_key(raw, FLOW, CFD)
    n = raw.tets.shape[0]
    cache.store_steady(key, np.ones((n + 1, 5)), {})
    assert cache.load_steady(key, n) is None  # wrong cell count
    (tmp_path / "steady" / f"{key}.npz").write_bytes(b"not a zip")
    assert cache.load_steady(key, n) is None
