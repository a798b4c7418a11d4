"""A disk cache of converged steady flows, so that reruns of a scenario skip the t0 solve.

Key: SHA-256 of the mesh arrays (nodes, tets, boundary faces and patches: the cells'
order follows from them), of the [flow] and [cfd] tables as canonical JSON, and of the
source of every project module the discrete steady solution depends on, so that a
changed discretisation never reuses a flow converged by the old one. Those modules are
not listed by hand: they are the entry modules `SOLVER_ENTRIES` and everything of the
project (`jettison.*`) that they import, directly or not (source_closure.py reads the
import statements; nothing is run to find them), so that a module the solver comes to
import is covered the day it is imported.
Value: U (M, 5) conservative cell averages plus a small JSON record of how it was
converged. Stored as <key>.npz under $JETTISON_CACHE_DIR, else ~/.cache/jettison/steady.
A corrupt or mismatched file is ignored (and overwritten), never trusted.
"""

from __future__ import annotations

import hashlib
import json
import os
import zipfile
from pathlib import Path

import numpy as np

from ..mesh.raw import RawMesh
from .source_closure import import_closure

CFD_PACKAGE = __package__.rpartition(".")[0]  # jettison.services.cfd
# Where the t0 solve's pieces live, relative to the CFD package: the discrete operator
# R(U), the pseudo-time solver, the loads stop (where a solve stopped on its loads ends
# decides its U), the [cfd] settings with their defaults, the free stream of [flow] and
# the RawMesh -> FVMesh step. Their imports are followed from here.
SOLVER_ENTRIES = ("euler.residual", "time.steady", "time.lusgs", "time.settled", "gradients.stencil",
                  "settings", "euler.gas", "mesh.finite_volume")


def solver_sources() -> dict[str, Path]:
    """Module name -> source file of the SOLVER_ENTRIES and all they import of the project."""
    return import_closure([f"{CFD_PACKAGE}.{entry}" for entry in SOLVER_ENTRIES])


def solver_fingerprint(sources: dict[str, Path] | None = None) -> str:
    """SHA-256 of the modules' names and bytes, in name order (default: solver_sources())."""
    sources = solver_sources() if sources is None else sources
    h = hashlib.sha256()
    for name in sorted(sources):
        source = sources[name].read_bytes()
        h.update(f"{name}\0{len(source)}\0".encode())  # lengths: no two listings hash alike
        h.update(source)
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
    except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile):  # BadZipFile: cut or bit-flipped
        return None
    if U.shape != (n_cells, 5) or not np.all(np.isfinite(U)) or not isinstance(record, dict):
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
