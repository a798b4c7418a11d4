"""Runs for the tools' tests, made once per test session and shared between modules.

- `falling_point_run()`: config/examples/falling-point.toml through the whole bus (2 s).
- `short_standard_run()`: the no-air standard case cut at t_end = 0.3 s, which still
  holds every release and detachment (J2/J4 at 0.16 s, S3 detach at 0.29 s) (~5 s).
- `write_run(path, scenario, messages)`: a synthetic run file written by the real
  recorder's code (Recorder.on_sample), for data no solver produces yet (fields, loads).
"""

from __future__ import annotations

import atexit
import functools
import shutil
import tempfile
from pathlib import Path

from jettison.interface import messages
from jettison.interface.participant import RunContext
from jettison.launcher import Launcher
from jettison.services.recorder.recorder import Recorder

ROOT = Path(__file__).parents[2]
SHORT_T_END = 0.3


@functools.cache
def _workdir() -> Path:
    path = Path(tempfile.mkdtemp(prefix="jettison-tools-tests-"))
    atexit.register(shutil.rmtree, path, ignore_errors=True)
    return path


def _run(scenario: Path, name: str, no_aero: bool = False) -> Path:
    result = Launcher(scenario, _workdir() / name, no_aero=no_aero, show_progress=False).run()
    assert result.status == "completed", result.error
    return result.run_dir / "run.mcap"


@functools.cache
def falling_point_run() -> Path:
    return _run(ROOT / "config" / "examples" / "falling-point.toml", "falling-point")


@functools.cache
def short_standard_run() -> Path:
    scenario = _workdir() / "standard-short.toml"
    scenario.write_text(f'extends = "{ROOT / "config" / "standard.toml"}"\n'
                        f"[run]\nt_end = {SHORT_T_END}\n")
    return _run(scenario, "standard-short", no_aero=True)


def write_run(path: Path, scenario: dict, bodies: list[tuple[str, str, int, float, dict]],
              run_id: str = "synthetic") -> Path:
    """bodies: (suffix, schema, step, t, fields) per message, in publication order."""
    recorder = Recorder(path)
    recorder.setup(RunContext(run_id=run_id, name="recorder", scenario=scenario, t_start=0.0,
                              t_end=1.0, dt=1e-3, stage=0, options={}))
    for suffix, schema, step, t, fields in bodies:
        message = messages.stamp(messages.make(schema, **fields), run_id, "test", step, t)
        recorder.on_sample(suffix, messages.encode(message))
    recorder.close("completed")
    return path


def still_state(body: str, position_world) -> dict:
    """A BodyState body for synthetic runs: unrotated, moving at 1 m/s along x."""
    return {"body": body, "position_world": list(position_world),
            "orientation_wxyz": [1, 0, 0, 0], "velocity_world": [1, 0, 0],
            "angular_velocity_world": [0, 0, 0], "angular_velocity_body": [0, 0, 0],
            "acceleration_world": [0, 0, 0], "angular_acceleration_world": [0, 0, 0]}
