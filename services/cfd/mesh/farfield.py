"""The far-field box: extents from the bodies' size and the Mach number.

Scenario keys, table `[cfd]`, all in metres, all optional:

| key                   | meaning                                              | default |
|-----------------------|------------------------------------------------------|---------|
| `farfield_upstream`   | inflow face ahead of the most upstream body point    | 0.1 L   |
| `farfield_downstream` | outflow face behind the most downstream body point   | 0.25 L  |
| `farfield_lateral`    | side faces beyond the bodies' bounding box in y, z   | see below |

L is the bodies' streamwise (x) extent at t = 0. The box is set by the t = 0 poses.
A mesh regenerated during a run (`generate_mesh(..., enclose=previous box)`) gets the
box that holds the previous mesh's box, with each face that has come nearer the
bodies (as they are now) than `REGROW_FRACTION` of its t = 0 clearance moved back out
to that full clearance (`grown_box`). The domain never shrinks, so the solution
transfer has an old value for every point it had before, and a booster drifting 8 m
downstream never comes near the outflow face; the hysteresis makes growth rare (every
~1 m of drift downstream, ~4 m sideways) instead of a sliver at every remesh. A mesh
made without `enclose` (t = 0, an aero-table pose) keeps the t = 0 box, and a body
that leaves it is refused.

Default lateral extent: the Mach cone from the most upstream point must leave
through the outflow face, not through a side face, so that no reflected shock
comes back onto the bodies. Its half-angle is mu = asin(1/M) (38.7 deg at M 1.6);
over the streamwise run L + downstream it spreads (L + downstream) tan(mu). The
default is that distance times `MACH_CONE_MARGIN` (the bow shock of a finite body is
somewhat steeper than the Mach cone near the nose), measured from the bounding box
(conservative: the nose lies inside the box). At M 1.6 on the standard case:
upstream 1.9 m, downstream 4.75 m, lateral 20.9 m. For M <= 1 the default is 2 L
on every side (a subsonic far field needs distance, not a cone).

The box is aligned with x; the free stream must be along +x (`flow.direction_world`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..settings import MeshSettings
from .bodies import PlacedBody
from .errors import MeshInputError
from .raw import SYMMETRY_AXES

MACH_CONE_MARGIN = 1.1
UPSTREAM_FRACTION = 0.1
DOWNSTREAM_FRACTION = 0.25
SUBSONIC_FRACTION = 2.0
REGROW_FRACTION = 0.8


@dataclass(frozen=True)
class FarField:
    lower: np.ndarray  # (3,) m, box corner, world
    upper: np.ndarray  # (3,) m
    upstream: float
    downstream: float
    lateral: float

    def contains(self, points_world: np.ndarray, slack: float) -> bool:
        return bool(np.all(points_world >= self.lower - slack)
                    and np.all(points_world <= self.upper + slack))

    def as_info(self) -> dict:
        return {"lower_m": self.lower.tolist(), "upper_m": self.upper.tolist(),
                "upstream_m": self.upstream, "downstream_m": self.downstream,
                "lateral_m": self.lateral}

    @classmethod
    def from_info(cls, info: dict) -> FarField:
        """The box as RawMesh.info["farfield"] records it."""
        return cls(np.asarray(info["lower_m"], float), np.asarray(info["upper_m"], float),
                   float(info["upstream_m"]), float(info["downstream_m"]), float(info["lateral_m"]))


def reference_bounds(bodies: list[PlacedBody], imported_bounds: dict) -> np.ndarray:
    """Axis-aligned (2, 3) bounds of all bodies at t = 0 (world)."""
    boxes = []
    for body in bodies:
        if body.revolution is not None:
            points = (body.revolution.surface_samples(64, 32) @ body.rotation_reference.T
                      + body.cm_reference_world)
            boxes.append(np.vstack([points.min(axis=0), points.max(axis=0)]))
        else:
            boxes.append(imported_bounds[body.name])
    boxes = np.array(boxes)
    return np.vstack([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])


def current_bounds(bodies: list[PlacedBody], imported_bounds: dict) -> np.ndarray:
    """Axis-aligned (2, 3) bounds of all bodies at their current poses (world); an
    imported body by the 8 corners of its t = 0 box carried along (a bound, not tight)."""
    points = []
    for body in bodies:
        if body.revolution is not None:
            points.append(body.to_world(body.revolution.surface_samples(64, 32)))
        else:
            box = imported_bounds[body.name]
            corners = np.array([[box[i, 0], box[j, 1], box[k, 2]]
                                for i in (0, 1) for j in (0, 1) for k in (0, 1)])
            points.append(body.to_world((corners - body.cm_reference_world) @ body.rotation_reference))
    points = np.vstack(points)
    return np.vstack([points.min(axis=0), points.max(axis=0)])


def grown_box(box: FarField, bounds_now: np.ndarray, enclose: FarField,
              symmetry: tuple[str, ...]) -> FarField:
    """`enclose` (the previous mesh's box, holding `box`, the t = 0 one), each face
    nearer `bounds_now` (the bodies' current bounds) than REGROW_FRACTION of box's
    clearance (upstream, downstream, lateral) moved out to the full clearance."""
    lateral = [box.lateral, box.lateral]
    wanted_lower = bounds_now[0] - np.array([box.upstream, *lateral])
    wanted_upper = bounds_now[1] + np.array([box.downstream, *lateral])
    lower, upper = np.minimum(box.lower, enclose.lower), np.maximum(box.upper, enclose.upper)
    short_lower = bounds_now[0] - lower < REGROW_FRACTION * (bounds_now[0] - wanted_lower)
    short_upper = upper - bounds_now[1] < REGROW_FRACTION * (wanted_upper - bounds_now[1])
    lower = np.where(short_lower, np.minimum(lower, wanted_lower), lower)
    upper = np.where(short_upper, np.maximum(upper, wanted_upper), upper)
    for axis in symmetry:
        lower[SYMMETRY_AXES[axis]] = 0.0
    return FarField(lower, upper, box.upstream, box.downstream, box.lateral)


def far_field_box(scenario: dict, bounds: np.ndarray, symmetry: tuple[str, ...]) -> FarField:
    """The box from the scenario's [cfd] keys, defaults from L and the Mach number."""
    flow = scenario.get("flow", {})
    direction = np.asarray(flow.get("direction_world", [1.0, 0.0, 0.0]), dtype=float)
    if np.linalg.norm(direction / np.linalg.norm(direction) - [1.0, 0.0, 0.0]) > 1e-9:
        raise MeshInputError(f"flow.direction_world = {direction.tolist()}: the far-field box "
                             "is aligned with x and needs the free stream along +x")
    keys = MeshSettings.from_scenario(scenario)
    length = float(bounds[1, 0] - bounds[0, 0])
    mach = float(flow.get("mach", 0.0))
    upstream = _or(keys.farfield_upstream, _default_upstream(length, mach))
    downstream = _or(keys.farfield_downstream, _default_downstream(length, mach))
    lateral = _or(keys.farfield_lateral, _default_lateral(length, downstream, mach))
    lower = bounds[0] - [upstream, lateral, lateral]
    upper = bounds[1] + [downstream, lateral, lateral]
    for axis in symmetry:
        lower[SYMMETRY_AXES[axis]] = 0.0
    return FarField(lower, upper, upstream, downstream, lateral)


def _default_upstream(length: float, mach: float) -> float:
    return (UPSTREAM_FRACTION if mach > 1.0 else SUBSONIC_FRACTION) * length


def _default_downstream(length: float, mach: float) -> float:
    return (DOWNSTREAM_FRACTION if mach > 1.0 else SUBSONIC_FRACTION) * length


def _default_lateral(length: float, downstream: float, mach: float) -> float:
    if mach <= 1.0:
        return SUBSONIC_FRACTION * length
    mach_angle = np.arcsin(1.0 / mach)
    return MACH_CONE_MARGIN * (length + downstream) * np.tan(mach_angle)


def _or(value: float | None, derived: float) -> float:
    """The key's value, or the one derived from the geometry and Mach number where none."""
    return derived if value is None else value
