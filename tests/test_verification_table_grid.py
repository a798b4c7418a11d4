"""Cutting a table to a sub-grid, and the sub-grid's interpolation error along a path.

Multilinear interpolation reproduces a function linear along each axis exactly, and
interpolates x^2 between nodes h apart with an error of (x - a)(b - x) at x in [a, b]
(h^2 / 4 at the middle): the expectations below come from those two facts alone.
"""

from __future__ import annotations

import numpy as np
import pytest

from jettison.services.aero_table.table import AeroTable
from jettison.verification.table_grid import compare_grids, cut

AXES = {"dx_m": np.array([0.0, 1.0, 2.0]), "dy_m": np.array([0.0, 1.0]), "yaw_deg": np.array([-2.0, 0.0])}


def exact_loads(dx: float, dy: float, yaw: float) -> tuple[list[float], list[float]]:
    """F_x linear in every axis, F_y = dx^2, M_z linear."""
    return [100.0 + 3.0 * dx - 2.0 * dy + yaw, dx**2, 50.0 * yaw - 7.0 * dy], [0.0, 0.0, 10.0 * dx + yaw]


def table_with_path(points: list[tuple[float, float, float]]) -> AeroTable:
    shape = tuple(len(v) for v in AXES.values())
    force, moment = np.zeros((*shape, 3)), np.zeros((*shape, 3))
    for idx in np.ndindex(*shape):
        f, m = exact_loads(*(float(v[i]) for v, i in zip(AXES.values(), idx, strict=True)))
        force[idx], moment[idx] = f, m
    samples = []
    for dx, dy, yaw in points:
        f, m = exact_loads(dx, dy, yaw)
        samples.append({"point": {"dx_m": dx, "dy_m": dy, "yaw_deg": yaw},
                        "steady_force_core": f, "steady_moment_core": m})
    provenance = {"grid": {k: v.tolist() for k, v in AXES.items()},
                  "rate_damping": {"body": "right", "samples_detail": samples}}
    return AeroTable(dict(AXES), {"right": force}, {"right": moment}, {"right": 1.0}, provenance)


def test_a_cut_keeps_the_values_at_its_nodes():
    table = table_with_path([(0.5, 0.5, -1.0)])
    sub = cut(table, {"dx_m": np.array([0.0, 2.0])})
    assert sub.axes["dx_m"].tolist() == [0.0, 2.0] and sub.axes["dy_m"].tolist() == [0.0, 1.0]
    for point in ({"dx_m": 2.0, "dy_m": 1.0, "yaw_deg": -2.0}, {"dx_m": 0.0, "dy_m": 0.0, "yaw_deg": 0.0}):
        np.testing.assert_array_equal(sub.loads("right", point)[0], table.loads("right", point)[0])


def test_a_cut_names_a_value_that_is_not_a_node():
    with pytest.raises(ValueError, match=r"dx_m: \[1\.5\] are not nodes"):
        cut(table_with_path([]), {"dx_m": np.array([0.0, 1.5])})


def test_sub_grid_error_of_a_quadratic_is_the_interpolation_formula():
    """At dx = 0.5 and 1.5 the full grid (h = 1) misses dx^2 by 0.25 and the cut one
    (nodes 0 and 2) by 0.75; the linear loads are exact on both."""
    result = compare_grids(table_with_path([(0.5, 0.3, -0.5), (1.5, 0.8, -1.5)]), ["dx=0;2"])
    full, sub = result["grids"]["full"], result["grids"]["dx=0;2"]
    assert result["samples"] == 2 and sub["nodes"] == 8 and full["nodes"] == 12
    assert full["rms_fy_n"] == pytest.approx(0.25, abs=1e-12)
    assert sub["rms_fy_n"] == pytest.approx(0.75, abs=1e-12)
    for row in (full, sub):
        assert row["rms_fx_n"] < 1e-9 and row["rms_mz_n_m"] < 1e-9
