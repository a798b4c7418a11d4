"""Symmetry planes: which bodies a half (or quarter) domain keeps, or a clear refusal.

`[cfd] symmetry = ["z"]` cuts the domain at z = 0 and keeps z >= 0 ("y" likewise).
That is exact only if the geometry at the current poses is its own mirror image
M x (M negates the plane's coordinate). Each body must therefore either
- sit symmetrically on the plane: a body of revolution whose axis lies in the plane
  (nose and axis direction have zero component along the normal); an imported body
  whose CM is on the plane, whose rotation commutes with M (R = M R M) and whose
  solid's bounding box is symmetric (checked later, in `occ_geometry`); or
- have a mirror partner: the same profile, nose and axis mirrored, the one wholly in
  the kept half meshed, the other dropped (its loads are the mirror of its partner's:
  `RawMesh.images`).
Anything else is refused with `SymmetryError`. A body is mirrored only about the planes
that cut it (`RawMesh.cut_planes`): a booster beside a y plane is meshed whole on its
side, and mirroring it about y as well would add its own image to its load.
"""

from __future__ import annotations

import numpy as np

from ..settings import MeshSettings
from .bodies import PlacedBody, revolution_world_axis
from .errors import MeshInputError
from .raw import SYMMETRY_AXES, MirrorImage

POSITION_TOLERANCE = 1e-6  # m
DIRECTION_TOLERANCE = 1e-9  # unit vector component


class SymmetryError(MeshInputError):
    """A requested symmetry plane is not a symmetry of the bodies at their poses."""


def symmetry_planes(scenario: dict) -> tuple[str, ...]:
    """The validated `[cfd] symmetry` list, e.g. ("z",)."""
    return MeshSettings.from_scenario(scenario).symmetry


def bodies_in_domain(bodies: list[PlacedBody], planes: tuple[str, ...]
                     ) -> tuple[list[PlacedBody], dict[str, tuple[str, ...]], dict[str, MirrorImage]]:
    """Bodies that the (reduced) domain holds, the planes that cut each of them, and
    {dropped body: the mirror image it is of a kept body}."""
    cut = {body.name: () for body in bodies}
    partner_of: dict[str, tuple[str, str]] = {}  # dropped -> (partner, plane)
    for plane in planes:
        axis = SYMMETRY_AXES[plane]
        kept = []
        for body in bodies:
            if _on_plane(body, axis):
                kept.append(body)
                cut[body.name] += (plane,)
                continue
            partner = _mirror_partner(body, bodies, axis)
            if partner is None:
                raise SymmetryError(_refusal(body, plane))
            if _side(body, axis) > 0:
                kept.append(body)
            else:
                partner_of[body.name] = (partner.name, plane)
        bodies = kept
    names = {body.name for body in bodies}
    images = {name: _image(name, partner_of) for name in partner_of}
    return bodies, {name: cut[name] for name in names}, images


def _image(name: str, partner_of: dict[str, tuple[str, str]]) -> MirrorImage:
    """Follow a dropped body's partners (a quarter domain drops a body in two steps)
    to the kept one, collecting the planes."""
    planes: tuple[str, ...] = ()
    while name in partner_of:
        name, plane = partner_of[name]
        planes += (plane,)
    return MirrorImage(meshed=name, planes=planes)


def _on_plane(body: PlacedBody, axis: int) -> bool:
    if body.revolution is not None:
        nose, direction = revolution_world_axis(body)
        return abs(nose[axis]) <= POSITION_TOLERANCE and \
            abs(direction[axis]) <= DIRECTION_TOLERANCE
    mirror = _mirror_matrix(axis)
    return abs(body.position_world[axis]) <= POSITION_TOLERANCE and \
        np.allclose(mirror @ body.rotation @ mirror, body.rotation, atol=DIRECTION_TOLERANCE)


def _mirror_partner(body: PlacedBody, bodies: list[PlacedBody], axis: int):
    if body.revolution is None:
        return None
    mirror = _mirror_matrix(axis)
    nose, direction = revolution_world_axis(body)
    for other in bodies:
        if other is body or other.revolution is None:
            continue
        other_nose, other_direction = revolution_world_axis(other)
        if (_same_profile(body, other)
                and np.allclose(mirror @ nose, other_nose, atol=POSITION_TOLERANCE)
                and np.allclose(mirror @ direction, other_direction, atol=DIRECTION_TOLERANCE)):
            return other
    return None


def _same_profile(a: PlacedBody, b: PlacedBody) -> bool:
    sa, ra = a.revolution.profile_s, a.revolution.profile_r
    sb, rb = b.revolution.profile_s, b.revolution.profile_r
    return sa.shape == sb.shape and np.allclose(sa, sb) and np.allclose(ra, rb)


def _side(body: PlacedBody, axis: int) -> int:
    """+1 if the body lies wholly in the kept half, -1 if wholly in the other."""
    points = body.to_world(body.revolution.surface_samples(64, 32))[:, axis]
    if points.min() >= -POSITION_TOLERANCE:
        return 1
    if points.max() <= POSITION_TOLERANCE:
        return -1
    raise SymmetryError(f"body {body.name!r} straddles the symmetry plane "
                        f"{'xyz'[axis]} = 0 without sitting symmetrically on it")


def _mirror_matrix(axis: int) -> np.ndarray:
    mirror = np.eye(3)
    mirror[axis, axis] = -1.0
    return mirror


def _refusal(body: PlacedBody, plane: str) -> str:
    return (f"cfd.symmetry = [{plane!r}] is not a symmetry of body {body.name!r} at its "
            f"current pose (CM {np.round(body.position_world, 6).tolist()} m): the body "
            f"does not sit symmetrically on {plane} = 0 and has no mirror-image partner. "
            f"Mesh the full domain (remove {plane!r} from cfd.symmetry).")
