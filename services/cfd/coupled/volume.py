"""Volume snapshots: the flow in every cell as ParaView files (`[cfd] volume_every`).

At t0 and every N coupling steps the CFD writes the tetrahedra at the current node
positions with the cell-centred state as a VTK XML UnstructuredGrid, one file per
snapshot (a remesh changes the cells, so each file carries its own mesh), and
rewrites the ParaView time series after each one, so that a run that stops still
leaves a series that opens:

    RUN_DIR/cfd_volume.pvd                     the time series (open this one)
    RUN_DIR/cfd_volume/volume_000000.vtu, _000001.vtu, ...

CellData, from the conservative cell averages U = (ρ, ρu, ρv, ρw, E):
    density_kg_m3        ρ
    velocity_world_m_s   (u, v, w) = (ρu, ρv, ρw) / ρ, world frame
    pressure_pa          p = (γ − 1)(E − ρ|u|²/2)
    mach                 |u| / a, a = √(γ p / ρ) (the air's speed in the world frame)
    cp                   (p − p∞) / (½ ρ∞ |V∞|²) of the [flow] free stream
FieldData: TimeValue (s, ParaView's time), step (the coupling step, −1 at t0), remeshes
(how many the mesh has had). The writer is the one of `jettison export-vtk`
(jettison/tools/export_vtk/vtkxml.py).

The run directory is $JETTISON_RUN_DIR, which `jettison run` sets for the services it
starts; a CFD started otherwise (by hand, under docker) writes into its current
directory and says so in its log.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from jettison.interface import checkpoint
from jettison.tools.export_vtk.vtkxml import Attributes, write_collection, write_tetrahedra

from ..euler.gas import FreeStream

log = logging.getLogger("jettison.cfd")
SERIES = "cfd_volume"


def cell_fields(U: np.ndarray, free: FreeStream) -> dict[str, np.ndarray]:
    """The snapshot's cell arrays from conservative cell averages U (M, 5)."""
    rho = U[:, 0]
    velocity = U[:, 1:4] / rho[:, None]
    speed_sq = np.einsum("ij,ij->i", velocity, velocity)
    pressure = (free.gamma - 1.0) * (U[:, 4] - 0.5 * rho * speed_sq)
    mach = np.sqrt(speed_sq / (free.gamma * pressure / rho))
    cp = (pressure - free.pressure) / free.dynamic_pressure
    return {"density_kg_m3": rho.copy(), "velocity_world_m_s": velocity, "pressure_pa": pressure,
            "mach": mach, "cp": cp}


def run_directory() -> Path:
    """$JETTISON_RUN_DIR, else the current directory (named in the log)."""
    given = checkpoint.run_dir()
    if given is not None:
        return given
    here = Path.cwd()
    log.info("cfd: %s is not set; volume snapshots go to the current directory %s",
             checkpoint.RUN_DIR_ENV, here)
    return here


class VolumeSeries:
    """Writes the snapshots and keeps the .pvd in step with them."""

    def __init__(self, run_dir: Path, every: int):
        self.every = every
        self.pvd = run_dir / f"{SERIES}.pvd"
        self.folder = run_dir / SERIES
        self.entries: list[tuple[float, Path]] = []

    def due(self, steps_done: int) -> bool:
        """After `steps_done` coupling steps (the t0 snapshot is written unasked)."""
        return self.every > 0 and steps_done % self.every == 0

    def write(self, t: float, step: int, nodes: np.ndarray, tets: np.ndarray, U: np.ndarray,
              free: FreeStream, remeshes: int) -> Path:
        self.folder.mkdir(parents=True, exist_ok=True)
        attributes = Attributes(cell=cell_fields(U, free), field={
            "TimeValue": np.array([float(t)]), "step": np.array([step], np.int64),
            "remeshes": np.array([remeshes], np.int64)})
        path = write_tetrahedra(self.folder / f"volume_{len(self.entries):06d}.vtu", nodes, tets, attributes)
        self.entries.append((float(t), path))
        write_collection(self.pvd, self.entries)
        log.info("cfd: volume snapshot %s (t = %.6g s, %d cells)", path, t, len(tets))
        return path
