"""Parametric grids: the full factorial (or the zip) of values over scenario keys.

A grid is a list of axes, each a key name (see keys.py: globs and `+` set several keys
to one value) with its values. `product` gives every combination, the last axis
varying fastest; `zip` pairs the n-th values of every axis (all axes the same length).
A study file may hold several grids: its cases are every grid's cases in turn, which
is how a one-at-a-time study (each parameter varied alone about a baseline) is written.

    jettison sweep SCENARIO --set spring_defaults.power=0,1,1.5,3 --set 'bodies.booster_*.mass=2000,650'
"""

from __future__ import annotations

import itertools
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from jettison.settings.keys import ScenarioError


@dataclass(frozen=True)
class Axis:
    key: str  # as the user wrote it: a name of keys.py's language
    values: tuple


@dataclass(frozen=True)
class Grid:
    axes: tuple[Axis, ...]
    zip: bool = False

    def points(self) -> list[dict[str, Any]]:
        """Every case of the grid: {axis key: value}, in order."""
        keys = [a.key for a in self.axes]
        rows = zip(*(a.values for a in self.axes), strict=True) if self.zip else \
            itertools.product(*(a.values for a in self.axes))
        return [dict(zip(keys, row, strict=True)) for row in rows]


def make_grid(axes: list[Axis], zipped: bool, where: str) -> Grid:
    if not axes:
        raise ScenarioError(where, "set", [], "a grid needs at least one key to vary")
    for axis in axes:
        if not axis.values:
            raise ScenarioError(where, axis.key, [], "needs at least one value")
    if len({a.key for a in axes}) != len(axes):
        raise ScenarioError(where, "set", [a.key for a in axes], "names a key twice")
    if zipped and len({len(a.values) for a in axes}) > 1:
        lengths = {a.key: len(a.values) for a in axes}
        raise ScenarioError(where, "zip", lengths, "zipped keys need the same number of values")
    return Grid(tuple(axes), zipped)


# -- Command line: --set KEY=V1,V2,...
def parse_set(text: str) -> Axis:
    """`KEY=V1,V2,...`: each value is TOML (1.5, "name", [0, 1, 0], true); a bare word
    that is not TOML is a string. Commas inside brackets belong to the value."""
    key, found, values = text.partition("=")
    if not found or not key.strip() or not values.strip():
        raise ScenarioError("--set", text, text, "must be KEY=V1,V2,... (e.g. spring_defaults.power=0,1,3)")
    return Axis(key.strip(), tuple(_toml_value(v) for v in _split_top_level(values)))


def _split_top_level(text: str) -> list[str]:
    parts, depth, start, quote = [], 0, 0, ""
    for i, c in enumerate(text):
        if quote:
            quote = "" if c == quote else quote
        elif c in "\"'":
            quote = c
        elif c in "[{":
            depth += 1
        elif c in "]}":
            depth -= 1
        elif c == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return [p.strip() for p in parts if p.strip()]


def _toml_value(text: str) -> Any:
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


# -- Study files.
STUDY_KEYS = {"scenario", "name", "no_aero", "grid"}
GRID_KEYS = {"set", "zip"}


@dataclass(frozen=True)
class StudyFile:
    path: Path
    scenario: Path
    name: str
    no_aero: bool
    grids: tuple[Grid, ...]


def is_study_file(path: str | Path) -> bool:
    """A study file names its scenario and its grids; a scenario file has neither."""
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError):
        return False
    return "grid" in data and "run" not in data


def read_study(path: str | Path) -> StudyFile:
    """A sweep written as a file:

        scenario = "../standard-aerotable.toml"   # relative to this file
        [[grid]]
        set = { "spring_defaults.power" = [0.0, 1.0, 1.5, 3.0] }
    """
    path = Path(path).resolve()
    where = str(path)
    with open(path, "rb") as f:
        data = tomllib.load(f)
    _no_unknown(data, STUDY_KEYS, where, "")
    scenario = data.get("scenario")
    if not isinstance(scenario, str):
        raise ScenarioError(where, "scenario", scenario, "must name the scenario file to vary")
    grids = data.get("grid")
    if not isinstance(grids, list) or not grids:
        raise ScenarioError(where, "grid", grids, "must be one or more [[grid]] tables")
    return StudyFile(path, (path.parent / scenario).resolve(), str(data.get("name", path.stem)),
                     bool(data.get("no_aero", False)),
                     tuple(_grid(g, where, f"grid[{n}]") for n, g in enumerate(grids)))


def _grid(table: dict, where: str, name: str) -> Grid:
    _no_unknown(table, GRID_KEYS, where, name + ".")
    values = table.get("set")
    if not isinstance(values, dict):
        raise ScenarioError(where, f"{name}.set", values, "must be a table {KEY = [values]}")
    axes = []
    for key, vals in values.items():
        if not isinstance(vals, list):
            raise ScenarioError(where, f"{name}.set.{key}", vals, "must be an array of values")
        axes.append(Axis(key, tuple(vals)))
    return make_grid(axes, bool(table.get("zip", False)), where)


def _no_unknown(table: dict, allowed: set[str], where: str, prefix: str) -> None:
    for key in table:
        if key not in allowed:
            raise ScenarioError(where, prefix + key, table[key],
                                f"unknown key: a study file holds {', '.join(sorted(allowed))}")
