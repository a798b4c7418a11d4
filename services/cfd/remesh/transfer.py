"""Solution transfer at a remesh: old FVMesh + cell averages -> new FVMesh, conservatively.

    u_i^new = sum_q w_q u_h(x_iq),   then the conservation correction (conservation.py),
x_iq the quadrature points of new cell i (quadrature.py), u_h the reconstruction of the
old solution (reconstruct.py) in the old cell holding x_iq (locate.py). The conserved
variables are U = (rho, rho u, rho v, rho w, E) per unit volume, world frame. Both
meshes must cover the same domain with the bodies at the same poses (remesh at the
current poses: generate_mesh(scenario, preset, poses), and the old mesh deformed to
those poses).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import CfdInputError
from ..preprocess import FVMesh
from .conservation import correct_totals
from .locate import PointLocator
from .quadrature import quadrature_points
from .reconstruct import evaluate_kernel, reconstruct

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
    extra: dict = field(default_factory=dict)

    @property
    def relative_error_before(self) -> np.ndarray:
        return (self.totals_interpolated - self.totals_old) / self.scale

    @property
    def relative_error_after(self) -> np.ndarray:
        return (self.totals_new - self.totals_old) / self.scale

    def summary(self) -> dict:
        names = VARIABLES if len(self.scale) == 5 else [f"u{v}" for v in range(len(self.scale))]
        return {
            "relative_error_before": dict(zip(names, self.relative_error_before.tolist(), strict=True)),
            "relative_error_after": dict(zip(names, self.relative_error_after.tolist(), strict=True)),
            "bounded": dict(zip(names, self.bounded.tolist(), strict=True)),
            "points_outside": self.points_outside,
            "volume_old_m3": self.volume_old_m3, "volume_new_m3": self.volume_new_m3,
        }


def transfer_solution(old: FVMesh, U_old: np.ndarray, new: FVMesh, reconstruction: str = "limited",
                      quadrature: str = "degree2", conserve: bool = True,
                      gamma: float | None = 1.4) -> tuple[np.ndarray, TransferReport]:
    """(U_new (M_new, nv), report). gamma: check rho, p > 0 at points (nv = 5); None: skip."""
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
    U_new = np.einsum("q,mqv->mv", weights, values.reshape(new.n_cells, nq, -1))
    lo = rec.lo[host].reshape(new.n_cells, nq, -1).min(axis=1)
    hi = rec.hi[host].reshape(new.n_cells, nq, -1).max(axis=1)
    totals_old = old.cell_volume @ U_old
    totals_interp = new.cell_volume @ U_new
    bounded = np.ones(U_old.shape[1], bool)
    if conserve:
        U_new, bounded = correct_totals(U_new, new.cell_volume, totals_old, lo, hi)
    report = TransferReport(
        totals_old=totals_old, totals_interpolated=totals_interp, totals_new=new.cell_volume @ U_new,
        scale=np.maximum(old.cell_volume @ np.abs(U_old), 1e-300), bounded=bounded,
        points_outside=int((~found).sum()), volume_old_m3=float(old.cell_volume.sum()),
        volume_new_m3=float(new.cell_volume.sum()))
    return U_new, report
