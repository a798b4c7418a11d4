"""The shipped aero tables are the CFD's of today: their t = 0 node solved again matches.

The table that config/standard-aerotable.toml read went stale once, unnoticed for
weeks: built by the CFD of an older commit, its t = 0 yaw moment was 2.3 times the
coupled run's after the mesh and base-flow changes. So the node at the start pose
(dx = dy = yaw = 0, feasible) is solved again here on the table's mesh preset with its
recipe's settings (build.solve_point, as the builder does) and compared with the
file's: the steady solve stops once its loads change by less than [cfd]
loads_tolerance (1e-3) over its window, so today's CFD gives the file's loads to
within that. A change to the CFD that moves them further fails here, and the table
must be rebuilt (python benchmarks/aero_table.py --preset PRESET). Measured on the
draft table: 0.0 (bit for bit); the stale table it replaced 0.13 (right booster) and
0.037 (left). Every config/tables/standard-<preset>.npz is checked (a coarse one's
solve takes about 2 min on one core).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jettison.scenario import load_scenario
from jettison.services.aero_table.build import solve_point
from jettison.services.aero_table.table import AeroTable
from jettison.services.cfd.time.settled import loads_change

CONFIG = Path(__file__).parents[1] / "config"
pytestmark = pytest.mark.slow


SHIPPED = sorted(p.stem.removeprefix("standard-") for p in (CONFIG / "tables").glob("standard-*.npz"))


@pytest.mark.parametrize("preset", SHIPPED)
def test_the_shipped_tables_start_pose_is_todays_steady_solution(preset):
    table = AeroTable.load(CONFIG / "tables" / f"standard-{preset}.npz")
    recipe = load_scenario(CONFIG / "tables" / f"standard-{preset}.toml")
    assert table.provenance["mesh_preset"] == preset
    start = {axis: 0.0 for axis in table.axes}
    assert table.feasible[tuple(int(np.argmin(abs(v))) for v in table.axes.values())]
    solved = solve_point((recipe, start, table.provenance["mesh_preset"]))["loads"]
    tolerance = recipe["cfd"]["loads_tolerance"]
    lengths = np.array([10.5])  # the booster's length, m (config/standard.toml: 1.5 + 9)
    for body in table.bodies:
        stored = np.concatenate(table.loads(body, start)[:2])[None, :]
        fresh = np.concatenate(solved[body])[None, :]
        assert loads_change([stored, fresh], lengths) <= tolerance, body
