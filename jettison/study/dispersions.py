"""Monte Carlo dispersions: one TOML table per dispersed input, sampled with a seed.

    ["bodies.booster_*.mass"]       # the keys it sets (keys.py: globs, `+`, [index])
    distribution = "normal"         # normal | uniform | values
    sigma = 0.00667                 # normal: mean (default 0; required for apply = "value"),
    truncate = 3.0                  #   sigma, and optionally truncate at mean ± truncate sigma
    apply = "relative"              # value: the key = x; offset: base + x; relative: base (1 + x)
    independent = true              # one draw for each key the name matches (else one for all)

`uniform` takes `low` and `high`; `values` takes `values` (any TOML values) and
optionally `weights`. `offset` and `relative` act on the base scenario's value of
each key, element by element for arrays (a relative inertia dispersion scales the
whole tensor).

Sampling: each input is one dimension of the unit hypercube, filled by a scrambled
Sobol' sequence (balanced when N is a power of 2), a Latin hypercube, or plain
pseudo-random numbers (scipy.stats.qmc, numpy), all from the seed; every draw is then
the distribution's quantile (inverse CDF) at that point, so that the sample of one
input has exactly the sampler's stratification.
"""

from __future__ import annotations

import math
import tomllib
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from jettison.settings.keys import ScenarioError

from . import keys as keymod

DISTRIBUTIONS = ("normal", "uniform", "values")
APPLY = ("value", "offset", "relative")
SAMPLERS = ("sobol", "lhs", "random")
COMMON = {"distribution", "apply", "independent"}
PARAMETERS = {"normal": {"mean", "sigma", "truncate"}, "uniform": {"low", "high"},
              "values": {"values", "weights"}}


@dataclass(frozen=True)
class Dispersion:
    """One input: the keys it sets, its distribution and how a draw x becomes their value."""

    key: str
    distribution: str
    params: dict
    apply: str = "value"

    def quantile(self, u: np.ndarray) -> list:
        """The draws at unit-interval points u (the inverse CDF)."""
        p = self.params
        if self.distribution == "uniform":
            return (p["low"] + u * (p["high"] - p["low"])).tolist()
        if self.distribution == "values":
            cumulative = np.cumsum(p["weights"]) / np.sum(p["weights"])
            index = np.minimum(np.searchsorted(cumulative, u, side="right"), len(p["values"]) - 1)
            return [p["values"][i] for i in index]
        return normal_quantile(u, p["mean"], p["sigma"], p.get("truncate")).tolist()

    def value_for(self, draw: Any, base: Any) -> Any:
        """The value one key takes for a draw, given its value in the base scenario."""
        if self.apply == "value":
            return draw
        if base is keymod.MISSING or base is None:
            raise ValueError(f"{self.key}: apply = {self.apply!r} needs the key in the base scenario")
        array = np.asarray(base, dtype=float)
        out = array + draw if self.apply == "offset" else array * (1.0 + draw)
        return out.tolist()


def normal_quantile(u: np.ndarray, mean: float, sigma: float, truncate: float | None) -> np.ndarray:
    from scipy import stats

    # An end point of the unit interval would map to an infinite draw.
    u = np.clip(u, 1e-12, 1.0 - 1e-12)
    if truncate is None:
        return stats.norm.ppf(u, loc=mean, scale=sigma)
    return stats.truncnorm.ppf(u, -truncate, truncate, loc=mean, scale=sigma)


# -- The file.
def read_dispersions(path: str | Path, base: dict) -> list[Dispersion]:
    """The dispersions of a file, with `independent` tables split into one per key matched."""
    path = Path(path).resolve()
    where = str(path)
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except FileNotFoundError:
        raise ScenarioError(where, "<file>", where, "no such dispersions file") from None
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(where, "<file>", where, f"is not valid TOML: {err}") from None
    if not data:
        raise ScenarioError(where, "<file>", where, "holds no dispersions")
    out: list[Dispersion] = []
    for key, table in data.items():
        if not isinstance(table, dict):
            raise ScenarioError(where, key, table, 'must be a table: ["KEY"] with distribution = ...')
        dispersion = parse_table(key, table, where)
        paths = keymod.resolve(key, base, where)  # the keys must exist before anything runs
        if table.get("independent", False):
            out += [Dispersion(str(p), dispersion.distribution, dispersion.params, dispersion.apply)
                    for p in paths]
        else:
            out.append(dispersion)
    return out


def parse_table(key: str, table: dict, where: str) -> Dispersion:
    kind = table.get("distribution")
    if kind not in DISTRIBUTIONS:
        raise ScenarioError(where, f"{key}.distribution", kind, f"must be one of {', '.join(DISTRIBUTIONS)}")
    apply = table.get("apply", "value")
    if apply not in APPLY:
        raise ScenarioError(where, f"{key}.apply", apply, f"must be one of {', '.join(APPLY)}")
    allowed = COMMON | PARAMETERS[kind]
    for name, value in table.items():
        if name not in allowed:
            raise ScenarioError(where, f"{key}.{name}", value,
                                f"unknown for a {kind} dispersion: it takes {', '.join(sorted(allowed))}")
    params = {k: table[k] for k in PARAMETERS[kind] if k in table}
    check = {"normal": _check_normal, "uniform": _check_uniform, "values": _check_values}[kind]
    return Dispersion(key, kind, check(params, apply, f"{key}.", where), apply)


def _number(params: dict, name: str, prefix: str, where: str, positive: bool = False) -> float:
    value = params.get(name)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ScenarioError(where, prefix + name, value, "must be a finite number")
    if positive and value <= 0:
        raise ScenarioError(where, prefix + name, value, "must be > 0")
    return float(value)


def _check_normal(params: dict, apply: str, prefix: str, where: str) -> dict:
    if "mean" not in params and apply == "value":
        raise ScenarioError(where, prefix + "mean", None, 'is needed with apply = "value"')
    out = {"mean": _number({"mean": 0.0, **params}, "mean", prefix, where),
           "sigma": _number(params, "sigma", prefix, where, positive=True)}
    if "truncate" in params:
        out["truncate"] = _number(params, "truncate", prefix, where, positive=True)
    return out


def _check_uniform(params: dict, apply: str, prefix: str, where: str) -> dict:
    low, high = (_number(params, k, prefix, where) for k in ("low", "high"))
    if not low < high:
        raise ScenarioError(where, prefix + "high", high, f"must be > low ({low})")
    return {"low": low, "high": high}


def _check_values(params: dict, apply: str, prefix: str, where: str) -> dict:
    values = params.get("values")
    if not isinstance(values, list) or not values:
        raise ScenarioError(where, prefix + "values", values, "must be a non-empty array")
    weights = params.get("weights", [1.0] * len(values))
    if (not isinstance(weights, list) or len(weights) != len(values)
            or any(isinstance(w, bool) or not isinstance(w, (int, float)) or w < 0 for w in weights)
            or sum(weights) <= 0):
        raise ScenarioError(where, prefix + "weights", weights,
                            f"must be {len(values)} non-negative numbers, not all zero")
    return {"values": values, "weights": [float(w) for w in weights]}


# -- Sampling.
def unit_samples(n: int, d: int, sampler: str, seed: int) -> tuple[np.ndarray, str]:
    """n points of [0, 1)^d, and a note for the user ('' when none)."""
    from scipy.stats import qmc

    if sampler == "random":
        return np.random.default_rng(seed).random((n, d)), ""
    if sampler == "lhs":
        return qmc.LatinHypercube(d, rng=seed).random(n), ""
    if sampler != "sobol":
        raise ValueError(f"unknown sampler {sampler!r}: one of {', '.join(SAMPLERS)}")
    note = "" if n & (n - 1) == 0 else \
        f"Sobol' points are balanced only for N a power of 2 ({n} is not)"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # said once in `note`
        return qmc.Sobol(d, scramble=True, rng=seed).random(n), note


def draw(dispersions: list[Dispersion], n: int, sampler: str, seed: int) -> tuple[list[dict], str]:
    """n samples, each {input key: draw}, and the sampler's note."""
    u, note = unit_samples(n, len(dispersions), sampler, seed)
    columns = [d.quantile(u[:, j]) for j, d in enumerate(dispersions)]
    return [{d.key: columns[j][i] for j, d in enumerate(dispersions)} for i in range(n)], note
