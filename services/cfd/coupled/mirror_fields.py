"""The fields a quarter domain publishes, completed by their mirror image about y = 0.

A domain reduced by the plane y = 0 (`[cfd] symmetry` with "y") meshes and solves the
half y >= 0 only; its walls are the core's half and the right booster. Its surface
pressure, its slice z = 0 and its volume snapshots are published with their mirror image
added (x, y, z) -> (x, -y, z), so that a viewer shows what the half domain z >= 0 would
show: the left booster (named by the mesh's images), the whole core section. The image
is exact in floating point, and the flow's image is the flow (the run is its own mirror
image: jettison/scenario/mirror.py checks that before it starts). The plane z = 0 is not
completed: the half domain's fields never were, and loads of whole bodies do not come
from these fields (euler/loads.py integrates the faces themselves).

Each completed triangle and tetrahedron gets two nodes swapped (a reflection turns
orientation inside out), so that wall triangles keep their normals out of the fluid and
tetrahedra their positive volume. Nodes on the plane are put on it exactly and appear
twice; for drawing that is harmless, and it keeps the image a plain concatenation.
"""

from __future__ import annotations

import numpy as np

from ..mesh.mirror import PLANE_TOLERANCE

Y_MIRROR = np.array([1.0, -1.0, 1.0])


def _on_the_plane(points: np.ndarray) -> np.ndarray:
    """points with those within PLANE_TOLERANCE of y = 0 put on it, as the half domain's
    mirrored mesh has them (gmsh leaves them at |y| ~ 1e-16)."""
    out = points.copy()
    out[np.abs(out[:, 1]) <= PLANE_TOLERANCE, 1] = 0.0
    return out


def mirror_surface(surface: dict[str, np.ndarray], image_of: dict[str, str] | None = None) -> dict:
    """A surface of flow._faces (and, with image_of, its body_index/body_names) with its
    mirror image about y = 0 appended; a body's image is image_of's name for it
    (mesh/mirror.py y_partners), else itself (a body cut by the plane)."""
    points, triangles = _on_the_plane(surface["points_m"]), surface["triangles"]
    out = dict(surface)
    out["points_m"] = np.ascontiguousarray(np.vstack([points, points * Y_MIRROR]))
    out["triangles"] = np.vstack([triangles, triangles[:, [1, 0, 2]] + len(points)]).astype(np.int32)
    for key in ("pressure_pa", "triangle_pressure_pa"):
        out[key] = np.concatenate([surface[key], surface[key]])
    if "body_index" in surface:
        names = list(surface["body_names"])
        images = [(image_of or {}).get(name, name) for name in names]
        every = sorted(set(names) | set(images))
        index_of_image = np.array([every.index(image) for image in images], np.int32)
        index_of_self = np.array([every.index(name) for name in names], np.int32)
        out["body_index"] = np.concatenate([index_of_self[surface["body_index"]],
                                            index_of_image[surface["body_index"]]]).astype(np.int32)
        out["body_names"] = np.array(every)
    return out


def mirror_volume(nodes: np.ndarray, tets: np.ndarray, U: np.ndarray):
    """(nodes, tets, U) with the mirror image about y = 0 of every cell appended: the
    image cell's conservative state has its y momentum reversed."""
    image_U = U * np.array([1.0, 1.0, -1.0, 1.0, 1.0])
    nodes = _on_the_plane(nodes)
    return (np.vstack([nodes, nodes * Y_MIRROR]), np.vstack([tets, tets[:, [1, 0, 2, 3]] + len(nodes)]),
            np.vstack([U, image_U]))
