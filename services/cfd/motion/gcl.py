"""ALE face geometry that satisfies the discrete geometric conservation law (DGCL).

Between t^n and t^{n+1} every node moves on a straight line, x(t) = x^n + tau d,
tau = (t - t^n)/dt in [0, 1], d = x^{n+1} - x^n. A face (triangle a, b, c, ordered
along its FVMesh normal) then sweeps the exact volume
    S_f = d_mean . integral_0^1 A(tau) dtau = d_mean . (A^n + 4 A^{n+1/2} + A^{n+1}) / 6,
with d_mean the mean of its three nodes' displacements and A(tau) its area vector
(A n, quadratic in tau, so Simpson's rule is exact; A^{n+1/2} is the area vector at
the mid positions, not the mean of the end ones). Because a tet with linearly moving
nodes changes volume by exactly the flux of the (affine) node velocity through its
faces,
    V_c^{n+1} - V_c^n = sum_k s_ck S_{f_ck}      (s = +1 owner, -1 neighbour),
to round-off: this is the DGCL for backward Euler.

The solver needs per face the normal grid speed vgn that, multiplied by the area
the fluxes are evaluated with, gives the swept volume rate:
    BDF1:  vgn_f A_f = S_f^{n+1/2} / dt,
    BDF2:  vgn_f A_f = (3 S_f^{n+1/2} - S_f^{n-1/2}) / (2 dt),
because 3 V^{n+1} - 4 V^n + V^{n-1} = 3 (V^{n+1} - V^n) - (V^n - V^{n-1}), so that a
uniform flow stays uniform on the moving mesh:
    (3 V^{n+1} U - 4 V^n U + V^{n-1} U) / (2 dt) - U sum_k s_ck vgn A = 0 exactly
(the sum of n A over a closed cell is zero at any one time level, so the pressure and
convective parts cancel by themselves). Constant dt is assumed for BDF2 (as the
coupling step is); a change of dt is refused.
Which area: the fluxes of an implicit step are evaluated on the mesh at t^{n+1}, so by
default A_f, n_f are those of the t^{n+1} geometry (`flux_geometry = "end"`); for BDF1
the mid-time geometry (`"mid"`) is also offered, the classic second-order-in-space
choice for Crank-Nicolson-like schemes. Either satisfies the DGCL, as long as the
solver uses the same n_f, A_f as vgn was divided by.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ..errors import CfdInputError
from ..mesh.finite_volume import FVMesh
from .geometry import moved_fv_mesh, oriented_face_nodes

SCHEMES = ("bdf1", "bdf2")
FLUX_GEOMETRIES = ("end", "mid")


@njit(cache=True, inline="always")
def _area_vector(nodes, i, j, k):
    u0, u1, u2 = nodes[j, 0] - nodes[i, 0], nodes[j, 1] - nodes[i, 1], nodes[j, 2] - nodes[i, 2]
    v0, v1, v2 = nodes[k, 0] - nodes[i, 0], nodes[k, 1] - nodes[i, 1], nodes[k, 2] - nodes[i, 2]
    return 0.5 * (u1 * v2 - u2 * v1), 0.5 * (u2 * v0 - u0 * v2), 0.5 * (u0 * v1 - u1 * v0)


@njit(cache=True, inline="always")
def _mid_area_vector(nodes0, nodes1, i, j, k):
    u0 = 0.5 * ((nodes0[j, 0] + nodes1[j, 0]) - (nodes0[i, 0] + nodes1[i, 0]))
    u1 = 0.5 * ((nodes0[j, 1] + nodes1[j, 1]) - (nodes0[i, 1] + nodes1[i, 1]))
    u2 = 0.5 * ((nodes0[j, 2] + nodes1[j, 2]) - (nodes0[i, 2] + nodes1[i, 2]))
    v0 = 0.5 * ((nodes0[k, 0] + nodes1[k, 0]) - (nodes0[i, 0] + nodes1[i, 0]))
    v1 = 0.5 * ((nodes0[k, 1] + nodes1[k, 1]) - (nodes0[i, 1] + nodes1[i, 1]))
    v2 = 0.5 * ((nodes0[k, 2] + nodes1[k, 2]) - (nodes0[i, 2] + nodes1[i, 2]))
    return 0.5 * (u1 * v2 - u2 * v1), 0.5 * (u2 * v0 - u0 * v2), 0.5 * (u0 * v1 - u1 * v0)


@njit(cache=True, parallel=True)
def swept_volumes(nodes0, nodes1, face_nodes):
    """S_f (F,) m³: volume swept by each face moving linearly from nodes0 to nodes1,
    positive when it moves along its normal (the owner grows)."""
    out = np.empty(face_nodes.shape[0])
    for f in prange(face_nodes.shape[0]):
        i, j, k = face_nodes[f, 0], face_nodes[f, 1], face_nodes[f, 2]
        s0 = _area_vector(nodes0, i, j, k)
        sm = _mid_area_vector(nodes0, nodes1, i, j, k)
        s1 = _area_vector(nodes1, i, j, k)
        total = 0.0
        for x in range(3):
            d_mean = ((nodes1[i, x] - nodes0[i, x]) + (nodes1[j, x] - nodes0[j, x])
                      + (nodes1[k, x] - nodes0[k, x])) / 3.0
            total += d_mean * (s0[x] + 4.0 * sm[x] + s1[x]) / 6.0
        out[f] = total
    return out


@njit(cache=True, parallel=True)
def cell_swept_sum(swept, cell_faces, cell_face_sign):
    """sum_k s_ck S_{f_ck} per cell (M,): the cell's volume change by its faces."""
    out = np.empty(cell_faces.shape[0])
    for c in prange(cell_faces.shape[0]):
        s = 0.0
        for k in range(4):
            s += cell_face_sign[c, k] * swept[cell_faces[c, k]]
        out[c] = s
    return out


def gcl_defect(mesh: FVMesh, volume0: np.ndarray, volume1: np.ndarray, swept: np.ndarray) -> np.ndarray:
    """V^{n+1} - V^n - sum_k s_ck S_f per cell (M,) m³: zero to round-off when the DGCL holds."""
    return volume1 - volume0 - cell_swept_sum(swept, mesh.cell_faces, mesh.cell_face_sign)


def effective_swept(swept_now: np.ndarray, swept_before: np.ndarray | None, scheme: str) -> np.ndarray:
    """vgn A dt per face: S^{n+1/2} (BDF1) or (3 S^{n+1/2} - S^{n-1/2}) / 2 (BDF2)."""
    if scheme not in SCHEMES:
        raise CfdInputError(f"ALE time scheme {scheme!r} is not one of {SCHEMES}")
    if scheme == "bdf1" or swept_before is None:
        return swept_now
    return 1.5 * swept_now - 0.5 * swept_before


@dataclass
class AleStep:
    """What the solver needs for the step t^n -> t^{n+1}."""

    mesh: FVMesh  # geometry the fluxes use (t^{n+1}, or t^{n+1/2} for flux_geometry "mid")
    volume_new: np.ndarray  # V^{n+1} (M,) m³, for the time term
    volume_old: np.ndarray  # V^n (M,) m³
    volume_older: np.ndarray | None  # V^{n-1} (M,) m³ for BDF2, None for BDF1
    face_vgn: np.ndarray  # (F,) m/s, normal grid speed along mesh.face_normal
    swept: np.ndarray  # S^{n+1/2} (F,) m³
    scheme: str  # "bdf1" or "bdf2": the one vgn was made for


class AleGeometry:
    """Tracks node positions of one mesh through time and gives each step's ALE geometry.

    The first step after construction (or a remesh: build a new AleGeometry) is BDF1,
    since V^{n-1} and S^{n-1/2} do not exist on a new mesh; the solver must restart its
    BDF2 history there too.
    """

    def __init__(self, mesh: FVMesh, flux_geometry: str = "end"):
        if flux_geometry not in FLUX_GEOMETRIES:
            raise CfdInputError(f"ALE flux_geometry {flux_geometry!r} is not one of {FLUX_GEOMETRIES}")
        self.mesh = mesh
        self.flux_geometry = flux_geometry
        self.face_nodes = oriented_face_nodes(mesh)
        self.nodes = mesh.nodes.copy()
        self.volume = mesh.cell_volume.copy()
        self.previous_volume: np.ndarray | None = None
        self.previous_swept: np.ndarray | None = None
        self.dt: float | None = None

    def advance(self, nodes_new: np.ndarray, dt: float, scheme: str = "bdf2") -> AleStep:
        """Geometry and vgn for the step to `nodes_new` (N, 3) m over dt s; then t^{n+1} is now."""
        if scheme not in SCHEMES:
            raise CfdInputError(f"ALE time scheme {scheme!r} is not one of {SCHEMES}")
        if not dt > 0.0:
            raise CfdInputError(f"ALE step dt must be > 0 s, got {dt!r}")
        if scheme == "bdf2" and self.dt is not None and abs(dt - self.dt) > 1e-12 * dt:
            raise CfdInputError(f"ALE BDF2 needs a constant dt: got {dt!r} s after {self.dt!r} s")
        if scheme == "bdf2" and self.flux_geometry == "mid":
            raise CfdInputError("ALE flux_geometry 'mid' is for BDF1 only; BDF2 uses 'end'")
        nodes_new = np.ascontiguousarray(nodes_new, dtype=np.float64)
        swept = swept_volumes(self.nodes, nodes_new, self.face_nodes)
        end = moved_fv_mesh(self.mesh, nodes_new, self.face_nodes)
        flux_mesh = end if self.flux_geometry == "end" else moved_fv_mesh(
            self.mesh, 0.5 * (self.nodes + nodes_new), self.face_nodes)
        used = scheme if self.previous_swept is not None else "bdf1"
        vgn = effective_swept(swept, self.previous_swept, used) / (dt * flux_mesh.face_area)
        step = AleStep(mesh=flux_mesh, volume_new=end.cell_volume, volume_old=self.volume,
                       volume_older=self.previous_volume if used == "bdf2" else None,
                       face_vgn=vgn, swept=swept, scheme=used)
        self.previous_volume, self.volume = self.volume, end.cell_volume
        self.nodes, self.previous_swept, self.dt = nodes_new, swept, dt
        return step
