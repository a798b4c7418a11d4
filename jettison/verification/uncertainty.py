"""The mesh uncertainty summary.json quotes, for a run whose setup the study covered.

The mesh-convergence study (docs/verification.md, "Mesh convergence"; made by
`python -m jettison.verification.mesh_study`) ran one setup on three presets and wrote,
per booster figure, the values, the observed order, the extrapolated value and the GCI
into config/verification/uncertainty.json, with the setup's fingerprint: the resolved
scenario without what does not change the answer (its name, timeouts, checkpoints, what
the CFD writes, the preset itself). A run with the same fingerprint on a studied preset
gets summary.json "uncertainty"; any other run gets null there, since nobody knows.
"""

from __future__ import annotations

import copy
import hashlib
import json
from importlib import resources
from pathlib import Path

STUDY_FILE = "verification/uncertainty.json"
NOT_PHYSICS = {"run": ("name", "join_timeout_s", "step_timeout_s", "checkpoint_every", "on_bad_message"),
               "cfd": ("preset", "volume_every", "field_every", "steady_cache")}


def figures_of(body: dict) -> dict[str, float]:
    """A summary.json body entry as the study's figures (relative to the reference body)."""
    return {"dX_m": body["position"][0], "dY_m": body["position"][1], "dVx_m_s": body["velocity"][0],
            "dVy_m_s": body["velocity"][1], "r_rad_s": body["angular_velocity"][2],
            "yaw_deg": body["yaw_deg"]}


def with_new_defaults(scenario: dict) -> dict:
    """The scenario with every flat table's key declared since it was resolved filled in
    with its default: a key is added with the default that keeps what the code did
    before it (e.g. [cfd] sweep_blocks = 1), so a run recorded before the key existed has
    the setup of one resolved today with the default."""
    from jettison.scenario.schema import scenario_spec
    from jettison.settings.keys import REQUIRED, Key, Table

    out = copy.deepcopy(scenario)
    for name, spec in scenario_spec().keys.items():
        if isinstance(spec, Table) and isinstance(out.get(name), dict):
            for key, declared in spec.keys.items():
                if isinstance(declared, Key) and declared.default is not REQUIRED:
                    out[name].setdefault(key, declared.default)
    return out


def fingerprint(scenario: dict) -> str:
    """What decides the answer, hashed: the scenario (keys declared since filled in with
    their defaults) less NOT_PHYSICS and its file names."""
    kept = {k: v for k, v in with_new_defaults(scenario).items() if k != "meta"}
    for table, keys in NOT_PHYSICS.items():
        for key in keys:
            kept.get(table, {}).pop(key, None)
    return hashlib.sha256(json.dumps(kept, sort_keys=True, default=str).encode()).hexdigest()[:16]


def load_study(path: Path | None = None) -> dict | None:
    if path is None:
        path = Path(str(resources.files("jettison.config"))) / STUDY_FILE
    try:
        return json.loads(Path(path).read_text())
    except FileNotFoundError:
        return None


def for_run(scenario: dict, study: dict | None = None) -> dict | None:
    """summary.json's "uncertainty": the preset, and per booster figure the studied value
    on this preset, its GCI band where the study gives one (the two finer presets), and
    its distance from the extrapolated value; None if the study did not cover this setup."""
    study = study if study is not None else load_study()
    preset = scenario.get("cfd", {}).get("preset")
    if study is None or fingerprint(scenario) != study["fingerprint"] or preset not in study["presets"]:
        return None
    out = {"preset": preset, "study": study["reference"], "bodies": {}}
    for body, figures in study["figures"].items():
        out["bodies"][body] = {name: _band(f, preset) for name, f in figures.items()}
    return out


def _band(figure: dict, preset: str) -> dict:
    value = figure["values"][preset]
    gci = figure["gci"].get(preset)
    ext = figure["extrapolated"]
    error = None if ext is None else abs(value - ext) / abs(ext)
    moved = figure.get("scatter_range") or {}
    return {"value": value, "gci": gci,
            "band": None if gci is None else sorted([value * (1 - gci), value * (1 + gci)]),
            "extrapolated": ext, "error_vs_extrapolated": error,
            # The GCI's range when each study value moves by its run-to-run scatter: a wide
            # one says the three runs do not determine the order (mesh_study.py).
            "gci_range_from_scatter": moved.get("gci", {}).get(preset)}
