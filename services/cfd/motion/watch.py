"""Quality watch: decide, one step ahead, when a deforming mesh must be regenerated.

After each deformation to x^{n+1} the watch measures the mesh (signed volumes and
mean-ratio quality, mesh/quality.py kernels) and the mesh predicted for t^{n+2} by
extrapolating the node motion linearly,
    x^{n+2} ~ x^{n+1} + k (x^{n+1} - x^n)     (k = lookahead_steps, default 1),
which is accurate to O(dt^2 a) while the bodies' accelerations are bounded. A mesh is
bad when any tet has volume <= 0 or its minimum quality is below
    q_limit = max(min_quality, min_quality_ratio * q_min(initial mesh)).
Decisions:
  KEEP            x^{n+1} and the prediction are good;
  REMESH_AFTER    x^{n+1} is good but the prediction is bad: finish this step, then
                  regenerate at the poses of t^{n+1}, so no step uses a bad mesh;
  REMESH_BEFORE   x^{n+1} itself is bad (the motion changed faster than predicted):
                  do not take the step on this mesh; regenerate at the poses of t^n,
                  transfer U^n, then deform the new mesh to t^{n+1}.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from ..errors import CfdInputError
from ..mesh.quality import tet_health


class Decision(enum.Enum):
    KEEP = "keep"
    REMESH_AFTER = "remesh_after_step"
    REMESH_BEFORE = "remesh_before_step"


@dataclass(frozen=True)
class WatchSettings:
    min_quality_ratio: float = 0.1  # of the initial mesh's minimum mean-ratio quality
    min_quality: float = 0.0  # absolute floor of the mean-ratio quality
    lookahead_steps: float = 1.0  # k in the extrapolation

    def __post_init__(self):
        if not 0.0 <= self.min_quality_ratio < 1.0:
            raise CfdInputError(f"min_quality_ratio must be in [0, 1), got {self.min_quality_ratio!r}")
        if not 0.0 <= self.min_quality < 1.0:
            raise CfdInputError(f"min_quality must be in [0, 1), got {self.min_quality!r}")
        if not self.lookahead_steps >= 0.0:
            raise CfdInputError(f"lookahead_steps must be >= 0, got {self.lookahead_steps!r}")


@dataclass(frozen=True)
class MeshHealth:
    min_quality: float
    min_volume_m3: float
    inverted: int  # tets with volume <= 0

    def good(self, limit: float) -> bool:
        return self.inverted == 0 and self.min_quality >= limit


@dataclass(frozen=True)
class WatchReport:
    decision: Decision
    now: MeshHealth
    predicted: MeshHealth
    quality_limit: float


def mesh_health(nodes: np.ndarray, tets: np.ndarray) -> MeshHealth:
    quality_min, volume_min, inverted = tet_health(nodes, tets)
    # An inverted tet has quality 0 for this purpose (the kernel uses |V|).
    return MeshHealth(0.0 if inverted else float(quality_min), float(volume_min), int(inverted))


class QualityWatch:
    """Remembers the initial mesh quality and the previous node positions of one mesh."""

    def __init__(self, nodes: np.ndarray, tets: np.ndarray, settings: WatchSettings | None = None):
        self.settings = settings or WatchSettings()
        self.tets = np.ascontiguousarray(tets, dtype=np.int64)
        self.initial = mesh_health(np.ascontiguousarray(nodes, dtype=np.float64), self.tets)
        if self.initial.inverted:
            raise CfdInputError(f"the initial mesh has {self.initial.inverted} inverted tets")
        self.quality_limit = max(self.settings.min_quality,
                                 self.settings.min_quality_ratio * self.initial.min_quality)
        self.previous = np.array(nodes, dtype=np.float64)

    def check(self, nodes_new: np.ndarray) -> WatchReport:
        """Assess x^{n+1} and the predicted x^{n+2}; x^{n+1} becomes the previous positions."""
        nodes_new = np.ascontiguousarray(nodes_new, dtype=np.float64)
        now = mesh_health(nodes_new, self.tets)
        predicted_nodes = nodes_new + self.settings.lookahead_steps * (nodes_new - self.previous)
        predicted = mesh_health(predicted_nodes, self.tets)
        if not now.good(self.quality_limit):
            decision = Decision.REMESH_BEFORE
        elif not predicted.good(self.quality_limit):
            decision = Decision.REMESH_AFTER
        else:
            decision = Decision.KEEP
        if decision is not Decision.REMESH_BEFORE:
            self.previous = nodes_new
        return WatchReport(decision, now, predicted, self.quality_limit)
