"""A remesh transfer, the mesh motion and the dynamics give the same bits whatever BLAS does.

numpy's matrix products go to OpenBLAS, which picks its kernel for the CPU at run time
and splits the work among its threads; the transfer's totals and the point location's
inverses made that way differed in the last bits between OPENBLAS_NUM_THREADS = 1 and
the default, and between CPU kernels, and the remesh scatter carries such bits to
0.1-0.7 % of the answer at 1.1 s (docs/verification.md). Reference: the same transfer
in fresh interpreters under other BLAS settings (OPENBLAS_CORETYPE stands in for
another CPU), to the bit. On this 24k-cell box the old products differed in both, and
the no-air standard case's states differed from 6 ms on under the other kernel (the
dynamics' frames, springs and releases took numpy's products; interface/products.py).
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np

from jettison.interface.mcap_reader import read_messages
from jettison.scenario import builtin_scenario_path

SCRIPT = """
import sys
import numpy as np
from jettison.services.cfd.mesh.boxmesh import box_mesh
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.motion.rigid import RigidMotion
from jettison.services.cfd.remesh.transfer import transfer_solution
old = build_fv_mesh(box_mesh((16, 16, 16), (1.0, 1.0, 1.0), jitter=0.2, seed=1))
new = build_fv_mesh(box_mesh((17, 16, 15), (1.0, 1.0, 1.0), jitter=0.2, seed=2))
c = old.cell_centroid
U = np.stack([1 + 0.1 * np.sin(3 * c[:, 0]), c[:, 1], c[:, 2] ** 2, 0.3 + c[:, 0] * c[:, 1],
              2.5 + np.cos(c[:, 2])], axis=1)
U_new, _ = transfer_solution(old, U, new, gamma=None)
half = np.sqrt(0.5)
turn = RigidMotion.from_poses((np.zeros(3), np.array([1.0, 0, 0, 0])),
                              (np.array([0.1, 0.2, 0.0]), np.array([half, 0.1, 0.2, half])))
np.save(sys.argv[1], np.concatenate([U_new.ravel(), turn.displacement(old.nodes).ravel()]))
"""


def _run(tmp_path, name: str, **blas) -> np.ndarray:
    out = tmp_path / f"{name}.npy"
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OPENBLAS_", "OMP_"))}
    subprocess.run([sys.executable, "-c", SCRIPT, str(out)], env={**env, **blas}, check=True, timeout=300)
    return np.load(out)


def test_transfer_and_node_motion_do_not_depend_on_blas(tmp_path):
    default = _run(tmp_path, "default")
    np.testing.assert_array_equal(_run(tmp_path, "one_thread", OPENBLAS_NUM_THREADS="1"), default)
    np.testing.assert_array_equal(_run(tmp_path, "other_kernel", OPENBLAS_CORETYPE="Sandybridge"), default)


def _no_air_states(tmp_path, name: str, **blas) -> list:
    out = tmp_path / name
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OPENBLAS_", "OMP_"))}
    subprocess.run([sys.executable, "-m", "jettison", "run", str(builtin_scenario_path("standard")),
                    "--no-aero", "--in-process", "--out", str(out)],
                   env={**env, **blas}, check=True, timeout=300, capture_output=True)
    # Everything but the run's identity and clock, numbers as their bytes.
    return [(r.suffix, sorted((k, np.asarray(v).tobytes()) for k, v in r.message.items()
                              if k not in ("run_id", "sender", "sent_ns")))
            for r in read_messages(out / "run.mcap", ["state/*"])]


def test_the_dynamics_does_not_depend_on_blas(tmp_path):
    """The no-air standard case (1101 states of each body): every state message the same
    bytes under another BLAS kernel and one BLAS thread."""
    default = _no_air_states(tmp_path, "default")
    assert len(default) == 3 * 1101
    assert _no_air_states(tmp_path, "other_kernel", OPENBLAS_CORETYPE="Sandybridge") == default
    assert _no_air_states(tmp_path, "one_thread", OPENBLAS_NUM_THREADS="1") == default
