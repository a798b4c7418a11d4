"""STL reading (ASCII or binary) into a shared-vertex triangle surface.

An STL repeats each vertex in every triangle that uses it; vertices closer than
`MERGE_TOLERANCE` (relative to the model size) are merged so that the surface's
edges can be shared, which OCC needs to close a solid.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import MeshInputError

MERGE_TOLERANCE = 1e-9  # fraction of the bounding-box diagonal
BINARY_HEADER, BINARY_RECORD = 80, 50  # bytes


def read_stl(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (V, 3) and triangles (T, 3) of a closed STL surface."""
    data = path.read_bytes()
    corners = _binary_corners(data)
    if corners is None:
        corners = _ascii_corners(data, path)
    vertices, triangles = _merge_vertices(corners)
    _check_closed(triangles, path)
    return vertices, triangles


def _binary_corners(data: bytes) -> np.ndarray | None:
    if len(data) < BINARY_HEADER + 4:
        return None
    count = int(np.frombuffer(data, dtype="<u4", count=1, offset=BINARY_HEADER)[0])
    if len(data) != BINARY_HEADER + 4 + count * BINARY_RECORD:
        return None
    record = np.dtype([("normal", "<f4", 3), ("corners", "<f4", (3, 3)), ("attribute", "<u2")])
    rows = np.frombuffer(data, dtype=record, count=count, offset=BINARY_HEADER + 4)
    return rows["corners"].astype(float)


def _ascii_corners(data: bytes, path: Path) -> np.ndarray:
    try:
        values = _vertex_values(data.decode("ascii", errors="replace").split())
    except ValueError:
        values = []
    if len(values) == 0 or len(values) % 9:
        raise MeshInputError(f"shape.file = {str(path)!r} is not a readable STL")
    return np.array(values).reshape(-1, 3, 3)


def _vertex_values(words: list[str]) -> list[float]:
    values = []
    for i, word in enumerate(words):
        if word == "vertex":
            values += [float(v) for v in words[i + 1:i + 4]]
    return values


def _merge_vertices(corners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    points = corners.reshape(-1, 3)
    scale = max(float(np.linalg.norm(np.ptp(points, axis=0))), 1e-300)
    keys = np.round(points / (scale * MERGE_TOLERANCE)).astype(np.int64)
    _, first, index = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    triangles = index.reshape(-1, 3)
    degenerate = (triangles[:, 0] == triangles[:, 1]) | (triangles[:, 1] == triangles[:, 2]) | \
        (triangles[:, 0] == triangles[:, 2])
    return points[first], triangles[~degenerate]


def _check_closed(triangles: np.ndarray, path: Path) -> None:
    """Every edge must be shared by exactly two triangles (a watertight surface)."""
    edges = np.sort(triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    if np.any(counts != 2):
        raise MeshInputError(f"shape.file = {str(path)!r}: the STL surface is not closed "
                             f"({np.count_nonzero(counts != 2)} edges not shared by two triangles)")
