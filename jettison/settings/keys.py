"""The declaration language of settings: keys, types, defaults, units, allowed names, checks.

Each table of a scenario file is described by a `Table` of `Key`s; tables of named
entries (bodies, joints, ...) by `NamedTables`; tables whose `kind` picks the keys
by `Variant`. Validation (validate.py) walks the parsed TOML and the declarations
together, filling in defaults, so that every error can name the file, the dotted
key and the value. A service declares its own section as frozen dataclasses whose
fields are keys (section.py): the declaration is then also the typed settings object.

This package imports nothing of jettison's, so that both the scenario loader and
the services (which declare their sections here) may use it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any


class ScenarioError(ValueError):
    """A scenario file that cannot run; the message names the file, key and value."""

    def __init__(self, file: str, key: str, value: Any, problem: str):
        self.file, self.key, self.value, self.problem = file, key, value, problem
        super().__init__(f"{file}: {key} = {value!r}: {problem}")


Check = Callable[[Any], str | None]  # returns the problem, or None when the value is fine
REQUIRED = object()


def positive(value: Any) -> str | None:
    """> 0"""
    return None if value > 0 else "must be > 0"


def non_negative(value: Any) -> str | None:
    """>= 0"""
    return None if value >= 0 else "must be >= 0"


def at_least(minimum: float) -> Check:
    def check(value: Any) -> str | None:
        return None if value >= minimum else f"must be >= {minimum}"

    check.__doc__ = f">= {minimum}"
    return check


def one_of(*choices: str) -> Check:
    def check(value: Any) -> str | None:
        return None if value in choices else f"must be one of {', '.join(map(str, choices))}"

    check.__doc__ = ", ".join(map(str, choices))
    return check


def vector(n: int) -> Check:
    def check(value: Any) -> str | None:
        return None if len(value) == n else f"must have {n} components"

    check.__doc__ = f"{n} components"
    return check


def nonzero_vector(value: Any) -> str | None:
    """not the zero vector"""
    return None if math.hypot(*value) > 0 else "must not be the zero vector"


@dataclass(frozen=True)
class Key:
    """One key: its type ('float', 'int', 'str', 'bool', 'floats', 'strs', 'matrix', 'table',
    'tables'), default (REQUIRED for none), the names it may take (`choices`, empty: any),
    checks, unit (SI), a one-line doc, for `tables` the spec of each element, and whether
    its numbers must be finite (every float, floats and matrix key unless it says not:
    TOML's inf and nan are numbers that no physics should start from)."""

    type: str
    default: Any = REQUIRED
    checks: tuple[Check, ...] = ()
    doc: str = ""
    element: Any = None  # spec of each element of a list of tables
    choices: tuple = ()
    unit: str = ""
    finite: bool = True

    def problem(self, value: Any) -> str | None:
        """What is wrong with a value of the right type, or None."""
        if self.choices and value not in self.choices:
            return f"must be one of {', '.join(map(str, self.choices))}"
        for check in self.checks:
            problem = check(value)
            if problem:
                return problem
        return None


@dataclass(frozen=True)
class Table:
    keys: dict[str, Any]  # name -> Key | Table | NamedTables | Variant
    optional: bool = False  # an absent optional table stays absent
    doc: str = ""


@dataclass(frozen=True)
class NamedTables:
    """A table of user-named entries, each validated by `entry`."""

    entry: Any


@dataclass(frozen=True)
class Variant:
    """A table whose `kind` key selects which keys it may have."""

    kinds: dict[str, Table]
    default_kind: str | None = None


@dataclass
class Context:
    file: str
    path: list[str] = field(default_factory=list)

    def key(self, name: str | int) -> str:
        return ".".join([*self.path, str(name)]) if not isinstance(name, int) else (
            ".".join(self.path) + f"[{name}]")

    def error(self, name: str | int, value: Any, problem: str) -> ScenarioError:
        return ScenarioError(self.file, self.key(name), value, problem)

    def child(self, name: str | int) -> Context:
        step = str(name) if not isinstance(name, int) else f"[{name}]"
        if isinstance(name, int) and self.path:
            return Context(self.file, [*self.path[:-1], self.path[-1] + step])
        return Context(self.file, [*self.path, step])
