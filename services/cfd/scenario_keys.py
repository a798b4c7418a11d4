"""The solver's [cfd] keys for the scenario spec (light: no numerics imported).

To be merged into jettison/scenario/schema.py's CFD table (owned there) so that a
scenario may set them: `CFD = Table({..., **SOLVER_KEYS})`. Defaults are None here:
the solver applies its own defaults at the point of use (settings.py), so an absent
key and a None key mean the same.
"""

from jettison.scenario.spec import Key, non_negative, one_of, positive


def _first_or_second(value) -> str | None:
    return None if value in (1, 2) else "must be 1 or 2"


SOLVER_KEYS = {
    "flux": Key("str", None, (one_of("hllc", "roe"),), "upwind flux (flux/<name>.py)"),
    "limiter": Key("str", None, (one_of("venkatakrishnan", "barth_jespersen", "none"),),
                   "slope limiter (limiters/<name>.py)"),
    "order": Key("int", None, (_first_or_second,), "spatial order, 1 or 2"),
    "venkat_k": Key("float", None, (non_negative,), "Venkatakrishnan K"),
    "limiter_length": Key("float", None, (positive,), "m, L_ref of Venkatakrishnan's eps"),
    "gradient_stencil": Key("str", None, (one_of("vertex", "face"),),
                            "least-squares neighbours (gradients.py)"),
    "scheme": Key("str", None, (one_of("lusgs", "explicit"),), "steady pseudo-time scheme"),
    "cfl": Key("float", None, (positive,), "pseudo-time CFL after the ramp"),
    "cfl_start": Key("float", None, (positive,), "first pseudo-time CFL"),
    "cfl_growth": Key("float", None, (positive,), "CFL factor per iteration"),
    "iterations": Key("int", None, (non_negative,), "steady iterations at most"),
    "residual_drop": Key("float", None, (non_negative,), "orders of magnitude to stop at"),
    "lusgs_omega": Key("float", None, (positive,), "LU-SGS spectral radius factor"),
    "max_change": Key("float", None, (positive,), "largest relative rho, p change per update"),
    "freeze_limiter_drop": Key("float", None, (non_negative,), "orders, then freeze the limiter"),
    "freeze_limiter_stall": Key("int", None, (non_negative,), "stall iterations, then freeze"),
    "freeze_limiter_stall_drop": Key("float", None, (non_negative,), "stall freeze only past"),
    "first_order_iterations": Key("int", None, (non_negative,), "first-order start-up"),
    "report_every": Key("int", None, (positive,), "residual line every N iterations"),
}
