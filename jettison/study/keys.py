"""Scenario keys as a study names them: dotted paths with globs, indices and `+`.

A study sets keys of a resolved scenario by their dotted names (docs/scenario-keys.md):

- `spring_defaults.power`, `joints.J2.release.angle_deg`: one key.
- `bodies.booster_*.mass`: a glob (`*`, `?` within one segment) sets every key it
  matches in the base scenario to the same value: mirrored keys move together.
- `joints.J2.release.angle_deg+joints.J4.release.angle_deg`: several keys, one value.
- `bodies.booster_right.cm_world[1]`, `bodies.core.shape.segments[0].length`: one
  component of an array (an index after a segment, repeatable for matrices).

`resolve(text, base)` turns such a name into the concrete keys it sets, each a `KeyPath`
with its value in the base scenario; `Overrides` collects values for concrete keys as
the nested table a scenario file that `extends` the base would hold.
"""

from __future__ import annotations

import copy
import fnmatch
import re
from dataclasses import dataclass
from typing import Any

from jettison.settings.keys import ScenarioError

SEGMENT = re.compile(r"^([^\[\]]+)((?:\[\d+\])*)$")
MISSING = object()


@dataclass(frozen=True)
class Step:
    """One segment of a dotted key: a table key, then array indices into its value."""

    name: str
    indices: tuple[int, ...] = ()

    def __str__(self) -> str:
        return self.name + "".join(f"[{i}]" for i in self.indices)


@dataclass(frozen=True)
class KeyPath:
    """A concrete key (no globs) and the value it has in the base scenario (MISSING if none)."""

    steps: tuple[Step, ...]
    base: Any = MISSING

    def __str__(self) -> str:
        return ".".join(map(str, self.steps))


def parse(text: str, where: str) -> list[list[Step]]:
    """The `+`-separated keys of `text`, each as its steps (globs still in the names)."""
    keys = []
    for part in text.split("+"):
        steps = []
        for segment in part.strip().split("."):
            match = SEGMENT.match(segment)
            if not match:
                raise ScenarioError(where, text, segment, "is not a key segment: name, then "
                                    "optional [index]es, segments joined by '.'")
            indices = tuple(int(i) for i in re.findall(r"\d+", match.group(2)))
            steps.append(Step(match.group(1), indices))
        if steps[0].name == "meta":
            raise ScenarioError(where, text, part, "meta is written by the loader, not a key")
        keys.append(steps)
    return keys


def resolve(text: str, base: dict, where: str) -> list[KeyPath]:
    """Every concrete key `text` names in the resolved `base` scenario, in a stable order."""
    paths: list[KeyPath] = []
    for steps in parse(text, where):
        found = _walk(base, steps, ())
        if not found:
            raise ScenarioError(where, text, "+".join(map(str, steps)),
                                "matches no key of the base scenario (see docs/scenario-keys.md)")
        for path in found:
            if isinstance(path.base, dict):
                raise ScenarioError(where, text, str(path), "is a table: name one of its keys")
            if path.base is MISSING and any(step.indices for step in path.steps):
                raise ScenarioError(where, text, str(path), "indexes an array the base scenario "
                                    "does not have")
            if path not in paths:
                paths.append(path)
    return paths


def _walk(node: Any, steps: list[Step], done: tuple[Step, ...], globbed: bool = False) -> list[KeyPath]:
    if not steps:
        return [KeyPath(done, node)]
    step, rest = steps[0], steps[1:]
    if not isinstance(node, dict):
        return []
    if not _is_glob(step.name):
        if step.name not in node:
            # A key the base leaves out may still be a valid key (the loader will say), but
            # a glob only matches keys the base has.
            return [] if globbed or any(_is_glob(s.name) for s in steps) else [KeyPath((*done, *steps))]
        names = [step.name]
    else:
        names = sorted(n for n in node if fnmatch.fnmatchcase(n, step.name))
        globbed = True
    found = []
    for name in names:
        value = _index(node[name], step.indices)
        if value is not MISSING:
            found += _walk(value, rest, (*done, Step(name, step.indices)), globbed)
    return found


def _is_glob(name: str) -> bool:
    return any(c in name for c in "*?")


def _index(value: Any, indices: tuple[int, ...]) -> Any:
    for i in indices:
        if not isinstance(value, list) or i >= len(value):
            return MISSING
        value = value[i]
    return value


class Overrides:
    """Values for concrete keys, as the nested table of a file that extends the base.

    The loader merges tables key by key but replaces arrays whole, so a key that goes
    through an array index writes the base's whole array with that component changed
    (and a second key into the same array changes the same copy).
    """

    def __init__(self, base: dict) -> None:
        self.base = base
        self.table: dict = {}

    def set(self, path: KeyPath, value: Any) -> None:
        node, base_node = self.table, self.base
        for n, step in enumerate(path.steps):
            last = n == len(path.steps) - 1
            if not step.indices:
                if last:
                    node[step.name] = value
                    return
                base_node = base_node.get(step.name, {}) if isinstance(base_node, dict) else {}
                node = node.setdefault(step.name, {})
                continue
            if step.name not in node:
                node[step.name] = copy.deepcopy(base_node[step.name])
            *inner, final = step.indices
            array = _index(node[step.name], tuple(inner))
            if last:
                array[final] = value
                return
            node, base_node = array[final], None  # from here on, inside the copy
