"""Loading a scenario: TOML, `extends`, validation, defaults, cross-references.

`load_scenario(path)` returns the resolved scenario as a plain dict: every key
present with its default, spring defaults merged into each spring, and the files it
came from under `meta.files` (base first) and the file that set each dotted key
under `meta.origins` (so that a path in a key can be read relative to the file that
wrote it). Every problem is a ScenarioError naming the file that
set the offending key, the dotted key and the value, raised before anything runs.
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from jettison.settings.keys import Context, ScenarioError
from jettison.settings.validate import validate_table

from . import checks
from .schema import scenario_spec

BUILTIN = {"standard": "standard.toml"}


def builtin_scenario_path(name: str = "standard") -> Path:
    """The path of a scenario shipped with jettison (the standard case by default)."""
    config = Path(str(resources.files("jettison.config")))
    path = config / BUILTIN.get(name, name)
    if not path.is_file():
        raise FileNotFoundError(f"no built-in scenario {name!r} in {config}")
    return path


def load_scenario(path: str | Path) -> dict:
    path = Path(path).resolve()
    merged, origins, files = _read_with_bases(path, [])
    merged.pop("extends", None)
    try:
        scenario = validate_table(merged, scenario_spec(), Context(str(path)))
    except ScenarioError as err:
        raise ScenarioError(origin_of(err.key, origins, str(path)), err.key, err.value,
                            err.problem) from None
    checks.cross_check(scenario, lambda key: origin_of(key, origins, str(path)))
    checks.resolve_springs(scenario)
    scenario["participants"] = {n: p for n, p in scenario["participants"].items() if p["enabled"]}
    scenario["meta"] = {"files": files, "origins": origins}
    return scenario


def origin_of(key: str, origins: dict[str, str], fallback: str) -> str:
    """The file that set `key` (or the nearest enclosing table)."""
    parts = key.replace("[", ".[").split(".")
    for n in range(len(parts), 0, -1):
        candidate = ".".join(parts[:n]).replace(".[", "[")
        if candidate in origins:
            return origins[candidate]
    return fallback


def _read_with_bases(path: Path, chain: list[Path]) -> tuple[dict, dict, list[str]]:
    if path in chain:
        raise ScenarioError(str(chain[-1]), "extends", str(path), "extends itself through a cycle")
    data = _read_toml(path)
    origins = _origins(data, str(path), "")
    base_name = data.get("extends")
    if base_name is None:
        return data, origins, [str(path)]
    if not isinstance(base_name, str):
        raise ScenarioError(str(path), "extends", base_name, "must be a file name")
    base_path = (path.parent / base_name).resolve()
    if not base_path.is_file():
        raise ScenarioError(str(path), "extends", base_name, f"no such file {base_path}")
    base, base_origins, files = _read_with_bases(base_path, [*chain, path])
    return deep_merge(base, data), {**base_origins, **origins}, [*files, str(path)]


def _read_toml(path: Path) -> dict:
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise ScenarioError(str(path), "<file>", str(path), "no such scenario file") from None
    except IsADirectoryError:
        raise ScenarioError(str(path), "<file>", str(path),
                            "is a directory; give a scenario file (.toml)") from None
    except OSError as err:
        raise ScenarioError(str(path), "<file>", str(path), f"cannot be read: {err.strerror}") from None
    except UnicodeDecodeError as err:
        raise ScenarioError(str(path), "<file>", str(path),
                            f"is not a text file (not UTF-8 at byte {err.start})") from None
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(str(path), "<file>", str(path), f"is not valid TOML: {err}") from None


def _origins(data: Any, file: str, prefix: str) -> dict[str, str]:
    out = {}
    if isinstance(data, dict):
        for key, value in data.items():
            dotted = f"{prefix}.{key}" if prefix else key
            out[dotted] = file
            out.update(_origins(value, file, dotted))
    return out


def deep_merge(base: dict, override: dict) -> dict:
    """Tables merge key by key; every other value (arrays included) is replaced."""
    out = dict(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = value
    return out
