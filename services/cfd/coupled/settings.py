"""The coupled run's own [cfd] keys, with their defaults at the point of use.

Read from the scenario's [cfd] table, or (until the scenario schema declares them)
from participants.<cfd>.options, [cfd] winning:
  coupling              "dual_time" | "quasi_steady"                      default "dual_time"
  field_every           publish field/cfd/* every N steps (0: never)       default 50
  dual_cfl              pseudo-time CFL of the sub-iterations              default 1000
  dual_subiterations    sub-iterations per step at most                    default 5
  dual_drop             orders of residual drop that end a step            default 2.0
  dual_gradient_every   sub-iterations per gradient/limiter update         default 5

Why 5 sub-iterations with the gradients of the step's start: on the standard case
(draft mesh, steps 0-300 against 40 sub-iterations) the booster side force errs by
2.2 % on average (10 sub-iterations with fresh gradients: 0.5 %, 3: 4.1 %), at 40 % of
the cost of 10; over the whole 1.1 s (draft, 4 sub-iterations) the end figures moved
by 0.2-1.3 % against 10 sub-iterations, while the draft and coarse meshes differ by
23 % in the booster's lateral velocity gain. A larger pseudo-time CFL leaves the
fixed point alone and converges a little faster (the physical-time term keeps the
diagonal dominant).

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
    dual_cfl: float = 1000.0
    dual_subiterations: int = 5
    dual_drop: float = 2.0
    dual_gradient_every: int = 5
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
        dual_cfl=_number(table, "dual_cfl", 1000.0, 1e-6),
        dual_subiterations=_number(table, "dual_subiterations", 5, 1, integer=True),
        dual_drop=_number(table, "dual_drop", 2.0, 0.0),
        dual_gradient_every=_number(table, "dual_gradient_every", 5, 1, integer=True),
        dual_predictor=_choice(table, "dual_predictor", "previous", PREDICTORS),
        quasi_steady_iterations=_number(table, "quasi_steady_iterations", 5, 1, integer=True),
        steady_cache=cache,
    )

