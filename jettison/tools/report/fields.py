"""Reading jettison.Field messages (field/<source>/<name>) for the pressure figures.

A Field carries `arrays` (name -> numpy array, units in the names). The report
looks for
  - the pressure: the array whose name contains "pressure" (e.g. `pressure_pa`),
    shape (n,), Pa;
  - the points: an array whose name contains "point", "xyz", "coord", "node" or
    "centroid" (e.g. `points_world_m`), shape (n, 3) or (n, 2), m, world frame;
  - optionally triangles: an integer array whose name contains "tri", shape (m, 3),
    indices into the points, to draw a surface rather than dots.
`kind` is `surface_pressure` (points on the bodies) or `slice` (points in a plane);
both are drawn in the world x-y plane, in the pressure coefficient
    Cp = (p - p_inf) / (0.5 rho_inf |V_inf|^2)
where the run's scenario has a [flow] table (its free stream: services/cfd/euler/gas.py
free_stream_from_flow), else in Pa.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

POINT_WORDS = ("point", "xyz", "coord", "node", "centroid")


class FieldDataError(ValueError):
    """A Field message whose arrays the report cannot read; the message says why."""


@dataclass(frozen=True)
class PressureField:
    source: str
    name: str
    kind: str
    t: float
    xy: np.ndarray  # (n, 2) m, world x and y
    pressure: np.ndarray  # (n,) Pa
    triangles: np.ndarray | None  # (m, 3) indices into xy
    z: np.ndarray | None = None  # (n,) m, world z of 3D points (the drawing order)


def find_array(arrays: dict, words: tuple[str, ...]) -> str | None:
    """The first array name (sorted) that contains one of `words`, or None."""
    return next((k for k in sorted(arrays) if any(w in k.lower() for w in words)), None)


def pressure_field(message: dict) -> PressureField:
    arrays = {k: np.asarray(v) for k, v in message["arrays"].items()}
    where = f"field {message['source']}/{message['name']}"
    p_key, x_key = find_array(arrays, ("pressure",)), find_array(arrays, POINT_WORDS)
    if p_key is None or x_key is None:
        raise FieldDataError(f"{where}: needs a '*pressure*' and a '*points*' array, "
                             f"has {sorted(arrays)}")
    pressure, points = arrays[p_key].reshape(-1), arrays[x_key]
    if points.ndim != 2 or points.shape[1] not in (2, 3) or len(points) != len(pressure):
        raise FieldDataError(f"{where}: {x_key} has shape {points.shape}, expected "
                             f"({len(pressure)}, 3) or ({len(pressure)}, 2) like {p_key}")
    tri_key = find_array({k: v for k, v in arrays.items() if v.dtype.kind in "iu"}, ("tri",))
    triangles = arrays[tri_key] if tri_key else None
    if triangles is not None and (triangles.ndim != 2 or triangles.shape[1] != 3):
        raise FieldDataError(f"{where}: {tri_key} has shape {triangles.shape}, expected (m, 3)")
    return PressureField(message["source"], message["name"], message["kind"], float(message["t"]),
                         points[:, :2].astype(float), pressure.astype(float), triangles,
                         points[:, 2].astype(float) if points.shape[1] == 3 else None)


@dataclass(frozen=True)
class Dynamic:
    """The free stream's static and dynamic pressure, Pa."""

    p_inf: float
    q_inf: float

    def cp(self, pressure: np.ndarray) -> np.ndarray:
        return (np.asarray(pressure, float) - self.p_inf) / self.q_inf


def free_stream_pressures(scenario: dict) -> Dynamic | None:
    """p_inf and q_inf = rho_inf |V_inf|^2 / 2 of the scenario's [flow]; None without a
    [flow] table or with the air at rest (no Cp then: the figures stay in Pa)."""
    flow = scenario.get("flow")
    if not flow:
        return None
    from jettison.services.cfd.euler.gas import free_stream_from_flow

    free = free_stream_from_flow(flow)
    q_inf = 0.5 * free.density * float(np.dot(free.velocity_world, free.velocity_world))
    return Dynamic(free.pressure, q_inf) if q_inf > 0.0 else None


def latest_fields(messages: list[dict]) -> list[dict]:
    """The last message of each field/<source>/<name>, in first-seen order."""
    latest: dict[tuple[str, str], dict] = {}
    for m in messages:
        latest[(m["source"], m["name"])] = m
    return list(latest.values())
