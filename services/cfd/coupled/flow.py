"""The flow around moving bodies, one coupling step at a time (no bus code here).

Per step t^n -> t^{n+1}, with the bodies' poses at t^{n+1}:
  1. the mesh deforms to the new poses (MovingMesh.advance); if the watch refuses the
     deformation, the mesh is regenerated at the poses of t^n, U transferred, and the
     step's deformation is taken again on the new mesh;
  2. the flow advances: ALE dual time (BDF2, BDF1 on the first step of each mesh;
     time/ale_dual.py), or quasi-steady (a few pseudo-time iterations of the
     frozen-time ALE equation, see _quasi_steady);
  3. if the watch asks for it, the mesh is regenerated at the poses of t^{n+1} after
     the loads have been taken.
Wall time is kept per part: cfd_s, motion_s, remesh_s (mesher + transfer), steady_s.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..errors import CfdInputError
from ..euler.base_pressure import loads_pressure
from ..euler.gas import free_stream_from_flow
from ..euler.loads import integrate_loads, loaded_bodies, wall_pressure
from ..euler.residual import SpatialOperator
from ..mesh.finite_volume import SYMMETRY, WALL
from ..mesh.mirror import y_partners
from ..motion.moving_mesh import MovingMesh, Poses
from ..motion.watch import Decision, WatchSettings
from ..settings import CfdSettings
from ..time.ale_dual import AleDualTimeStepper
from ..time.implicit import ImplicitUpdate
from ..time.settled import monitor_for, probe_for
from ..time.steady import SteadySolver, steady_record
from .mirror_fields import mirror_surface


@dataclass
class Timers:
    cfd_s: float = 0.0
    motion_s: float = 0.0
    remesh_s: float = 0.0
    steady_s: float = 0.0
    steps: int = 0
    subiterations: int = 0
    remeshes: list[dict] = field(default_factory=list)

    def as_dict(self) -> dict:
        return {"cfd_s": round(self.cfd_s, 3), "motion_s": round(self.motion_s, 3),
                "remesh_s": round(self.remesh_s, 3), "steady_s": round(self.steady_s, 3),
                "steps": self.steps, "subiterations": self.subiterations,
                "remeshes": len(self.remeshes)}


class CoupledFlow:
    """One run's flow. mesher(poses, enclose) -> RawMesh (motion/moving_mesh.py);
    poses: body -> (CM world m, quaternion (w, x, y, z) scalar first) at t0; dt: the
    coupling step, s; settings: the [cfd] table's (settings.py); watch: when to remesh
    (motion/watch.py; default its defaults)."""

    def __init__(self, scenario: dict, mesher: Callable, poses: Poses, dt: float,
                 settings: CfdSettings, watch: WatchSettings | None = None):
        self.scenario, self.settings, self.dt = scenario, settings, dt
        self.free_stream = free_stream_from_flow(scenario["flow"])
        self.timers = Timers()
        started = time.perf_counter()
        self.moving = MovingMesh(mesher, poses, watch=watch, sweep_blocks=settings.steady.sweep_blocks)
        self.timers.remesh_s += time.perf_counter() - started
        self.U = np.tile(self.free_stream.conservative(), (self.moving.mesh.n_cells, 1))
        self._restart()

    @property
    def mesh(self):
        return self.op.mesh

    def _restart(self) -> None:
        """A solver on moving.mesh as (re)generated: no time history."""
        s = self.settings
        self.op = SpatialOperator(self.moving.mesh, self.free_stream, s.operator)
        self.stepper = AleDualTimeStepper(self.op, s.dual, self.dt, self.U, s.steady)
        if s.dual.dual_loads_tolerance > 0.0:
            self.stepper.loads_probe = probe_for(self.op, self.scenario)
        # Only the quasi-steady coupling uses it: its streamwise cell order is a sort per mesh.
        self.quasi_steady_update = (ImplicitUpdate(self.op, s.steady.lusgs_omega, s.steady.max_change,
                                                   s.steady.sweep_blocks)
                                    if s.coupled.coupling == "quasi_steady" else None)
        self.R = np.zeros_like(self.U)

    # -- t0
    def converge_steady(self, progress=None, watch=None) -> dict:
        """Steady flow on the t0 mesh from the free stream (or from U as set); progress and
        watch as in SteadySolver.solve."""
        started = time.perf_counter()
        loads = monitor_for(self.op, self.scenario, self.settings.steady)
        result = SteadySolver(self.op, self.settings.steady).solve(self.U, progress, watch, loads)
        self.refresh()  # face fluxes of the converged U, limiter fresh
        self.timers.steady_s += time.perf_counter() - started
        return steady_record(result)

    def refresh(self) -> None:
        """Face fluxes (hence wall pressure) of the current U, e.g. after loading a cache."""
        self.op.residual(self.U, self.R)

    # -- one coupling step
    def advance(self, poses_next: Poses, dt: float) -> list[dict]:
        """U to t + dt with the bodies at poses_next; returns the remeshes done (records)."""
        if abs(dt - self.dt) > 1e-12 * self.dt:
            raise CfdInputError(f"the coupled CFD needs a constant coupling step: "
                                f"{dt!r} s after {self.dt!r} s")
        started = time.perf_counter()
        step = self.moving.advance(poses_next, dt, "bdf2")
        self.timers.motion_s += time.perf_counter() - started
        remeshes = []
        if step.decision is Decision.REMESH_BEFORE:
            remeshes.append(self._remesh("before step", step.watch))
            started = time.perf_counter()
            step = self.moving.advance(poses_next, dt, "bdf2")
            self.timers.motion_s += time.perf_counter() - started
            if step.decision is Decision.REMESH_BEFORE:
                raise CfdInputError("the mesh regenerated at t^n cannot take one step of motion: "
                                    "the coupling step is too long for the bodies' speed, or two "
                                    "bodies are too close for a mesh to follow (a gap of a few mm: "
                                    "the run's clearance/* messages say how close)")
        started = time.perf_counter()
        if self.settings.coupled.coupling == "dual_time":
            self.stepper.loads_points = {body: pose[0] for body, pose in poses_next.items()}
            stats = self.stepper.step(self.U, step.ale)
            self.timers.subiterations += stats.subiterations
        else:
            self._quasi_steady(step.ale)
        self.timers.cfd_s += time.perf_counter() - started
        self.timers.steps += 1
        self.pending_remesh = step.decision is Decision.REMESH_AFTER
        self._last_watch = step.watch
        return remeshes

    def finish_step(self) -> list[dict]:
        """After the loads and fields of the step were taken: the deferred remesh, if asked."""
        if not self.pending_remesh:
            return []
        self.pending_remesh = False
        return [self._remesh("after step", self._last_watch)]

    def _quasi_steady(self, ale) -> None:
        """A few pseudo-time iterations of the frozen-time ALE equation
            R(U; v_g) + U (V^{n+1} - V^n) / dt = 0
        (the BDF1 step without V (U - U^n)/dt): with the GCL grid speeds a uniform flow
        solves it exactly, and where the mesh moves rigidly with a body (no volume change)
        it is the steady Euler equation in that body's frame: quasi-steady loads for the
        body's current velocity."""
        self.op.move_to(ale.mesh, ale.face_vgn)
        rate = ((ale.volume_new - ale.volume_old) / self.dt)[:, None]
        steady, R = self.settings.steady, self.R
        diagonal_factor = 1.0 / steady.cfl + 0.5 * steady.lusgs_omega
        for _ in range(self.settings.coupled.quasi_steady_iterations):
            self.op.residual(self.U, R)
            R += self.U * rate
            self.quasi_steady_update(self.U, R, self.op.spectral * diagonal_factor)
        self.op.residual(self.U, R)

    def _remesh(self, when: str, watch) -> dict:
        started = time.perf_counter()
        self.U, report = self.moving.remesh(self.U, gamma=self.free_stream.gamma)
        self._restart()
        self.refresh()
        seconds = time.perf_counter() - started
        self.timers.remesh_s += seconds
        errors = report.relative_error_after
        record = {"when": when, "cells": int(self.moving.mesh.n_cells),
                  "mass_error": float(errors[0]), "energy_error": float(errors[4]),
                  "momentum_error": float(np.max(np.abs(errors[1:4]))),
                  "points_outside": int(report.points_outside),
                  "volume_change_m3": round(report.volume_new_m3 - report.volume_old_m3, 3),
                  "min_quality_before": float(watch.now.min_quality),
                  "quality_limit": float(watch.quality_limit),
                  "wall_s": round(seconds, 3), "count": self.moving.remeshes,
                  "mirrored_y": bool(self.moving.raw.info.get("mirrored_y", False))}
        self.timers.remeshes.append(record)
        return record

    # -- outputs
    def loads(self, cm_world: dict[str, np.ndarray]) -> dict[str, dict[str, list[float]]]:
        """Whole-body loads (mirrors included) of every body with wall faces or left out as
        a mirror image (euler/loads.py), about the
        given CMs (world, m): {body: {"force": N, "moment": N m, "parts": {part: the
        same}}}, world frame; the bases' pressure as [cfd] base_pressure says."""
        loaded = loaded_bodies(self.mesh)
        points = {b: np.asarray(x, float) for b, x in cm_world.items() if b in loaded}
        pressure = loads_pressure(self.mesh, self.op.face_flux, self.free_stream,
                                  self.settings.loads.base_pressure)
        return integrate_loads(self.mesh, pressure, self.free_stream.pressure, points)

    def surface_pressure(self) -> dict[str, np.ndarray]:
        """The wall faces as a surface (see _faces), pressure from the solver's wall
        flux; also each triangle's body: body_index into body_names."""
        m = self.mesh
        wall = m.face_kind == WALL
        out = self._faces(wall, wall_pressure(m, self.op.face_flux))
        names = sorted({p.body for p in m.patches if p.kind == "wall"})
        body_of_patch = np.array([names.index(p.body) if p.kind == "wall" else -1 for p in m.patches])
        out["body_index"] = body_of_patch[m.face_patch[wall]].astype(np.int32)
        out["body_names"] = np.array(names)
        return mirror_surface(out, y_partners(m.images)) if self.reduced_in_y else out

    def slice_z0(self) -> dict[str, np.ndarray]:
        """The symmetry plane z = 0 (a half domain's symmetry_z faces) as a surface, with
        the owner cells' pressure."""
        m = self.mesh
        on = (m.face_kind == SYMMETRY) & (np.abs(m.face_normal[:, 2]) > 0.999)
        out = self._faces(on, self.op.W[m.face_owner, 4])
        return mirror_surface(out) if self.reduced_in_y else out

    @property
    def reduced_in_y(self) -> bool:
        """Whether the mesh is the half y >= 0 of the domain: the published fields are then
        completed by their mirror image (mirror_fields.py)."""
        return "y" in self.mesh.symmetry_planes

    def _faces(self, selected: np.ndarray, pressure: np.ndarray) -> dict[str, np.ndarray]:
        """The selected faces as a triangle surface at the current node positions:
        points_m (n, 3) world, triangles (m, 3) into them (ordered along the face normal,
        out of the fluid on walls), pressure_pa (n,) per point (the area-weighted mean of
        its triangles', for drawing) and triangle_pressure_pa (m,), the values the
        loads are made of."""
        faces = np.nonzero(selected)[0]
        corners = self.moving.ale.face_nodes[faces]
        used, triangles = np.unique(corners, return_inverse=True)
        triangles = triangles.reshape(-1, 3).astype(np.int32)
        weight = np.repeat(self.mesh.face_area[faces], 3)
        per_point = (np.bincount(triangles.ravel(), weight * np.repeat(pressure[faces], 3), len(used))
                     / np.bincount(triangles.ravel(), weight, len(used)))
        return {"points_m": np.ascontiguousarray(self.moving.ale.nodes[used]),
                "triangles": triangles, "pressure_pa": per_point,
                "triangle_pressure_pa": np.ascontiguousarray(pressure[faces])}
