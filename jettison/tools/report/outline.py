"""A body's outline in the world x-y plane at a pose (the paper's Fig. 13 and 22).

For a body of revolution seen along world z, the silhouette at each axial station s
lies at ±r(s) along n = ẑ × a / |ẑ × a|, a being the axis in world:
    p(s) = p_cm + R (nose_body + s axis_body) ± r(s) n.
Exact for cylinders whose axis lies in the x-y plane; for a tilted cone the true
silhouette differs by second order in the tilt. A body seen end-on (axis along z)
is drawn as its largest circle.
"""

from __future__ import annotations

import numpy as np

from jettison.interface import frames
from jettison.interface.shapes import revolution_from_scenario

END_ON = 1e-6  # |ẑ × a| below this: the axis is along z
CIRCLE_POINTS = 64


def planform(shape: dict, cm_world0, position_world, orientation_wxyz) -> np.ndarray:
    """Closed outline (k, 2) in world (x, y), m, of a `revolution` shape table."""
    rev = revolution_from_scenario(shape, np.asarray(cm_world0, float))
    rotation = frames.quat_to_matrix(orientation_wxyz)
    axis = rotation @ rev.axis_body
    nose = np.asarray(position_world, float) + rotation @ rev.nose_body
    normal = np.cross([0.0, 0.0, 1.0], axis)
    if np.linalg.norm(normal) < END_ON:
        phi = np.linspace(0.0, 2.0 * np.pi, CIRCLE_POINTS)
        radius = float(np.max(rev.profile_r))
        return np.column_stack([nose[0] + radius * np.cos(phi), nose[1] + radius * np.sin(phi)])
    normal /= np.linalg.norm(normal)
    stations = nose + rev.profile_s[:, None] * axis
    upper = stations + rev.profile_r[:, None] * normal
    lower = stations - rev.profile_r[:, None] * normal
    ring = np.vstack([upper, lower[::-1], upper[:1]])
    return ring[:, :2]
