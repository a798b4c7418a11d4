"""The coupled CFD's [cfd] keys for the scenario spec (light: no numerics imported).

To be merged into jettison/scenario/schema.py's CFD table next to SOLVER_KEYS:
`CFD = Table({..., **SOLVER_KEYS, **COUPLED_KEYS})`. Defaults are None here: the
solver applies its own (coupled/settings.py), so absent and None mean the same.
Until then the participant also reads them from participants.<cfd>.options.
"""

from jettison.scenario.spec import Key, non_negative, one_of, positive


def _at_least_one(value) -> str | None:
    return None if value >= 1 else "must be >= 1"


COUPLED_KEYS = {
    "coupling": Key("str", None, (one_of("dual_time", "quasi_steady"),),
                    "flow per coupling step: ALE dual time or quasi-steady iterations"),
    "field_every": Key("int", None, (non_negative,), "field/cfd/* every N steps (0: t0 only)"),
    "dual_cfl": Key("float", None, (positive,), "pseudo-time CFL of the dual-time sub-iterations"),
    "dual_subiterations": Key("int", None, (_at_least_one,), "dual-time sub-iterations per step at most"),
    "dual_drop": Key("float", None, (non_negative,), "orders of residual drop that end a step"),
    "dual_gradient_every": Key("int", None, (_at_least_one,),
                               "dual-time sub-iterations per recomputation of gradients and limiter"),
    "dual_predictor": Key("str", None, (one_of("previous", "extrapolate"),),
                          "start of the sub-iterations: U^n or the extrapolation of V U"),
    "quasi_steady_iterations": Key("int", None, (_at_least_one,), "iterations per step (quasi_steady)"),
    "steady_cache": Key("bool", None, (), "reuse a converged t0 flow (services/cfd/cache.py)"),
}
