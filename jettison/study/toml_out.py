"""Writing the small TOML files a study's cases are (the standard library reads TOML only).

Tables become `[dotted.header]` sections, arrays of tables inline tables; None (a key
left at its default) is left out. Floats are written with repr, which reads back to
the same double.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def dumps(table: dict, header: str = "") -> str:
    """The TOML text of `table` (a header comment first, if given)."""
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    lines += _section(table, [])
    return "\n".join(lines).strip("\n") + "\n"


def _section(table: dict, names: list[str]) -> list[str]:
    plain = {k: v for k, v in table.items() if not isinstance(v, dict) and v is not None}
    tables = {k: v for k, v in table.items() if isinstance(v, dict)}
    lines = []
    if plain and names:
        lines += ["", f"[{'.'.join(names)}]"]
    lines += [f"{key(k)} = {value(v)}" for k, v in plain.items()]
    for k, v in tables.items():
        lines += _section(v, [*names, key(k)])
    return lines


def key(name: str) -> str:
    return name if BARE_KEY.match(name) else json.dumps(name)


def value(v: Any) -> str:
    if hasattr(v, "tolist"):  # numpy scalars and arrays
        v = v.tolist()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return _float(v)
    if isinstance(v, str):
        return json.dumps(v)  # JSON's escapes are TOML basic-string escapes
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{key(k)} = {value(x)}" for k, x in v.items() if x is not None) + "}"
    raise TypeError(f"cannot write {v!r} ({type(v).__name__}) to TOML")


def _float(v: float) -> str:
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    text = repr(v)
    return text if any(c in text for c in ".en") else text + ".0"
