"""The flux kernel that dispatches on the flux id (flux/__init__.py's registry)."""

from numba import njit

from . import FLUXES
from . import hllc as _hllc
from . import roe as _roe


def flux_id(name: str) -> int:
    """The kernel id of the flux called `name` (the [cfd] `flux` key)."""
    return FLUXES[name]


@njit(cache=True)
def riemann_flux(fid, rl, ul, vl, wl, pl, rr, ur, vr, wr, pr, nx, ny, nz, vgn, gamma):
    if fid == _roe.ID:
        return _roe.roe(rl, ul, vl, wl, pl, rr, ur, vr, wr, pr, nx, ny, nz, vgn, gamma)
    return _hllc.hllc(rl, ul, vl, wl, pl, rr, ur, vr, wr, pr, nx, ny, nz, vgn, gamma)
