"""Validation of a parsed scenario against its spec, filling in defaults."""

from __future__ import annotations

import math
from typing import Any

from .keys import REQUIRED, Context, Key, NamedTables, ScenarioError, Table, Variant


def validate_table(data: Any, spec: Table, ctx: Context) -> dict:
    if not isinstance(data, dict):
        raise table_error(ctx, data)
    unknown = sorted(set(data) - set(spec.keys))
    if unknown:
        raise ctx.error(unknown[0], data[unknown[0]],
                        f"unknown key; known keys here: {', '.join(sorted(spec.keys))}")
    out = {}
    for name, sub in spec.keys.items():
        value = validate_entry(name, data.get(name, _ABSENT), sub, ctx)
        if value is not _ABSENT:
            out[name] = value
    return out


def table_error(ctx: Context, data: Any) -> ScenarioError:
    return ScenarioError(ctx.file, ".".join(ctx.path) or "<top level>", data, "must be a table")


_ABSENT = object()


def validate_entry(name: str, value: Any, spec: Any, ctx: Context) -> Any:
    if isinstance(spec, Key):
        return validate_key(name, value, spec, ctx)
    if value is _ABSENT:
        if isinstance(spec, Table) and not spec.optional:
            value = {}
        elif isinstance(spec, NamedTables):
            return {}
        else:
            return _ABSENT
    child = ctx.child(name)
    if isinstance(spec, Table):
        return validate_table(value, spec, child)
    if isinstance(spec, NamedTables):
        if not isinstance(value, dict):
            raise ctx.error(name, value, "must be a table of named entries")
        return {entry: validate_entry(entry, item, spec.entry, child)
                for entry, item in value.items()}
    if isinstance(spec, Variant):
        return validate_variant(value, spec, child)
    raise TypeError(f"bad spec for {name}: {spec!r}")


def validate_variant(value: Any, spec: Variant, ctx: Context) -> dict:
    if not isinstance(value, dict):
        raise table_error(ctx, value)
    kind = value.get("kind", spec.default_kind)
    if kind not in spec.kinds:
        raise ctx.error("kind", kind, f"must be one of {', '.join(spec.kinds)}")
    table = Table({"kind": Key("str"), **spec.kinds[kind].keys})
    return validate_table({**value, "kind": kind}, table, ctx)


def validate_key(name: str, value: Any, spec: Key, ctx: Context) -> Any:
    if value is _ABSENT:
        if spec.default is REQUIRED:
            raise ctx.error(name, None, "is required" + (f" ({spec.doc})" if spec.doc else ""))
        return _copy_default(spec.default)
    value = coerce(name, value, spec, ctx)
    problem = None if value is None else (non_finite(value, spec) or spec.problem(value))
    if problem:
        raise ctx.error(name, value, problem)
    return value


NUMERIC = ("float", "floats", "matrix")


def non_finite(value: Any, spec: Key) -> str | None:
    """The problem of an inf or nan where the key wants finite numbers (naming the entry of
    a list or matrix), or None; checked before the key's own checks, which assume numbers."""
    if spec.type not in NUMERIC or not spec.finite:
        return None
    if spec.type == "float":
        return None if math.isfinite(value) else "must be finite"
    rows = value if spec.type == "matrix" else [value]
    for i, row in enumerate(rows):
        for j, x in enumerate(row):
            if not math.isfinite(x):
                where = f"[{i}][{j}]" if spec.type == "matrix" else f"[{j}]"
                return f"must be finite ({where} is {x})"
    return None


def _copy_default(default: Any) -> Any:
    if isinstance(default, list):
        return [list(x) if isinstance(x, list) else x for x in default]
    return default


def _is_number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def coerce(name: str, value: Any, spec: Key, ctx: Context) -> Any:
    kind = spec.type
    if value is None and spec.default is None:
        return None
    if kind == "float" and _is_number(value):
        return float(value)
    if kind == "int" and isinstance(value, int) and not isinstance(value, bool):
        return value
    if kind == "str" and isinstance(value, str):
        return value
    if kind == "bool" and isinstance(value, bool):
        return value
    if kind == "table" and isinstance(value, dict):
        return dict(value)
    if kind == "floats" and isinstance(value, list) and all(map(_is_number, value)):
        return [float(x) for x in value]
    if kind == "strs" and isinstance(value, list) and all(isinstance(x, str) for x in value):
        return list(value)
    if kind == "matrix" and _is_matrix(value):
        return [[float(x) for x in row] for row in value]
    if kind == "tables" and isinstance(value, list):
        return [validate_entry(i, item, spec.element, ctx.child(name))
                for i, item in enumerate(value)]
    raise ctx.error(name, value, f"must be {_TYPE_WORDS[kind]}")


def _is_matrix(value: Any) -> bool:
    return (isinstance(value, list) and len(value) > 0 and all(
        isinstance(row, list) and len(row) == len(value[0]) and all(map(_is_number, row))
        for row in value))


_TYPE_WORDS = {
    "float": "a number", "int": "an integer", "str": "a string", "bool": "true or false",
    "table": "a table", "floats": "a list of numbers", "strs": "a list of strings",
    "matrix": "a list of equal-length lists of numbers", "tables": "a list of tables",
}
