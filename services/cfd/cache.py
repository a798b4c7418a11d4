"""A disk cache of converged steady flows, so that reruns of a scenario skip the t0 solve.

Key: SHA-256 of the mesh arrays (nodes, tets, boundary faces and patches: the cells'
order follows from them), of the [flow] and [cfd] tables as canonical JSON, and of the
source of the modules that define the discrete steady solution (`SOLVER_SOURCES`), so
that a changed discretisation never reuses a flow converged by the old one. Value:
U (M, 5) conservative cell averages plus a small JSON record of how it was converged.
Stored as <key>.npz under $JETTISON_CACHE_DIR, else ~/.cache/jettison/steady.
A corrupt or mismatched file is ignored (and overwritten), never trusted.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from .mesh.raw import RawMesh

# The modules whose code decides what "converged steady flow" means on a given mesh.
SOLVER_SOURCES = ("residual.py", "gradients.py", "boundary.py", "gas.py", "preprocess.py",
                  "flux", "limiters", "time/steady.py", "time/lusgs.py")


def solver_fingerprint() -> str:
    """SHA-256 of the SOLVER_SOURCES' Python files, in a fixed order."""
    h = hashlib.sha256()
    here = Path(__file__).parent
    for name in SOLVER_SOURCES:
        path = here / name
        for file in sorted(path.rglob("*.py")) if path.is_dir() else [path]:
            h.update(file.relative_to(here).as_posix().encode())
            h.update(file.read_bytes())
    return h.hexdigest()


def cache_dir() -> Path:
    root = os.environ.get("JETTISON_CACHE_DIR")
    base = Path(root) if root else Path.home() / ".cache" / "jettison"
    return base / "steady"


def steady_key(raw: RawMesh, flow: dict, cfd: dict) -> str:
    h = hashlib.sha256()
    for array in (raw.nodes, raw.tets, raw.boundary_faces, raw.boundary_patch):
        a = np.ascontiguousarray(array)
        h.update(str((a.dtype.str, a.shape)).encode())
        h.update(a.tobytes())
    h.update(json.dumps([[p.name, p.kind, p.body] for p in raw.patches]).encode())
    h.update(json.dumps({"flow": flow, "cfd": cfd}, sort_keys=True, default=str).encode())
    h.update(solver_fingerprint().encode())
    return h.hexdigest()


def load_steady(key: str, n_cells: int) -> tuple[np.ndarray, dict] | None:
    """(U, record) if a valid entry for `key` with n_cells cells exists, else None."""
    path = cache_dir() / f"{key}.npz"
    try:
        with np.load(path) as data:
            U = np.array(data["U"], dtype=np.float64)
            record = json.loads(str(data["record"]))
    except (OSError, KeyError, ValueError):
        return None
    if U.shape != (n_cells, 5) or not np.all(np.isfinite(U)):
        return None
    return U, record


def store_steady(key: str, U: np.ndarray, record: dict) -> Path:
    """Write atomically (temporary file, then rename): a parallel run never reads half a file."""
    folder = cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{key}.npz"
    tmp = folder / f".{key}.{os.getpid()}.npz"
    np.savez(tmp, U=U, record=np.array(json.dumps(record)))
    os.replace(tmp, path)
    return path
