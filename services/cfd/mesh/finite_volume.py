"""RawMesh -> FVMesh: the cell-centred finite-volume view of a tetrahedral mesh.

Cells are the tetrahedra. Each triangle shared by two tets is an interior face, owned
by one (`face_owner`) with the other as `face_neighbour`; its unit normal points from
owner to neighbour. Each triangle seen by one tet only is a boundary face (normal out
of the fluid) and must be one of RawMesh.boundary_faces, which gives its patch.
Interior faces come first (0 .. n_interior-1), then the boundary faces.

Per cell the four faces are listed in `cell_faces` with `cell_face_sign` = +1 where the
cell owns the face (its outward normal is +n) and -1 otherwise; `cell_neighbours` holds
the cell across each face or -1 at the boundary. The solver's cell loops gather over
these four slots, so no loop scatters to two cells (race-free under prange).
All of this is vectorised numpy: a sort of face keys (mesh/topology.py), no Python loops over cells.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import CfdInputError
from .cell_order import sweep_order
from .raw import PATCH_KINDS, MirrorImage, Patch, RawMesh
from .topology import OUTWARD_FACES, face_keys

# Boundary kinds in the face-kind array (interior faces are -1).
WALL, FARFIELD, SYMMETRY = 0, 1, 2
KIND_CODES = {"wall": WALL, "farfield": FARFIELD, "symmetry": SYMMETRY}


@dataclass
class FVMesh:
    nodes: np.ndarray  # (N, 3) m, world
    tets: np.ndarray  # (M, 4)
    cell_volume: np.ndarray  # (M,) m³
    cell_centroid: np.ndarray  # (M, 3) m, world
    face_owner: np.ndarray  # (F,) int64
    face_neighbour: np.ndarray  # (F,) int64, -1 at the boundary
    face_normal: np.ndarray  # (F, 3) unit, owner -> neighbour (out of the fluid at the boundary)
    face_area: np.ndarray  # (F,) m²
    face_centroid: np.ndarray  # (F, 3) m, world
    face_kind: np.ndarray  # (F,) int64: -1 interior, WALL, FARFIELD, SYMMETRY
    face_patch: np.ndarray  # (F,) int64: index into patches, -1 interior
    n_interior: int
    cell_faces: np.ndarray  # (M, 4) int64
    cell_face_sign: np.ndarray  # (M, 4) float64, +1 owner, -1 neighbour
    cell_neighbours: np.ndarray  # (M, 4) int64, -1 across a boundary face
    patches: list[Patch]
    symmetry_planes: tuple[str, ...]
    raw_tet: np.ndarray  # (M,) int64, the RawMesh tet of each cell
    cut_planes: dict[str, tuple[str, ...]] = field(default_factory=dict)  # as RawMesh's
    images: dict[str, MirrorImage] = field(default_factory=dict)  # as RawMesh's
    face_part: np.ndarray | None = None  # (F,) int64: wall part, index into part_names; -1 none
    part_names: tuple[str, ...] = ()  # as RawMesh's

    @property
    def n_cells(self) -> int:
        return int(self.cell_volume.shape[0])

    @property
    def n_faces(self) -> int:
        return int(self.face_area.shape[0])

    def patch_faces(self, patch_index: int) -> np.ndarray:
        return np.nonzero(self.face_patch == patch_index)[0]


def _tet_geometry(nodes: np.ndarray, tets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    p = nodes[tets]
    edges = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    volume = np.einsum("ij,ij->i", edges, p[:, 3] - p[:, 0]) / 6.0
    if np.any(volume <= 0.0):
        bad = int(np.argmin(volume))
        raise CfdInputError(f"mesh tets must be positively oriented; tet {bad} has volume "
                            f"{volume[bad]:.3e} m³")
    return volume, p.mean(axis=1)


def _match_boundary(raw: RawMesh, keys_single: np.ndarray) -> np.ndarray:
    """Index into RawMesh.boundary_faces of each single (boundary) tet face."""
    raw_faces = np.asarray(raw.boundary_faces).reshape(-1, 3)
    raw_keys = face_keys(raw_faces, raw.nodes.shape[0])
    order = np.argsort(raw_keys)
    sorted_keys = raw_keys[order]
    if sorted_keys.size == 0:
        raise CfdInputError("RawMesh.boundary_faces is empty; every boundary face needs a patch")
    pos = np.minimum(np.searchsorted(sorted_keys, keys_single), sorted_keys.size - 1)
    found = sorted_keys[pos] == keys_single
    if not np.all(found):
        missing = int(np.sum(~found))
        raise CfdInputError(f"{missing} boundary faces of the tets have no patch in RawMesh.boundary_faces")
    return order[pos]


def build_fv_mesh(raw: RawMesh, order_along: np.ndarray | None = None, sweep_blocks: int = 1) -> FVMesh:
    """Faces, owner/neighbour, normals, areas, volumes, centroids and patches of a RawMesh.

    Cells are renumbered by the projection of their centroids on `order_along` (default
    the x axis; pass the free-stream direction), in `sweep_blocks` slabs across it one
    after the other (mesh/cell_order.py; 1: no slabs), faces by their owner cell:
    neighbours then sit close in memory (cache locality) and the implicit sweeps walk
    the arrays in order. `raw_tet[c]` is the RawMesh tet of cell c.
    """
    nodes = np.ascontiguousarray(raw.nodes, dtype=np.float64)
    tets = np.ascontiguousarray(raw.tets, dtype=np.int64)
    for patch in raw.patches:
        if patch.kind not in PATCH_KINDS:
            raise CfdInputError(f"patch {patch.name!r} has kind {patch.kind!r}; "
                                f"expected one of {PATCH_KINDS}")
    volume, centroid = _tet_geometry(nodes, tets)
    direction = np.array([1.0, 0.0, 0.0]) if order_along is None else np.asarray(order_along, float)
    raw_tet, _, _ = sweep_order(centroid, direction, sweep_blocks)
    tets, volume, centroid = tets[raw_tet], volume[raw_tet], centroid[raw_tet]
    n_cells = tets.shape[0]
    local = tets[:, OUTWARD_FACES].reshape(-1, 3)  # (4M, 3), slot s = 4 c + k: the face opposite node k
    keys = face_keys(local, nodes.shape[0])
    order = np.argsort(keys, kind="stable")
    ks = keys[order]
    same = ks[1:] == ks[:-1]
    if np.any(same[1:] & same[:-1]):
        raise CfdInputError("mesh is not a manifold: a triangle is shared by more than two tets")
    first = np.nonzero(same)[0]
    paired = np.zeros(len(ks), bool)
    paired[first] = True
    paired[first + 1] = True
    singles = np.nonzero(~paired)[0]
    # The lower cell owns an interior face; faces sorted by owner, interior ones first.
    a, b = order[first], order[first + 1]
    low, high = np.minimum(a, b), np.maximum(a, b)
    by_owner = np.argsort(low, kind="stable")
    low, high = low[by_owner], high[by_owner]
    single_slots = order[singles]
    by_owner_b = np.argsort(single_slots, kind="stable")
    single_slots = single_slots[by_owner_b]
    single_keys = ks[singles][by_owner_b]
    slot_owner = np.concatenate([low, single_slots])
    slot_neigh = np.concatenate([high, np.full(len(singles), -1)])
    n_interior = len(first)
    n_faces = len(slot_owner)
    face_of_slot = np.empty(4 * n_cells, np.int64)
    face_of_slot[slot_owner] = np.arange(n_faces)
    face_of_slot[slot_neigh[:n_interior]] = np.arange(n_interior)
    owner = slot_owner // 4
    neighbour = np.where(slot_neigh >= 0, slot_neigh // 4, -1)
    tri = nodes[local[slot_owner]]
    area_vec = 0.5 * np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area = np.linalg.norm(area_vec, axis=1)
    face_centroid = tri.mean(axis=1)
    normal = area_vec / area[:, None]
    flip = np.einsum("ij,ij->i", normal, face_centroid - centroid[owner]) < 0.0
    normal[flip] *= -1.0
    raw_face = _match_boundary(raw, single_keys)
    patch = np.full(n_faces, -1, np.int64)
    patch[n_interior:] = np.asarray(raw.boundary_patch)[raw_face]
    part = None
    if raw.boundary_part is not None:
        part = np.full(n_faces, -1, np.int64)
        part[n_interior:] = np.asarray(raw.boundary_part)[raw_face]
    codes = np.array([KIND_CODES[p.kind] for p in raw.patches] + [-1], np.int64)
    kind = codes[patch]
    cell_faces = face_of_slot.reshape(n_cells, 4)
    slot_cell = np.arange(4 * n_cells) // 4
    is_owner = owner[face_of_slot] == slot_cell
    sign = np.where(is_owner, 1.0, -1.0).reshape(n_cells, 4)
    other = np.where(is_owner, neighbour[face_of_slot], owner[face_of_slot]).reshape(n_cells, 4)
    return FVMesh(
        nodes=nodes, tets=tets, cell_volume=volume, cell_centroid=centroid,
        face_owner=owner, face_neighbour=neighbour, face_normal=normal, face_area=area,
        face_centroid=face_centroid, face_kind=kind, face_patch=patch, n_interior=n_interior,
        cell_faces=cell_faces, cell_face_sign=sign, cell_neighbours=other,
        patches=list(raw.patches), symmetry_planes=tuple(raw.symmetry_planes), raw_tet=raw_tet,
        cut_planes=dict(raw.cut_planes), images=dict(raw.images),
        face_part=part, part_names=tuple(raw.part_names),
    )
