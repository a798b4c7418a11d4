"""Solution transfer at a remesh: old FVMesh + cell averages -> new FVMesh, conservatively.

    u_i^new = sum_q w_q u_h(x_iq),   then the conservation correction (conservation.py),
x_iq the quadrature points of new cell i (quadrature.py), u_h the reconstruction of the
old solution (reconstruct.py) in the old cell holding x_iq (locate.py). The conserved
variables are U = (rho, rho u, rho v, rho w, E) per unit volume, world frame. Both
meshes have the bodies at the same poses (remesh at the current poses:
generate_mesh(scenario, preset, poses, enclose), and the old mesh deformed to those
poses). The new mesh covers the old domain; it may reach further when its far-field
box grew (mesh/farfield.py, `old_domain` = the old box). Quadrature points beyond the
old box take the value at the nearest point of an old cell (zero-order extrapolation,
what the far-field boundary itself assumes of the flow leaving it), and what the new
region holds is counted as added, not conserved: the conservation target is the old
totals plus
    added = dV * (sum_i V_i u_i [i reaches beyond]) / (sum_i V_i [i reaches beyond]),
the mean transferred state of the new cells with a node beyond the old box times the
exact added volume dV (the new box, i.e. the new nodes' bounds, less the old box; the
bodies lie inside the old box). Using dV rather than a quadrature estimate of the
volume beyond (cells straddle the old faces) keeps a uniform flow uniform to round-off.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import CfdInputError
from ..mesh.finite_volume import FVMesh
from .conservation import correct_totals
from .locate import PointLocator
from .quadrature import quadrature_points
from .reconstruct import evaluate_kernel, reconstruct
from .sums import ordered_sum, weighted_totals

VARIABLES = ("mass", "momentum_x", "momentum_y", "momentum_z", "energy")


@dataclass
class TransferReport:
    totals_old: np.ndarray  # (nv,) sum V u on the old mesh (kg, kg m/s, J)
    totals_interpolated: np.ndarray  # (nv,) on the new mesh before the correction
    totals_new: np.ndarray  # (nv,) after the correction
    scale: np.ndarray  # (nv,) sum V |u| on the old mesh: the unit of the relative errors
    bounded: np.ndarray  # (nv,) bool: the correction stayed within local bounds
    points_outside: int  # quadrature points found in no old cell (clamped)
    volume_old_m3: float
    volume_new_m3: float
    totals_added: np.ndarray | None = None  # (nv,) carried by the points beyond the old box
    extra: dict = field(default_factory=dict)

    @property
    def totals_target(self) -> np.ndarray:
        return self.totals_old if self.totals_added is None else self.totals_old + self.totals_added

    @property
    def relative_error_before(self) -> np.ndarray:
        return (self.totals_interpolated - self.totals_target) / self.scale

    @property
    def relative_error_after(self) -> np.ndarray:
        return (self.totals_new - self.totals_target) / self.scale

    def summary(self) -> dict:
        names = VARIABLES if len(self.scale) == 5 else [f"u{v}" for v in range(len(self.scale))]
        return {
            "relative_error_before": dict(zip(names, self.relative_error_before.tolist(), strict=True)),
            "relative_error_after": dict(zip(names, self.relative_error_after.tolist(), strict=True)),
            "bounded": dict(zip(names, self.bounded.tolist(), strict=True)),
            "points_outside": self.points_outside,
            "volume_old_m3": self.volume_old_m3, "volume_new_m3": self.volume_new_m3,
            "added": (None if self.totals_added is None else
                      dict(zip(names, self.totals_added.tolist(), strict=True))),
        }


def transfer_solution(old: FVMesh, U_old: np.ndarray, new: FVMesh, reconstruction: str = "limited",
                      quadrature: str = "degree2", conserve: bool = True,
                      gamma: float | None = 1.4, old_domain=None) -> tuple[np.ndarray, TransferReport]:
    """(U_new (M_new, nv), report). gamma: check rho, p > 0 at points (nv = 5); None: skip.
    old_domain: the old mesh's far-field box (mesh.farfield.FarField) when the new box
    may be larger; None: the new mesh covers only the old domain."""
    U_old = np.ascontiguousarray(U_old, dtype=np.float64)
    if U_old.ndim != 2 or U_old.shape[0] != old.n_cells:
        raise CfdInputError(f"U_old must be (n_cells = {old.n_cells}, nv), got {U_old.shape}")
    check_state = gamma is not None and U_old.shape[1] == 5
    rec = reconstruct(reconstruction, old, U_old)
    points, weights = quadrature_points(new.nodes, new.tets, quadrature)
    locator = PointLocator(old.nodes, old.tets, old.cell_centroid, old.cell_neighbours)
    host, bary, found = locator.locate(points)
    values = np.empty((len(points), U_old.shape[1]))
    evaluate_kernel(rec.U, rec.slope, old.cell_centroid, old.nodes, old.tets, host, bary,
                    float(gamma or 1.4), check_state, values)
    nq = len(weights)
    values = values.reshape(new.n_cells, nq, -1)
    U_new = np.einsum("q,mqv->mv", weights, values)
    lo = rec.lo[host].reshape(new.n_cells, nq, -1).min(axis=1)
    hi = rec.hi[host].reshape(new.n_cells, nq, -1).max(axis=1)
    totals_old = weighted_totals(old.cell_volume, U_old)
    totals_interp = weighted_totals(new.cell_volume, U_new)
    added = None if old_domain is None else _added_totals(U_new, new, old_domain)
    bounded = np.ones(U_old.shape[1], bool)
    if conserve:
        target = totals_old if added is None else totals_old + added
        U_new, bounded = correct_totals(U_new, new.cell_volume, target, lo, hi)
    report = TransferReport(
        totals_old=totals_old, totals_interpolated=totals_interp,
        totals_new=weighted_totals(new.cell_volume, U_new),
        scale=np.maximum(weighted_totals(old.cell_volume, np.abs(U_old)), 1e-300), bounded=bounded,
        points_outside=int((~found).sum()), volume_old_m3=float(old.cell_volume.sum()),
        volume_new_m3=float(new.cell_volume.sum()), totals_added=added)
    return U_new, report


def _added_totals(U_new: np.ndarray, new: FVMesh, old_domain) -> np.ndarray:
    """(nv,) what the region of the new box beyond the old box holds (module docstring)."""
    slack = 1e-9 * max(1.0, float(np.abs(new.nodes).max()))
    beyond = ((new.nodes < old_domain.lower - slack) | (new.nodes > old_domain.upper + slack)).any(axis=1)
    reaching = beyond[new.tets].any(axis=1)
    if not reaching.any():
        return np.zeros(U_new.shape[1])
    added_volume = float(np.prod(np.ptp(new.nodes, axis=0)) - np.prod(old_domain.upper - old_domain.lower))
    volume = new.cell_volume[reaching]
    return added_volume * weighted_totals(volume, U_new[reaching]) / ordered_sum(volume)
