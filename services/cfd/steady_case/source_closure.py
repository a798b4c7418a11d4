"""The source files a module depends on within its project, from its import statements.

`import_closure(["pkg.a"])` follows, from pkg/a.py, every `import pkg.x`, `from pkg.x
import y` and `from .x import y` (at module level or inside functions), and the
packages whose __init__ runs first, transitively, staying inside the top-level package
`pkg`. The files are read (ast), never run, and no package that is not imported yet is
imported to find a module. Imports made by name at run time (importlib) are not seen.
"""

from __future__ import annotations

import ast
import importlib.machinery
import importlib.util
import sys
from pathlib import Path


def import_closure(entries: list[str]) -> dict[str, Path]:
    """Module name -> file of the entry modules, their packages and every module of the
    same top-level package that they import (at module level or inside functions, as
    written: `import a.b`, `from a import b`, `from .b import c`), transitively."""
    top = entries[0].partition(".")[0]
    found: dict[str, Path | None] = {}
    pending = list(entries)
    while pending:
        name = pending.pop()
        if name in found:
            continue
        spec = _find_spec(name)
        if spec is None:
            raise ImportError(f"module {name!r} (an entry, or imported by one) does not exist")
        parent = name.rpartition(".")[0]
        if parent:
            pending.append(parent)  # importing a module runs its packages' __init__ first
        if not spec.has_location:  # a namespace package: no file, no code
            found[name] = None
            continue
        found[name] = path = Path(spec.origin)
        package = name if spec.submodule_search_locations is not None else parent
        pending += _imported_modules(path, package, top)
    return {name: path for name, path in found.items() if path is not None}


def _imported_modules(path: Path, package: str, top: str) -> list[str]:
    """The modules of top-level package `top` that a source file imports; `from m import x`
    gives m, and m.x too where x is a submodule. Imports by importlib are not seen."""
    out = []
    for node in ast.walk(ast.parse(path.read_bytes(), str(path))):
        if isinstance(node, ast.Import):
            out += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _absolute(node.module, node.level, package)
            if base.partition(".")[0] != top:
                continue
            if node.module is not None:
                out.append(base)
            out += [f"{base}.{alias.name}" for alias in node.names
                    if alias.name != "*" and _find_spec(f"{base}.{alias.name}") is not None]
    return [name for name in out if name.partition(".")[0] == top]


def _absolute(module: str | None, level: int, package: str) -> str:
    """The absolute name of `from <level dots><module> import ...` in `package`."""
    if level == 0:
        return module or ""
    parts = package.split(".")
    base = ".".join(parts[:len(parts) - level + 1])
    return f"{base}.{module}" if module else base


def _find_spec(name: str) -> importlib.machinery.ModuleSpec | None:
    """The spec of a module without running its code (nor that of an unimported package
    above it); None if there is no such module (e.g. a name imported from a module)."""
    parent = name.rpartition(".")[0]
    if parent:
        parent_spec = _find_spec(parent)
        if parent_spec is None or parent_spec.submodule_search_locations is None:
            return None
        spec = importlib.machinery.PathFinder.find_spec(name, list(parent_spec.submodule_search_locations))
        if spec is not None or parent not in sys.modules:
            return spec
    # A top-level package, or one mapped by the installer (jettison.services -> services/):
    # find_spec imports only the parent, here already imported.
    return importlib.util.find_spec(name)
