"""Solver settings from the scenario's [cfd] table, with the defaults at the point of use.

Keys (all optional; see docs/numerics.md):
  flux        "hllc" | "roe"                                   default "hllc"
  limiter     "venkatakrishnan" | "barth_jespersen" | "none"    default "venkatakrishnan"
  order       1 | 2                                            default 2
  venkat_k    Venkatakrishnan K, eps^2 = (K h / limiter_length)^3 scale^2   default 0.05
  limiter_length  m                                            default 1.0
  gradient_stencil  "vertex" | "face" (least-squares neighbours) default "vertex"
  scheme      "lusgs" | "explicit"                             default "lusgs"
  cfl, cfl_start, cfl_growth   pseudo-time CFL ramp            default 20, 2, 1.1
  iterations  steady iterations at most                        default 1000
  residual_drop  orders of magnitude to stop at                default 6
  lusgs_omega    LU-SGS spectral-radius factor (>= 1)          default 1.0
  freeze_limiter_drop  orders after which the limiter is frozen default 3
  freeze_limiter_stall  also freeze after N iterations gaining < 0.1 order   default 0 (off)
  freeze_limiter_stall_drop  ... but only past this drop        default 1.5
  first_order_iterations  first-order start-up iterations     default 0
  max_change     largest relative change of rho, p per update  default 0.5
  report_every   residual lines every N iterations            default 10
"""

from __future__ import annotations

from .errors import CfdInputError
from .gradients import STENCILS
from .time.steady import SteadySettings


def _number(table: dict, key: str, default: float, minimum: float | None = None,
            integer: bool = False) -> float:
    value = table.get(key)
    value = default if value is None else value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise CfdInputError(f"[cfd] {key} must be a number, got {value!r}")
    if integer and int(value) != value:
        raise CfdInputError(f"[cfd] {key} must be an integer, got {value!r}")
    if minimum is not None and value < minimum:
        raise CfdInputError(f"[cfd] {key} must be >= {minimum}, got {value!r}")
    return int(value) if integer else float(value)


def _choice(table: dict, key: str, default: str, choices: tuple[str, ...]) -> str:
    value = table.get(key)
    value = default if value is None else value
    if value not in choices:
        raise CfdInputError(f"[cfd] {key} = {value!r} is unknown; choose one of {list(choices)}")
    return value


def operator_options(cfd: dict) -> dict:
    """Keyword arguments of SpatialOperator from [cfd]."""
    if cfd.get("order") not in (None, 1, 2):
        raise CfdInputError(f"[cfd] order must be 1 or 2, got {cfd['order']!r}")
    return {
        "flux": _choice(cfd, "flux", "hllc", ("hllc", "roe")),
        "limiter": _choice(cfd, "limiter", "venkatakrishnan", ("venkatakrishnan", "barth_jespersen", "none")),
        "order": _number(cfd, "order", 2, 1, integer=True),
        "venkat_k": _number(cfd, "venkat_k", 0.05, 0.0),
        "limiter_length": _number(cfd, "limiter_length", 1.0, 1e-12),
        "gradient_stencil": _choice(cfd, "gradient_stencil", "vertex", STENCILS),
    }


def steady_settings(cfd: dict) -> SteadySettings:
    """SteadySettings from [cfd]."""
    return SteadySettings(
        scheme=_choice(cfd, "scheme", "lusgs", ("lusgs", "explicit")),
        cfl=_number(cfd, "cfl", 20.0, 1e-6),
        cfl_start=_number(cfd, "cfl_start", 2.0, 1e-6),
        cfl_growth=_number(cfd, "cfl_growth", 1.1, 1.0),
        max_iterations=_number(cfd, "iterations", 1000, 0, integer=True),
        residual_drop=_number(cfd, "residual_drop", 6.0, 0.0),
        omega=_number(cfd, "lusgs_omega", 1.0, 1.0),
        freeze_limiter_drop=_number(cfd, "freeze_limiter_drop", 3.0, 0.0),
        freeze_limiter_stall=_number(cfd, "freeze_limiter_stall", 0, 0, integer=True),
        freeze_limiter_stall_drop=_number(cfd, "freeze_limiter_stall_drop", 1.5, 0.0),
        first_order_iterations=_number(cfd, "first_order_iterations", 0, 0, integer=True),
        max_change=_number(cfd, "max_change", 0.5, 1e-6),
        report_every=_number(cfd, "report_every", 10, 1, integer=True),
    )
