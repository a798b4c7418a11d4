"""The CFD as a lockstep participant: reads the bodies' states, publishes their loads.

setup: meshes the fluid at the scenario's t0 poses ([cfd] preset).
initial_outputs (t0): the steady flow at those poses (from the cache when the same
  mesh, [flow] and [cfd] were converged before; steady_case/cache.py), and its loads. It runs
  here rather than in setup because the initial stage has the step timeout
  ([run] step_timeout_s, 600 s) while setup has only the join timeout. While it
  converges it publishes participants/cfd/progress (jettison.StepProgress: iteration,
  residual drop, the solve's own ETA) about once a second: the launcher shows it, and
  the coordinator takes it as a sign of life, so that a t0 flow of any length fits.
step (t -> t + dt): the mesh follows the poses of state/<body> at t + dt, the flow
  advances (ALE dual time, or quasi-steady), and loads/<body> gives each body with
  wall faces its whole-body force (N) and moment about its current CM (N m), world,
  and the same split by wall part (`parts`: nose, afterbody, base, ...; mesh/parts.py).
Also published: field/cfd/surface_pressure and field/cfd/slice_z0 (jettison.Field,
triangle surfaces: docs/interface.md) every `field_every` steps and at t0;
written, with `volume_every` > 0: the flow in the cells at t0 and every N steps as
ParaView files in the run directory (cfd_volume.pvd, coupled/volume.py);
Checkpoints (`jettison run --resume`): the flow object whole (solution, both time
levels, the moving mesh and its reference, the watch, the timers) and the poses; a
resumed run makes no t0 mesh and takes them back.
events/cfd: a "remesh" event per remesh (detail: when, cells,
mass/momentum/energy_error, points_outside, volume_change_m3, wall_s, count, mirrored_y) and,
at the last step, a "cfd_timing" event (detail: cfd_s, motion_s, remesh_s, steady_s,
steps, subiterations, remeshes).
"""

from __future__ import annotations

import logging

import numpy as np

from jettison.interface import messages, topics
from jettison.interface.participant import Inputs, Participant, ParticipantError, RunContext
from jettison.interface.progress import IterationProgress

from .coupled.flow import CoupledFlow
from .coupled.mirror_fields import mirror_volume
from .coupled.volume import VolumeSeries, run_directory
from .settings import CfdSettings
from .steady_case.cache import load_steady, steady_key, store_steady

log = logging.getLogger("jettison.cfd")
SOURCE = "cfd"


def initial_poses(scenario: dict) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """body -> (CM world m, quaternion (w, x, y, z) scalar first) from the scenario."""
    return {name: (np.asarray(b["cm_world"], float),
                   np.asarray(b.get("orientation_wxyz", [1.0, 0.0, 0.0, 0.0]), float))
            for name, b in scenario.get("bodies", {}).items()}


def poses_from_states(inputs: Inputs, bodies) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    poses = {}
    for body in bodies:
        state = inputs.get(topics.state(body))
        if state is not None:
            poses[body] = (np.asarray(state["position_world"], float),
                           np.asarray(state["orientation_wxyz"], float))
    return poses


def refuse_diverged(record: dict, cap: int) -> None:
    """Stop the run now, rather than step from a t = 0 flow that diverged: one whose
    residual went non-finite, or that ran to its cap and ended no lower than it started
    (22 December: the quarter domain on medium, -1.2 orders after 2000 iterations, whose
    run then died on non-finite loads 15 minutes later). A cap reached short of the
    target but below the start goes on, as it always has (its drop is in the steady event)."""
    diverged = record["stopped_on"] == "diverged" or (
        record["stopped_on"] == "cap" and not record["residual_drop"] > 0.0)
    if diverged:
        raise ParticipantError(
            f"cfd: the t = 0 steady flow diverged ({record['stopped_on']} after {record['iterations']} "
            f"iterations, [cfd] iterations = {cap}; residual drop {record['residual_drop']:.2f} orders): "
            "a coupled run from it would carry a wrong flow. Try another [cfd] scheme or a lower "
            "block_cfl / cfl (docs/numerics.md, steady solves)")


def _parts_message(parts: dict) -> dict:
    """BodyLoads.parts: each part's force (N) and moment about the CM (N m), world."""
    return {name: {"force_world": np.asarray(p["force"]), "moment_world": np.asarray(p["moment"])}
            for name, p in parts.items()}


class CfdParticipant(Participant):
    reads = ("state/*",)
    writes = ("loads/*", "field/cfd/*", "events/cfd")
    software = "jettison Euler CFD (ALE dual time)"

    def setup(self, run: RunContext) -> None:
        from .mesh.generate import generate_mesh

        scenario = run.scenario
        self.run = run
        self.settings = CfdSettings.from_scenario(scenario)
        self.preset = self.settings.mesh.preset
        self.t_end, self.dt = run.t_end, run.dt
        self.bodies = list(scenario.get("bodies", {}))
        self.poses = initial_poses(scenario)
        self.mesher = lambda p, box: generate_mesh(scenario, self.preset, p, box)
        every = self.settings.coupled.volume_every
        self.volumes = VolumeSeries(run_directory(), every) if every else None
        if run.resume:
            return  # restore() brings the flow of the checkpoint; a t0 mesh would be wasted
        self.flow = CoupledFlow(scenario, self.mesher, self.poses, run.dt, self.settings)
        # Writing volume snapshots, or the bases' pressure in the loads, changes nothing of
        # the flow: the same steady cache entry.
        steady_cfd = {k: v for k, v in scenario["cfd"].items()
                      if k not in ("volume_every", "base_pressure")}
        self.cache_key = steady_key(self.flow.moving.raw, scenario["flow"], steady_cfd)
        log.info("cfd: %d cells (%s)", self.flow.mesh.n_cells, self.preset)

    def initial_outputs(self, t: float, inputs: Inputs) -> dict:
        flow = self.flow
        use_cache = self.settings.coupled.steady_cache
        cached = load_steady(self.cache_key, flow.mesh.n_cells) if use_cache else None
        if cached is not None:
            flow.U[:] = cached[0]
            flow.refresh()
            record = {**cached[1], "cached": True}
        else:
            steady = self.settings.steady
            watch = IterationProgress(self.run, "steady flow", steady.iterations, steady.residual_drop,
                                      step=-1, t=t, loads_tolerance=steady.loads_tolerance)
            record = flow.converge_steady(progress=log.info, watch=watch)
            refuse_diverged(record, steady.iterations)
            if use_cache:
                store_steady(self.cache_key, flow.U, record)
            record["cached"] = False
        self.steady_record = record
        out = self._loads(self.poses)
        out.update(self._fields())
        self._write_volume(t, -1)
        out[topics.events(SOURCE)] = [messages.make(
            "jettison.Event", kind="steady", name=SOURCE, event_t=t, bodies=[],
            detail={**record, "cells": flow.mesh.n_cells})]
        return out

    def checkpoint(self) -> dict:
        # The mesher is a closure over the scenario (MovingMesh leaves it out of a pickle).
        return {"flow": self.flow, "poses": self.poses, "volumes": self.volumes}

    def restore(self, state: dict) -> None:
        self.flow, self.poses = state["flow"], state["poses"]
        self.flow.moving.mesher = self.mesher
        if self.volumes is not None and state["volumes"] is not None:
            self.volumes = state["volumes"]
        log.info("cfd: %d cells (%s), restored", self.flow.mesh.n_cells, self.preset)

    def step(self, t: float, dt: float, inputs: Inputs) -> dict:
        poses = poses_from_states(inputs, self.bodies)
        missing = [b for b in self.flow.moving.deformation.body_names if b not in poses]
        if missing:
            raise ParticipantError(f"cfd: no state for bodies {missing} at step t = {t + dt} s")
        self.poses.update(poses)
        remeshes = self.flow.advance(poses, dt)
        n = self.flow.timers.steps
        out = self._loads(self.poses)
        every = self.settings.coupled.field_every
        if every and n % every == 0:
            out.update(self._fields())
        if self.volumes is not None and self.volumes.due(n):
            self._write_volume(t + dt, n - 1)
        remeshes += self.flow.finish_step()
        events = [messages.make("jettison.Event", kind="remesh", name=SOURCE, event_t=t + dt,
                                bodies=[], detail=r) for r in remeshes]
        if t + dt >= self.t_end - 0.5 * dt:
            events.append(messages.make("jettison.Event", kind="cfd_timing", name=SOURCE,
                                        event_t=t + dt, bodies=[],
                                        detail=self.flow.timers.as_dict()))
        if events:
            out[topics.events(SOURCE)] = events
        return out

    def _loads(self, poses) -> dict:
        loads = self.flow.loads({b: pose[0] for b, pose in poses.items()})
        return {topics.loads(b): messages.make("jettison.BodyLoads", body=b,
                                               force_world=np.asarray(v["force"]),
                                               moment_world=np.asarray(v["moment"]),
                                               parts=_parts_message(v["parts"]))
                for b, v in loads.items()}

    def _write_volume(self, t: float, step: int) -> None:
        """The cells at the current node positions, before a deferred remesh."""
        if self.volumes is None:
            return
        flow = self.flow
        cells = (flow.moving.ale.nodes, flow.mesh.tets, flow.U)
        if flow.reduced_in_y:
            cells = mirror_volume(*cells)
        self.volumes.write(t, step, *cells, flow.free_stream, flow.moving.remeshes)

    def _fields(self) -> dict:
        out = {}
        for name, kind, arrays in (("surface_pressure", "surface_pressure", self.flow.surface_pressure()),
                                   ("slice_z0", "slice", self.flow.slice_z0())):
            out[topics.field(SOURCE, name)] = messages.make(
                "jettison.Field", source=SOURCE, name=name, kind=kind, arrays=arrays)
        return out
