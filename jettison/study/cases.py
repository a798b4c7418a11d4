"""A study's cases: each a small scenario file that `extends` the base and sets its keys.

A case goes through the same loader and validation as a user's file (no back door):
DIR/cases/<id>/scenario.toml is written, then loaded, before any case runs, so that a
value the scenario does not allow stops the study with the case file, key and value.
Each case runs in its own directory, DIR/cases/<id>/, beside its scenario file.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from jettison.scenario import load_scenario
from jettison.service import runnable

from . import keys as keymod
from . import toml_out
from .dispersions import Dispersion
from .grid import Grid


@dataclass(frozen=True)
class Case:
    id: str
    inputs: dict[str, Any]  # {input as the study names it: its value, or its draw}
    overrides: dict  # the nested table of keys the case sets

    def text(self, base_path: Path, study_name: str) -> str:
        table = {"extends": str(base_path),
                 "run": {**self.overrides.get("run", {}), "name": f"{study_name}-{self.id}"},
                 **{k: v for k, v in self.overrides.items() if k != "run"}}
        header = (f"jettison study {study_name!r}, case {self.id}: the base scenario with\n"
                  + "\n".join(f"  {k} = {toml_out.value(v)}" for k, v in self.inputs.items()))
        return toml_out.dumps(table, header)


def case_ids(n: int) -> list[str]:
    width = max(4, len(str(n - 1)))
    return [f"{i:0{width}d}" for i in range(n)]


class Resolver:
    """Concrete keys for each name a study uses, resolved once against the base."""

    def __init__(self, base: dict, where: str):
        self.base, self.where, self._paths = base, where, {}

    def paths(self, name: str) -> list[keymod.KeyPath]:
        if name not in self._paths:
            self._paths[name] = keymod.resolve(name, self.base, self.where)
        return self._paths[name]


def grid_cases(grids: list[Grid], base: dict, where: str) -> list[Case]:
    resolver = Resolver(base, where)
    points = [point for grid in grids for point in grid.points()]
    cases = []
    for case_id, point in zip(case_ids(len(points)), points, strict=True):
        overrides = keymod.Overrides(base)
        for name, value in point.items():
            for path in resolver.paths(name):
                overrides.set(path, value)
        cases.append(Case(case_id, point, overrides.table))
    return cases


def montecarlo_cases(dispersions: list[Dispersion], samples: list[dict], base: dict,
                     where: str) -> list[Case]:
    resolver = Resolver(base, where)
    cases = []
    for case_id, sample in zip(case_ids(len(samples)), samples, strict=True):
        overrides = keymod.Overrides(base)
        for dispersion in dispersions:
            for path in resolver.paths(dispersion.key):
                overrides.set(path, dispersion.value_for(sample[dispersion.key], path.base))
        cases.append(Case(case_id, sample, overrides.table))
    return cases


def case_dir(study_dir: Path, case: Case) -> Path:
    return study_dir / "cases" / case.id


def write_cases(cases: list[Case], study_dir: Path, base_path: Path, study_name: str,
                no_aero: bool) -> list[Path]:
    """Write (or keep, when unchanged) every case's scenario file, and validate each as
    its run will have it."""
    paths = []
    for case in cases:
        path = case_dir(study_dir, case) / "scenario.toml"
        text = case.text(base_path, study_name)
        path.parent.mkdir(parents=True, exist_ok=True)
        if not path.is_file() or path.read_text() != text:
            path.write_text(text)
        runnable(load_scenario(path), no_aero)  # a ScenarioError names this file, the key, the value
        paths.append(path)
    return paths


def fingerprint(cases: list[Case], base_path: Path, study_name: str, no_aero: bool) -> str:
    """What makes two runs of a study the same study: the cases' files, the base scenario
    as resolved (a changed base changes every case), and whether the air is left out."""
    base = {k: v for k, v in load_scenario(base_path).items() if k != "meta"}
    h = hashlib.sha256(json.dumps(base, sort_keys=True, default=str).encode())
    h.update(json.dumps({"no_aero": no_aero}).encode())
    for case in cases:
        h.update(case.text(base_path, study_name).encode())
    return h.hexdigest()
