"""The CSV of a run's time histories: one row per coupling step.

The header row names every column with its unit in brackets. Columns, in order:
  t [s], step
  per moving body B (not the reference body), relative to the reference body in
  its frame (see histories.py):
    B.dX B.dY B.dZ [m], B.dVx B.dVy B.dVz [m/s], B.dAx B.dAy B.dAz [m/s^2],
    B.p B.q B.r [rad/s] (body rates, body frame), B.yaw_rel [deg]
  per body L with loads: L.Fx_world L.Fy_world L.Fz_world [N],
    L.Mx_world L.My_world L.Mz_world [N m] (about its CM)
  per spring S: S.force [N], S.extension [m]
  per joint J: J.engaged [0/1], J.Rx_world J.Ry_world J.Rz_world [N],
    J.Mx_world J.My_world J.Mz_world [N m] (on bodies[0], about the joint point)
  per body pair P: P.clearance [m]
Values are written with Python's repr, so they read back to the recorded doubles
exactly; `nan` where a key has no message at that step.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from .histories import RunHistory

XYZ = ("x", "y", "z")


def _vector_columns(prefix: str, names: tuple[str, ...], unit: str, values: np.ndarray):
    return [(f"{prefix}.{n} [{unit}]", values[:, k]) for k, n in enumerate(names)]


def _body_columns(run: RunHistory) -> list[tuple[str, np.ndarray]]:
    cols = []
    for body, rel in sorted(run.relative.items()):
        cols += _vector_columns(body, ("dX", "dY", "dZ"), "m", rel.position)
        cols += _vector_columns(body, ("dVx", "dVy", "dVz"), "m/s", rel.velocity)
        cols += _vector_columns(body, ("dAx", "dAy", "dAz"), "m/s^2", rel.acceleration)
        cols += _vector_columns(body, ("p", "q", "r"), "rad/s",
                                run.bodies[body].angular_velocity_body)
        cols.append((f"{body}.yaw_rel [deg]", rel.yaw_deg))
    return cols


def _load_columns(run: RunHistory) -> list[tuple[str, np.ndarray]]:
    cols = []
    for body, loads in sorted(run.loads.items()):
        cols += _vector_columns(body, tuple(f"F{a}_world" for a in XYZ), "N", loads["force_world"])
        cols += _vector_columns(body, tuple(f"M{a}_world" for a in XYZ), "N m",
                                loads["moment_world"])
    return cols


def _mechanism_columns(run: RunHistory) -> list[tuple[str, np.ndarray]]:
    cols = []
    for name, s in sorted(run.springs.items()):
        cols += [(f"{name}.force [N]", s["force"]), (f"{name}.extension [m]", s["extension"])]
    for name, j in sorted(run.joints.items()):
        cols.append((f"{name}.engaged [0/1]", j["engaged"]))
        cols += _vector_columns(name, tuple(f"R{a}_world" for a in XYZ), "N",
                                j["reaction_force_world"])
        cols += _vector_columns(name, tuple(f"M{a}_world" for a in XYZ), "N m",
                                j["reaction_moment_world"])
    for pair, distance in sorted(run.clearance.items()):
        cols.append((f"{pair}.clearance [m]", distance))
    return cols


def columns(run: RunHistory) -> list[tuple[str, np.ndarray]]:
    """(header, values (n,)) of every column, in the order of the module docstring."""
    return ([("t [s]", run.t), ("step", run.steps)] + _body_columns(run) + _load_columns(run)
            + _mechanism_columns(run))


def _cell(value) -> str:
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return repr(float(value))


def write_csv(run: RunHistory, path: str | Path) -> Path:
    path = Path(path)
    cols = columns(run)
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow([name for name, _v in cols])
        for i in range(len(run.t)):
            writer.writerow([_cell(values[i]) for _name, values in cols])
    return path
