"""Markdown key tables generated from the declarations (docs/scenario-keys.md).

One section per table of the spec, one row per key: name, type, unit, default,
allowed names or checks, and the key's doc. `python -m jettison.scenario.keys_doc`
writes the file; a test fails when the file and the declarations differ.
"""

from __future__ import annotations

from typing import Any

from .keys import REQUIRED, Key, NamedTables, Table, Variant

_TYPE_NAMES = {"float": "number", "int": "integer", "str": "string", "bool": "bool",
               "floats": "numbers", "strs": "strings", "matrix": "matrix", "table": "table",
               "tables": "tables"}


def tables_markdown(spec: Table, title: str = "") -> str:
    """Every table under `spec` as a markdown section, depth first, in declaration order."""
    sections: list[str] = []
    _walk(spec, title, sections)
    return "\n".join(sections)


def _walk(spec: Any, path: str, sections: list[str]) -> None:
    if isinstance(spec, Table):
        keys = {n: k for n, k in spec.keys.items() if isinstance(k, Key)}
        if keys and path:
            sections.append(_section(path, keys))
        for name, sub in spec.keys.items():
            element = sub.element if isinstance(sub, Key) else None
            if element is not None:
                _walk(element, f"{path}.{name}[]", sections)
            elif not isinstance(sub, Key):
                _walk(sub, f"{path}.{name}" if path else name, sections)
    elif isinstance(spec, NamedTables):
        _walk(spec.entry, f"{path}.<name>", sections)
    elif isinstance(spec, Variant):
        for kind, table in spec.kinds.items():
            _walk(Table({"kind": Key("str", doc=f'"{kind}"'), **table.keys}), f"{path} (kind = \"{kind}\")",
                  sections)


def _section(path: str, keys: dict[str, Key]) -> str:
    rows = [f"## `[{path}]`", "", "| key | type | unit | default | allowed | meaning |",
            "|---|---|---|---|---|---|"]
    rows += [f"| `{name}` | {_TYPE_NAMES[key.type]} | {key.unit} | {_default(key)} | {_allowed(key)} "
             f"| {key.doc} |" for name, key in keys.items()]
    return "\n".join(rows) + "\n"


def _default(key: Key) -> str:
    if key.default is REQUIRED:
        return "required"
    if key.default is None:
        return "none"
    if isinstance(key.default, bool):
        return f"`{str(key.default).lower()}`"
    if isinstance(key.default, str):
        return f'`"{key.default}"`'
    return f"`{key.default!r}`"


def _allowed(key: Key) -> str:
    if key.choices:
        return ", ".join(f'`"{c}"`' if isinstance(c, str) else f"`{c}`" for c in key.choices)
    words = [_check_words(check) for check in key.checks]
    if key.type in ("float", "floats", "matrix") and not key.finite:
        words.append("inf and nan allowed")
    return "; ".join(w for w in words if w)


def _check_words(check) -> str:
    """What a check demands, as its docstring says (or its name)."""
    doc = (check.__doc__ or "").strip().splitlines()
    return doc[0] if doc else check.__name__.replace("_", " ")
