"""Running one service as its own process: `jettison service NAME ...`."""

from __future__ import annotations

import importlib
import logging
import os
import signal
from pathlib import Path

from jettison.interface.participant import Participant, run_participant
from jettison.scenario import load_scenario
from jettison.scenario.mirror import check_mirror_symmetry
from jettison.services import BUILTIN

# Yield the CPU to the solvers: the recorder only has to keep up, not lead; the live view
# (a viewer, which may drop what it cannot draw) yields to the recorder too.
NICENESS = {"recorder": 5, "live": 10}


class ServiceError(ValueError):
    """A service that cannot be started as asked; the message says how to fix it."""


def without_aero(scenario: dict) -> dict:
    """The scenario with the participants that provide aerodynamic loads left out."""
    kept = {n: p for n, p in scenario["participants"].items() if not p["provides_aero"]}
    return {**scenario, "participants": kept}


def runnable(scenario: dict, no_aero: bool) -> dict:
    """The loaded scenario as a run has it: without its aerodynamics where asked, and
    refused (ScenarioError) where a CFD symmetry plane is not a symmetry of the run."""
    if no_aero:
        scenario = without_aero(scenario)
    check_mirror_symmetry(scenario)
    return scenario


def load_class(entry: str) -> type[Participant]:
    module_name, _, class_name = entry.partition(":")
    try:
        cls = getattr(importlib.import_module(module_name), class_name)
    except (ImportError, AttributeError) as err:
        raise ServiceError(f"cannot load participant {entry!r}: {err}") from err
    if not (isinstance(cls, type) and issubclass(cls, Participant)):
        raise ServiceError(f"{entry!r} is not a jettison.interface.Participant subclass")
    return cls


def participant_entry(name: str, scenario: dict | None, entry: str | None) -> str:
    if entry:
        return entry
    part = (scenario or {}).get("participants", {}).get(name)
    if part is not None:
        return part["entry"] or BUILTIN[part["service"]]
    if name in BUILTIN:
        return BUILTIN[name]
    raise ServiceError(f"unknown service {name!r}: built-in services are {sorted(BUILTIN)}, "
                       "or name a participant of the scenario, or give --entry module:Class")


def read_resume(path: str) -> dict:
    """The coordinator's resume file: {"manifest": the checkpoint's manifest (read here),
    "recording": the earlier MCAP} (written by `jettison run --resume`, jettison/resume.py)."""
    import json

    given = json.loads(Path(path).read_text())
    return {"manifest": json.loads(Path(given["manifest"]).read_text()),
            "recording": given["recording"]}


def exit_on_signals() -> None:
    """SIGTERM/SIGINT unwind the stack, so that files (the MCAP) are finished on the way."""
    def handler(signum, _frame):
        raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, handler)
    signal.signal(signal.SIGINT, handler)


def run_service(name: str, *, scenario_path: str | None, run_id: str | None,
                instance: str | None = None, entry: str | None = None,
                connect: list[str] | None = None, listen: list[str] | None = None,
                out: str | None = None, no_aero: bool = False,
                observers: list[str] | None = None, resume: str | None = None) -> int:
    logging.basicConfig(level=logging.INFO, format=f"%(asctime)s {name}: %(message)s")
    exit_on_signals()
    scenario = runnable(load_scenario(scenario_path), no_aero) if scenario_path else None
    run_id = run_id or (scenario["run"]["name"] if scenario else None)
    if not run_id:
        raise ServiceError("give --run-id, or --scenario to take the run id from run.name")
    if name == "coordinator":
        if scenario is None:
            raise ServiceError("the coordinator needs --scenario FILE")
        from jettison.services.coordinator.coordinator import Coordinator
        return Coordinator(scenario, run_id, observers or [], listen, connect,
                           read_resume(resume) if resume else None).run()
    if name in NICENESS:
        os.nice(NICENESS[name])
    if name == "recorder":
        from jettison.services.recorder.recorder import Recorder

        participant: Participant = Recorder(Path(out or f"{run_id}.mcap"))
    else:
        participant = load_class(participant_entry(name, scenario, entry))()
    return run_participant(participant, instance or name, run_id, connect, listen)


