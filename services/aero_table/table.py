"""An aerodynamic table: each body's force and moment over its pose relative to the core.

Axes (in this order, any subset of the optional ones):
  dx_m     CM displacement from its t = 0 position along the core's x, m
  dy_m     CM displacement along the core's y, m, mirrored (times -1) for a body that
           starts at y < 0, so that mirror-image boosters share one convention
  yaw_deg  yaw relative to the core, degrees, mirrored likewise
Loads are stored per body as that body's own force (N) and moment about its CM (N m)
in the core frame, computed by the CFD at every grid point, both boosters placed as
mirror images. Interpolation is multilinear; a pose outside the grid is clamped to
its edge and reported (never silently extrapolated).

`feasible` marks the grid nodes whose pose can exist (feasibility.py: every body
clear of the others by a margin); the loads at the other nodes are filled by the
builder's rule, and `infeasible_support` tells when an interpolated value leans on
such a node. A table without a mask (older files) counts every node as feasible.

What a table of steady solutions misses is the bodies' motion: a booster yawing at r
feels a moment against its rotation that no steady pose has (measured along the
coupled standard case: the quasi-steady yaw-moment impulse 11 % too large). So a
table may carry `rate_damping` D (3 x 3, N m s/rad, core axes, for a body at y > 0):
the moment about the CM adds D ω, ω the body's angular velocity relative to the
core in core axes; a mirrored body (y < 0) takes S D S, S = diag(1, -1, 1), since
moment and angular velocity are both axial vectors. D is identified from a coupled
run (damping.py); a table without one (older files) adds nothing.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .multilinear import cell_of, interpolate, weighted_corners

AXES = ("dx_m", "dy_m", "yaw_deg")
MIRROR_Y = np.diag([1.0, -1.0, 1.0])


@dataclass
class AeroTable:
    axes: dict[str, np.ndarray]  # name -> increasing grid values
    force: dict[str, np.ndarray]  # body -> (*shape, 3) N, core frame
    moment: dict[str, np.ndarray]  # body -> (*shape, 3) N m about the CM, core frame
    mirror: dict[str, float]  # body -> +1 or -1 (a body starting at y < 0)
    provenance: dict
    feasible: np.ndarray | None = None  # bool over the grid; None: all feasible
    rate_damping: np.ndarray | None = None  # (3, 3) N m s/rad, see the module docstring

    def __post_init__(self):
        grid = tuple(self.axes.values())
        for name, values in self.axes.items():
            if values.ndim != 1 or len(values) < 2 or np.any(np.diff(values) <= 0):
                raise ValueError(f"table axis {name}: needs >= 2 increasing values, got {values}")
        shape = tuple(len(v) for v in grid)
        self._data = {}  # body -> (*shape, 6): force then moment
        for body in self.force:
            data = np.concatenate([self.force[body], self.moment[body]], axis=-1)
            if data.shape != (*shape, 6):
                raise ValueError(f"table body {body}: loads of shape {data.shape}, grid {shape}")
            self._data[body] = data
        self._grid = [v.tolist() for v in grid]  # Python floats: a lookup per step stays cheap
        if self.feasible is None:
            self.feasible = np.ones(shape, bool)
        self.feasible = np.asarray(self.feasible, bool)
        given = np.zeros((3, 3)) if self.rate_damping is None else self.rate_damping
        self.rate_damping = np.asarray(given, float)
        if self.rate_damping.shape != (3, 3):
            raise ValueError(f"table rate_damping of shape {self.rate_damping.shape}, expected (3, 3)")
        if self.feasible.shape != shape:
            raise ValueError(f"table feasible mask of shape {self.feasible.shape}, grid {shape}")

    @property
    def bodies(self) -> list[str]:
        return list(self.force)

    def clamp(self, point: dict[str, float]) -> tuple[list[float], bool]:
        """The grid coordinates of a pose, clamped to the grid; True when it was outside."""
        x = [float(point[name]) for name in self.axes]
        clamped = [min(max(v, grid[0]), grid[-1]) for v, grid in zip(x, self._grid, strict=True)]
        return clamped, clamped != x

    def lookup(self, body: str, point: dict[str, float]) -> tuple[np.ndarray, np.ndarray, bool, np.ndarray]:
        """(force, moment, outside, infeasible_support) of `body` at a pose: loads() and
        infeasible_support() from one search of the grid."""
        x, outside = self.clamp(point)
        lower, weight = cell_of(x, self._grid)
        value = interpolate(self._data[body], lower, weight)
        return value[:3], value[3:], outside, self._infeasible(lower, weight)

    def damping_moment(self, body: str, omega_rel_core: np.ndarray) -> np.ndarray:
        """The moment (N m, core axes) that the body's rotation relative to the core adds."""
        damping = self.rate_damping
        if self.mirror[body] < 0.0:
            damping = MIRROR_Y @ damping @ MIRROR_Y
        return damping @ np.asarray(omega_rel_core, float)

    def loads(self, body: str, point: dict[str, float]) -> tuple[np.ndarray, np.ndarray, bool]:
        """(force, moment, outside) of `body` at a pose given by axis values."""
        return self.lookup(body, point)[:3]

    def infeasible_support(self, point: dict[str, float]) -> np.ndarray:
        """Grid indices (n, ndim) of the infeasible nodes that carry weight in the
        multilinear interpolation at `point` (clamped): the corners of its cell, less
        those with zero weight (a point on a face or node uses only those nodes)."""
        x, _ = self.clamp(point)
        return self._infeasible(*cell_of(x, self._grid))

    def _infeasible(self, lower: list[int], weight: list[float]) -> np.ndarray:
        if self.feasible[tuple(slice(i, i + 2) for i in lower)].all():
            return np.zeros((0, len(lower)), np.int64)  # the common case, without listing corners
        infeasible = [c for c in weighted_corners(lower, weight) if not self.feasible[c]]
        return np.array(infeasible, np.int64).reshape(-1, len(lower))

    def save(self, path: str | Path) -> None:
        arrays = {f"axis:{k}": v for k, v in self.axes.items()}
        arrays |= {f"force:{b}": v for b, v in self.force.items()}
        arrays |= {f"moment:{b}": v for b, v in self.moment.items()}
        arrays["feasible"] = self.feasible
        arrays["rate_damping"] = self.rate_damping
        meta = {"provenance": self.provenance, "mirror": self.mirror, "axes": list(self.axes)}
        np.savez_compressed(path, meta=np.array(json.dumps(meta)), **arrays)

    @classmethod
    def load(cls, path: str | Path) -> AeroTable:
        with np.load(path, allow_pickle=False) as f:
            meta = json.loads(str(f["meta"]))
            axes = {k: f[f"axis:{k}"] for k in meta["axes"]}
            bodies = [k.split(":", 1)[1] for k in f.files if k.startswith("force:")]
            feasible = f["feasible"] if "feasible" in f.files else None
            damping = f["rate_damping"] if "rate_damping" in f.files else None
            return cls(axes, {b: f[f"force:{b}"] for b in bodies},
                       {b: f[f"moment:{b}"] for b in bodies}, meta["mirror"], meta["provenance"],
                       feasible, damping)


def pose_coordinates(rel_position: np.ndarray, yaw_deg: float, initial_position: np.ndarray,
                     mirror: float) -> dict[str, float]:
    """Table coordinates of a body from its position relative to the core (core frame)."""
    d = rel_position - initial_position
    return {"dx_m": float(d[0]), "dy_m": float(mirror * d[1]), "yaw_deg": float(mirror * yaw_deg)}
