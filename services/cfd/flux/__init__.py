"""Upwind fluxes, chosen by name: `flux = "hllc"` in [cfd] means flux/hllc.py.

Kernels take an integer flux id (so that compiled kernels cache on disk) and call
`riemann_flux`, which dispatches to the named variant.
"""

from numba import njit

from ..errors import CfdInputError
from . import hllc as _hllc
from . import roe as _roe

FLUXES = {_hllc.NAME: _hllc.ID, _roe.NAME: _roe.ID}


def flux_id(name: str) -> int:
    """The kernel id of the flux called `name` (the [cfd] `flux` key)."""
    if name not in FLUXES:
        raise CfdInputError(f"[cfd] flux = {name!r} is unknown; choose one of {sorted(FLUXES)}")
    return FLUXES[name]


@njit(cache=True)
def riemann_flux(fid, rl, ul, vl, wl, pl, rr, ur, vr, wr, pr, nx, ny, nz, vgn, gamma):
    if fid == _roe.ID:
        return _roe.roe(rl, ul, vl, wl, pl, rr, ur, vr, wr, pr, nx, ny, nz, vgn, gamma)
    return _hllc.hllc(rl, ul, vl, wl, pl, rr, ur, vr, wr, pr, nx, ny, nz, vgn, gamma)
