"""Loads from an aerodynamic table, as a lockstep participant (in place of the CFD).

It uses nothing but `jettison.interface` (and numpy/scipy): it reads the bodies'
states, places each tabulated body in the table by its pose relative to the
reference body, and publishes its interpolated force and moment on loads/<body>, the
moment with the table's rate damping (table.py) of the body's rotation relative to the
reference body.
Options: `table` (the file, relative to the scenario file that names it).

Events on events/aero_table, once per body each: `aero_table_clamped` when a pose
leaves the grid (the load is the edge's), `aero_table_infeasible` when a load is
interpolated from a grid node marked infeasible (its loads are filled, not solved).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from jettison.interface import frames, messages, topics
from jettison.interface.participant import Inputs, Participant, ParticipantError, RunContext

from .table import AeroTable, pose_coordinates


def table_path(run: RunContext) -> Path:
    if not run.options.get("table"):
        raise ParticipantError("aero_table needs options.table = the table file")
    path = table_file(run.scenario, run.name, run.options["table"])
    if not path.is_file():
        raise ParticipantError(f"aero table {path} does not exist: build it with "
                               "`jettison aero-table build`")
    return path


def table_file(scenario: dict, participant: str, given: str) -> Path:
    """The table file `given` as participant `participant`'s options.table: a relative
    path is taken from the scenario file that set it; whether it exists is not checked."""
    path = Path(given)
    if path.is_absolute():
        return path
    return Path(named_in(scenario, f"participants.{participant}.options.table")).parent / path


def named_in(scenario: dict, key: str) -> str:
    """The scenario file that set `key`: a file extending another (a study's case, say)
    keeps the base's relative table path meaning what the base meant."""
    meta = scenario.get("meta", {})
    return meta.get("origins", {}).get(key) or meta.get("files", ["."])[-1]


class AeroTableProvider(Participant):
    reads = ("state/*",)
    writes = ("loads/*", "events/aero_table")
    software = "jettison aero table"

    def setup(self, run: RunContext) -> None:
        self.table = AeroTable.load(table_path(run))
        self.reference = run.scenario["run"]["reference_body"]
        bodies = run.scenario["bodies"]
        ref_cm = np.asarray(bodies[self.reference]["cm_world"], float)
        self.initial = {b: np.asarray(bodies[b]["cm_world"], float) - ref_cm for b in self.table.bodies}
        self.reported: set[tuple[str, str]] = set()  # (event kind, body)

    def checkpoint(self) -> dict:
        """Its loads depend on the step's inputs alone; only the once-only events remember."""
        return {"reported": set(self.reported)}

    def restore(self, state: dict) -> None:
        self.reported = set(state["reported"])

    def step(self, t: float, dt: float, inputs: Inputs) -> dict:
        ref = inputs[topics.state(self.reference)]
        rotation = frames.quat_to_matrix(ref["orientation_wxyz"])
        out: dict = {}
        events = []
        for body in self.table.bodies:
            state = inputs[topics.state(body)]
            rel = frames.relative_motion(ref, state)
            point = pose_coordinates(rel["position"], rel["yaw_deg"], self.initial[body],
                                     self.table.mirror[body])
            force, moment, outside, infeasible = self.table.lookup(body, point)
            omega_rel = rotation.T @ (state["angular_velocity_world"] - ref["angular_velocity_world"])
            moment = moment + self.table.damping_moment(body, omega_rel)
            out[topics.loads(body)] = messages.make(
                "jettison.BodyLoads", body=body, force_world=rotation @ force,
                moment_world=rotation @ moment)
            if outside:
                events += self._once("aero_table_clamped", body, t + dt, point)
            if len(infeasible):
                events += self._once("aero_table_infeasible", body, t + dt, point,
                                     infeasible_nodes=len(infeasible))
        if events:
            out[topics.events("aero_table")] = events
        return out

    def _once(self, kind: str, body: str, t: float, point: dict, **extra) -> list[dict]:
        """The event `kind` for `body`, the first time only."""
        if (kind, body) in self.reported:
            return []
        self.reported.add((kind, body))
        detail = {k: float(v) for k, v in point.items()} | extra
        return [messages.make("jettison.Event", kind=kind, name=body, event_t=t,
                              bodies=[body], detail=detail)]
