"""A symmetry plane gives the first-order scheme of the full domain (euler/boundary.py).

Reference: the full domain itself. A jittered box y >= 0 with a symmetry plane at y = 0
and its mirror image (mesh/mirror.py, exact in floating point) carry a random state and
its mirror image (v -> -v across the plane). On the full mesh the plane's faces are
interior faces between a cell and its mirror; on the half they are symmetry faces. At
first order each cell's residual is then the same sum of the same fluxes, to round-off,
if and only if the symmetry face takes the Riemann flux against the mirror ghost: the
exact wall p* of a state against its mirror, which walls take, differs from HLLC's and
Roe's estimate by O(1) of the normal momentum flux wherever the flow crosses the plane.
"""

import numpy as np
import pytest

from jettison.services.cfd.euler.gas import free_stream_from_flow, primitive_to_conservative
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.boxmesh import box_mesh
from jettison.services.cfd.mesh.finite_volume import SYMMETRY, build_fv_mesh
from jettison.services.cfd.mesh.mirror import mirror_about_y
from jettison.services.cfd.mesh.raw import Patch
from jettison.services.cfd.settings import OperatorSettings

FLOW = {"mach": 0.8, "pressure": 4728.9, "temperature": 217.65, "gamma": 1.4,
        "gas_constant": 287.053, "direction_world": [1.0, 0.0, 0.3]}  # in the plane y = 0


def _half_and_whole():
    patches = {s: Patch(s, "farfield") for s in ("xmin", "xmax", "ymax", "zmin", "zmax")}
    patches["ymin"] = Patch("symmetry_y", "symmetry")
    half = box_mesh((5, 4, 5), patches=patches, jitter=0.2, seed=3)
    return build_fv_mesh(half), build_fv_mesh(mirror_about_y(half)), len(half.tets)


def _states(half, whole, n_half_tets, fs, rng):
    """Conservative states: random on the half (by raw tet), mirrored on the image."""
    by_tet = np.tile(fs.primitive(), (n_half_tets, 1)) * (1.0 + 0.3 * rng.uniform(-1, 1, (n_half_tets, 5)))
    by_tet[:, 2] = 40.0 * rng.uniform(-1, 1, n_half_tets)  # flow across the plane both ways
    image = by_tet * np.array([1.0, 1.0, -1.0, 1.0, 1.0])
    whole_by_tet = np.vstack([by_tet, image])
    out = []
    for mesh, table in ((half, by_tet), (whole, whole_by_tet)):
        U = np.zeros((mesh.n_cells, 5))
        primitive_to_conservative(table[mesh.raw_tet], fs.gamma, U)
        out.append(U)
    return out


@pytest.mark.parametrize("flux", ["hllc", "roe"])
def test_symmetry_faces_give_the_full_domains_first_order_residual(flux):
    half, whole, n_half_tets = _half_and_whole()
    assert np.count_nonzero(half.face_kind == SYMMETRY) > 0
    fs = free_stream_from_flow(FLOW)
    U_half, U_whole = _states(half, whole, n_half_tets, fs, np.random.default_rng(7))
    settings = OperatorSettings(flux=flux, order=1)
    residuals = []
    for mesh, U in ((half, U_half), (whole, U_whole)):
        R = np.zeros_like(U)
        SpatialOperator(mesh, fs, settings).residual(U, R, order=1)
        by_tet = np.empty_like(R)
        by_tet[mesh.raw_tet] = R
        residuals.append(by_tet[:n_half_tets])
    got, expected = residuals
    # The same face fluxes summed in the same order but for the plane's faces (interior
    # on the whole mesh, boundary faces on the half): round-off of the largest flux.
    scale = np.max(np.abs(expected), axis=0)
    assert np.max(np.abs(got - expected) / scale) < 1e-12
