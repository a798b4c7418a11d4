"""The moving mesh through a run: deform each coupling step, watch, and remesh when asked.

Per coupling step t^n -> t^{n+1} (poses from the dynamics, dict body -> (CM position
world (3,) m, quaternion (w, x, y, z) scalar first)):
    step = moving.advance(poses_next, dt, scheme)
      - REMESH_BEFORE: nothing was advanced; call moving.remesh(U) (at the poses of
        t^n), restart the solver on moving.mesh, then advance again.
      - otherwise step.ale holds the t^{n+1} geometry, V^{n+1} and face_vgn for the
        solver's step; after the step, if step.decision is REMESH_AFTER, call
        moving.remesh(U^{n+1}) (at the poses of t^{n+1}) and restart the solver.
A remesh regenerates the mesh at the current poses (they become the new reference
poses of the deformation), in a far-field box that holds the previous one (the
mesher's `enclose`; the box grows as the bodies drift, mesh/farfield.py), transfers U
conservatively (remesh/transfer.py; what the grown box adds is filled from the
nearest old cell and counted as added, not conserved) and starts a new ALE history
(first step BDF1).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import CfdInputError
from ..mesh.farfield import FarField
from ..mesh.finite_volume import FVMesh, build_fv_mesh
from ..mesh.raw import RawMesh
from ..remesh.transfer import TransferReport, transfer_solution
from .deform import BlendingRadii, RigidBlendDeformation
from .gcl import AleGeometry, AleStep
from .geometry import moved_fv_mesh
from .rigid import RigidMotion
from .watch import Decision, QualityWatch, WatchReport, WatchSettings

Poses = dict[str, tuple[np.ndarray, np.ndarray]]


@dataclass
class MotionStep:
    decision: Decision
    watch: WatchReport
    ale: AleStep | None  # None when decision is REMESH_BEFORE


class MovingMesh:
    """One run's mesh: `mesher(poses, enclose) -> RawMesh` makes a mesh with the bodies at
    `poses` in a far-field box that holds `enclose` (None at the start; at a remesh the
    current mesh's box, FarField, when its info records one), e.g.
    lambda p, box: generate_mesh(scenario, preset, p, box). Bodies missing from the initial
    poses stay where the mesher puts them by default (their t = 0 poses) for the whole
    run; a body missing from a later step's poses keeps its last pose."""

    def __init__(self, mesher: Callable[[Poses], RawMesh], poses: Poses,
                 radii: BlendingRadii | None = None, watch: WatchSettings | None = None,
                 flux_geometry: str = "end", sweep_blocks: int = 1):
        self.mesher = mesher
        self.sweep_blocks = sweep_blocks  # the cells' numbering (mesh/cell_order.py)
        self.radii = radii
        self.watch_settings = watch
        self.flux_geometry = flux_geometry
        self.remeshes = 0
        self._start(mesher(dict(poses), None), dict(poses))

    def __getstate__(self) -> dict:
        """A checkpoint pickles the mesh, not the mesher (a closure): set it again after."""
        return {k: v for k, v in self.__dict__.items() if k != "mesher"}

    def _start(self, raw: RawMesh, poses: Poses) -> None:
        self.raw = raw
        self.reference_poses = {k: _pose(v) for k, v in poses.items()}
        self.poses = dict(self.reference_poses)
        # As (re)generated; the solver restarts on it. (A checkpoint older than sweep_blocks
        # has no such attribute: its meshes were numbered as one block.)
        self.mesh: FVMesh = build_fv_mesh(raw, sweep_blocks=getattr(self, "sweep_blocks", 1))
        self.deformation = RigidBlendDeformation(raw, self.radii)
        self.watch = QualityWatch(raw.nodes, raw.tets, self.watch_settings)
        self.ale = AleGeometry(self.mesh, self.flux_geometry)

    def motions(self, poses: Poses) -> dict[str, RigidMotion]:
        out = {}
        for name, pose in poses.items():
            if name not in self.reference_poses:
                raise CfdInputError(f"pose of body {name!r} given, but the mesh was made without "
                                    f"its pose; give every moving body's pose from the start")
            if name in self.deformation.body_names:
                out[name] = RigidMotion.from_poses(self.reference_poses[name], _pose(pose))
        return out

    def advance(self, poses_next: Poses, dt: float, scheme: str = "bdf2") -> MotionStep:
        """Deform to the poses of t^{n+1}, watch, and (unless refused) the ALE geometry."""
        poses = {**self.poses, **{k: _pose(v) for k, v in poses_next.items()}}
        nodes = self.deformation.node_positions(self.motions(poses))
        report = self.watch.check(nodes)
        if report.decision is Decision.REMESH_BEFORE:
            return MotionStep(report.decision, report, None)
        step = self.ale.advance(nodes, dt, scheme)
        self.poses = poses
        return MotionStep(report.decision, report, step)

    def remesh(self, U: np.ndarray, **transfer_options) -> tuple[np.ndarray, TransferReport]:
        """New mesh at the current poses; U (cell averages on the current mesh) transferred."""
        # The current mesh in the solver's cell order (build_fv_mesh would renumber the
        # cells by their moved centroids): the tracked mesh's geometry at the current nodes.
        old = moved_fv_mesh(self.mesh, self.ale.nodes, self.ale.face_nodes)
        old_box = self.farfield
        self._start(self.mesher(dict(self.poses), old_box), self.poses)
        self.remeshes += 1
        return transfer_solution(old, U, self.mesh, old_domain=old_box, **transfer_options)

    @property
    def farfield(self) -> FarField | None:
        """The current mesh's far-field box, if its mesher recorded one."""
        info = self.raw.info.get("farfield")
        return FarField.from_info(info) if info else None


def _pose(pose) -> tuple[np.ndarray, np.ndarray]:
    cm, q = pose
    cm, q = np.asarray(cm, float), np.asarray(q, float)
    if cm.shape != (3,) or q.shape != (4,):
        raise CfdInputError(f"a pose is (CM position world (3,), quaternion (w, x, y, z) (4,)), got {pose!r}")
    return cm, q
