"""The coupled run's own [cfd] keys, with their defaults at the point of use.

Read from the scenario's [cfd] table, or (until the scenario schema declares them)
from participants.<cfd>.options, [cfd] winning:
  coupling              "dual_time" | "quasi_steady"                      default "dual_time"
  field_every           publish field/cfd/* every N steps (0: never)       default 50
  dual_cfl              pseudo-time CFL of the sub-iterations              default 50
  dual_subiterations    sub-iterations per step at most                    default 10
  dual_drop             orders of residual drop that end a step            default 2.0
  dual_gradient_every   sub-iterations per gradient/limiter update         default 1
  dual_predictor        "previous" | "extrapolate": sub-iterations' start   default "previous"
  quasi_steady_iterations  steady iterations per step (quasi_steady)      default 5
  steady_cache          reuse a converged t0 flow (cache.py)               default true
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import CfdInputError
from ..settings import _choice, _number
from ..time.ale_dual import PREDICTORS

COUPLINGS = ("dual_time", "quasi_steady")


@dataclass(frozen=True)
class CoupledSettings:
    coupling: str = "dual_time"
    field_every: int = 50
    dual_cfl: float = 50.0
    dual_subiterations: int = 10
    dual_drop: float = 2.0
    dual_gradient_every: int = 1
    dual_predictor: str = "previous"
    quasi_steady_iterations: int = 5
    steady_cache: bool = True


def coupled_settings(cfd: dict, options: dict | None = None) -> CoupledSettings:
    """CoupledSettings from [cfd] (and participant options for keys [cfd] lacks)."""
    table = {**(options or {}), **{k: v for k, v in cfd.items() if v is not None}}
    cache = table.get("steady_cache", True)
    if not isinstance(cache, bool):
        raise CfdInputError(f"[cfd] steady_cache must be true or false, got {cache!r}")
    return CoupledSettings(
        coupling=_choice(table, "coupling", "dual_time", COUPLINGS),
        field_every=_number(table, "field_every", 50, 0, integer=True),
        dual_cfl=_number(table, "dual_cfl", 50.0, 1e-6),
        dual_subiterations=_number(table, "dual_subiterations", 10, 1, integer=True),
        dual_drop=_number(table, "dual_drop", 2.0, 0.0),
        dual_gradient_every=_number(table, "dual_gradient_every", 1, 1, integer=True),
        dual_predictor=_choice(table, "dual_predictor", "previous", PREDICTORS),
        quasi_steady_iterations=_number(table, "quasi_steady_iterations", 5, 1, integer=True),
        steady_cache=cache,
    )

