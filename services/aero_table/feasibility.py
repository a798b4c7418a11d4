"""Which grid poses can exist: the posed boosters must stay clear of the other bodies.

A tensor grid over (dx, dy, yaw) holds poses that no motion reaches: a booster yawed
nose-out (table yaw < 0) swings its tail 5 m aft of the CM toward the core by about
5 sin|yaw| m, so at small dy it overlaps the core; the mesher refuses those, and a
pose with a channel much thinner than a mesh cell has no trustworthy flow either.

A pose is feasible when every tabulated body's clearance to every other body of
revolution (interface.clearance: min of the other's exact signed distance over this
body's surface, taken both ways) is at least `min_clearance_m`. Infeasible nodes get
loads by a fixed fill rule (`fill_infeasible`) so that the table stays a smooth
multilinear interpolant, and the table file keeps the mask so that the provider can
say when an interpolated load leaned on a filled node.
"""

from __future__ import annotations

import numpy as np

from jettison.interface.clearance import ClearancePair
from jettison.interface.frames import quat_to_matrix
from jettison.interface.shapes import RevolutionShape, revolution_from_scenario

# The clearance below which a pose counts as infeasible: a quarter of the coarse
# preset's gap cell (h_gap = 0.04 m, services/cfd/mesh/generate.py PRESETS), 1 cm.
# A channel thinner than that is resolved by under a quarter of a cell on every
# preset but `fine`; the t = 0 gap (5 cm) and the closest approach of the no-air
# standard run (3.6 cm at 0.19 s) stay well above it.
MIN_CLEARANCE_M = 0.25 * 0.04



class PoseClearance:
    """Smallest surface clearance (m) between the tabulated bodies and all other bodies
    of revolution, with the tabulated ones placed by `poses` and the others at t = 0."""

    def __init__(self, scenario: dict):
        self.shapes: dict[str, RevolutionShape] = {
            name: revolution_from_scenario(body["shape"], body["cm_world"])
            for name, body in scenario["bodies"].items() if body["shape"]["kind"] == "revolution"}
        self.rest = {name: (np.asarray(body["cm_world"], float), np.eye(3))
                     for name, body in scenario["bodies"].items()}
        names = list(self.shapes)
        self.pairs = {(a, b): (ClearancePair(self.shapes[a], self.shapes[b]),
                               ClearancePair(self.shapes[b], self.shapes[a]))
                      for i, a in enumerate(names) for b in names[i + 1:]}

    def __call__(self, poses: dict[str, tuple[np.ndarray, np.ndarray]]) -> float:
        """poses: body -> (CM position, quaternion (w, x, y, z)), world; others at rest."""
        placed = dict(self.rest)
        placed |= {n: (np.asarray(p, float), quat_to_matrix(np.asarray(q, float)))
                   for n, (p, q) in poses.items()}
        distances = [min(ab(placed[a], placed[b]), ba(placed[b], placed[a]))
                     for (a, b), (ab, ba) in self.pairs.items() if a in poses or b in poses]
        return float(min(distances))


def fill_infeasible(values: np.ndarray, feasible: np.ndarray, dy_axis: int = 1) -> np.ndarray:
    """Loads at infeasible nodes, copied from a feasible node; feasible ones unchanged.

    Rule: an infeasible node takes the value of the first feasible node at larger dy
    in its own (dx, yaw) column (the same pose moved outward until it is clear). A
    column with no feasible node at larger dy takes the feasible node nearest in grid
    index distance (ties: the first in C order). values: (*shape, k); feasible: shape.
    """
    if not feasible.any():
        raise ValueError("aero table: no feasible grid node to fill the others from")
    filled = values.copy()
    good = np.argwhere(feasible)
    for idx in map(tuple, np.argwhere(~feasible)):
        filled[idx] = values[_source_node(idx, feasible, good, dy_axis)]
    return filled


def _source_node(idx: tuple, feasible: np.ndarray, good: np.ndarray, dy_axis: int) -> tuple:
    for j in range(idx[dy_axis] + 1, feasible.shape[dy_axis]):
        outward = idx[:dy_axis] + (j,) + idx[dy_axis + 1:]
        if feasible[outward]:
            return outward
    distance = np.sum((good - np.array(idx)) ** 2, axis=1)
    return tuple(good[int(np.argmin(distance))])
