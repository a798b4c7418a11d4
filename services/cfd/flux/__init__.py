"""Upwind fluxes, chosen by name: `flux = "hllc"` in [cfd] means flux/hllc.py.

FLUXES is the registry: name -> the integer id that kernels take (so that compiled
kernels cache on disk); `dispatch.riemann_flux(fid, ...)` calls the variant of that
id. This module imports nothing, so that the scenario loader can offer the names.
"""

FLUXES = {"hllc": 0, "roe": 1}
