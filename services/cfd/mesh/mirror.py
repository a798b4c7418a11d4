"""A mesh mirror symmetric about y = 0: one half meshed, the other its mirror image.

gmsh meshes each side of a symmetric geometry its own way, so two mirror-image
boosters get different meshes, and with them loads that differ by more than the
solver's tolerance (3 % in axial force on the coarse preset, almost all in the base
wakes). When the bodies at their poses are symmetric about y = 0 (each sits on the
plane or has a mirror partner: symmetry.bodies_in_domain), generate.py meshes the half
y >= 0 and `mirror_about_y` adds its image: every node off the plane gets its mirror
(x, -y, z), the plane's own nodes are shared, each tet and boundary triangle gets its
mirror with two nodes swapped (a reflection turns orientation inside out), and the
plane's triangles, now between two cells, leave the boundary. A wall of a body cut by
the plane keeps its patch on both sides; the mirror of a body's wall becomes its
partner's patch (RawMesh.images named the partner); wall parts carry over.
The result is symmetric to the last bit in its geometry, and the flow on it to
round-off wherever the solver's arithmetic is (Gauss–Seidel sweeps visit a cell and
its mirror one after the other, so an unconverged implicit solve is symmetric only to
its convergence).
"""

from __future__ import annotations

import numpy as np

from .raw import MirrorImage, Patch, RawMesh

AXIS = 1  # y
PLANE_TOLERANCE = 1e-9  # m: gmsh puts the nodes of the plane y = 0 at |y| of ~1e-16


def mirror_about_y(half: RawMesh) -> RawMesh:
    """The whole mesh from the mesh of the half y >= 0 (symmetry plane "y" in it)."""
    on_plane = np.abs(half.nodes[:, AXIS]) <= PLANE_TOLERANCE
    image_node = np.arange(len(half.nodes))
    image_node[~on_plane] = len(half.nodes) + np.arange(int((~on_plane).sum()))
    mirrored = half.nodes[~on_plane].copy()
    mirrored[:, AXIS] *= -1.0
    nodes = np.vstack([half.nodes, mirrored])
    nodes[np.nonzero(on_plane)[0], AXIS] = 0.0
    tets = np.vstack([half.tets, image_node[half.tets][:, [1, 0, 2, 3]]])
    plane_patch = half.patch_index("symmetry_y")
    keep = half.boundary_patch != plane_patch
    faces, patch = half.boundary_faces[keep], half.boundary_patch[keep]
    patches, new_index, image_patch = _whole_patches(half, plane_patch)
    boundary = np.vstack([faces, image_node[faces][:, [1, 0, 2]]])
    boundary_patch = np.concatenate([new_index[patch], image_patch[patch]]).astype(np.int32)
    parts = None
    if half.boundary_part is not None:
        part = half.boundary_part[keep]
        parts = np.concatenate([part, part]).astype(np.int32)
    cut_planes = _without_y(half.cut_planes)
    for name, image in half.images.items():  # a partner is cut as the body it mirrors
        cut_planes[name] = cut_planes[image.meshed]
    return RawMesh(nodes=nodes, tets=tets, boundary_faces=boundary, boundary_patch=boundary_patch,
                   patches=patches, symmetry_planes=tuple(p for p in half.symmetry_planes if p != "y"),
                   info=dict(half.info), cut_planes=cut_planes, images={},
                   boundary_part=parts, part_names=half.part_names)


def y_partners(images: dict[str, MirrorImage]) -> dict[str, str]:
    """Meshed body -> the body left out as its mirror image about y alone."""
    return {image.meshed: name for name, image in images.items() if image.planes == ("y",)}


def _whole_patches(half: RawMesh, plane_patch: int) -> tuple[list[Patch], np.ndarray, np.ndarray]:
    """The whole mesh's patches (the half's without the plane y = 0, plus one wall per
    left-out partner) and, per patch of the half, its index there and the index of the
    patch its mirror image takes."""
    partner = y_partners(half.images)
    leftover = sorted(name for name, image in half.images.items() if image.planes != ("y",))
    if leftover:
        raise ValueError(f"mirror_about_y: bodies {leftover} are images about other planes "
                         "than y alone; mirror about y only what a y half leaves out")
    patches = [p for i, p in enumerate(half.patches) if i != plane_patch]
    new_index = np.array([patches.index(p) if i != plane_patch else -1
                          for i, p in enumerate(half.patches)])
    image_patch = new_index.copy()
    for i, patch in enumerate(half.patches):
        if patch.kind == "wall" and patch.body in partner:
            name = partner[patch.body]
            patches.append(Patch(name=name, kind="wall", body=name))
            image_patch[i] = len(patches) - 1
    return patches, new_index, image_patch


def _without_y(cut_planes: dict[str, tuple[str, ...]]) -> dict[str, tuple[str, ...]]:
    """A body the half cut at y = 0 is whole now: it is cut only by the other planes."""
    return {name: tuple(p for p in planes if p != "y") for name, planes in cut_planes.items()}
