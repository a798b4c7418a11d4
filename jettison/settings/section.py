"""Sections declared as frozen dataclasses: one field per key, the field is the declaration.

    @dataclass(frozen=True)
    class SteadySettings:
        cfl: float = setting(20.0, positive, doc="pseudo-time CFL after the ramp")

The field's annotation gives the key's type, `setting` its default, checks, allowed
names, unit and doc. `section_keys(*classes)` turns classes into the keys of one
scenario table (several classes may share a table: [cfd] is mesh, operator, steady
and coupled settings side by side); `from_table(cls, table)` builds the frozen,
typed object from a table the scenario loader has validated and completed, without
checking or defaulting again.
"""

from __future__ import annotations

import dataclasses
import typing
from typing import Any

from .keys import REQUIRED, Check, Key

_TYPES = {float: "float", int: "int", str: "str", bool: "bool"}
_LIST_TYPES = {float: "floats", str: "strs"}


def setting(default: Any = REQUIRED, *checks: Check, doc: str = "", unit: str = "",
            choices: tuple = (), finite: bool = True) -> Any:
    """A dataclass field that declares one scenario key (numbers finite unless `finite=False`)."""
    meta = {"checks": tuple(checks), "doc": doc, "unit": unit, "choices": tuple(choices),
            "finite": finite}
    if default is REQUIRED:
        return dataclasses.field(metadata={"setting": meta})
    if isinstance(default, list | tuple):
        return dataclasses.field(default=tuple(default), metadata={"setting": meta})
    return dataclasses.field(default=default, metadata={"setting": meta})


def _key_type(annotation: Any) -> str:
    """'float' for float (or float | None), 'strs' for tuple[str, ...], ..."""
    args = [a for a in typing.get_args(annotation) if a is not type(None)]
    if typing.get_origin(annotation) is tuple:
        return _LIST_TYPES[args[0]]
    if args and typing.get_origin(annotation) is not tuple:  # X | None
        return _key_type(args[0])
    return _TYPES[annotation]


def declared_keys(cls: type) -> dict[str, Key]:
    """The keys declared by the fields of `cls`, in field order."""
    hints = typing.get_type_hints(cls)
    keys = {}
    for f in dataclasses.fields(cls):
        meta = f.metadata["setting"]
        default = REQUIRED if f.default is dataclasses.MISSING else f.default
        if isinstance(default, tuple):
            default = list(default)
        keys[f.name] = Key(_key_type(hints[f.name]), default, meta["checks"], meta["doc"],
                           choices=meta["choices"], unit=meta["unit"], finite=meta["finite"])
    return keys


def section_keys(*classes: type) -> dict[str, Key]:
    """The keys of one table made of several classes; a name declared twice is an error."""
    keys: dict[str, Key] = {}
    for cls in classes:
        for name, key in declared_keys(cls).items():
            if name in keys:
                raise TypeError(f"key {name!r} is declared twice ({cls.__name__})")
            keys[name] = key
    return keys


def from_table(cls: type, table: dict) -> Any:
    """The frozen settings object of `cls` from a validated table (keys of other classes
    in the same table are ignored; lists become tuples so that the object is immutable)."""
    values = {}
    for f in dataclasses.fields(cls):
        value = table[f.name]
        values[f.name] = tuple(value) if isinstance(value, list) else value
    return cls(**values)
