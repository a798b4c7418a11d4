"""`jettison export-vtk RUN.mcap DIR`: the run's flow fields as ParaView files.

Every `field/<source>/<name>` message with points and triangles (the CFD's
`surface_pressure` on the walls and `slice_z0` in the symmetry plane) becomes one VTK
PolyData file per snapshot, DIR/<source>_<name>/<name>_<k>.vtp (the mesh changes at
remeshes, so each snapshot carries its own points and triangles), and one time
series per field, DIR/<source>_<name>.pvd, that ParaView opens as one animated source.
Arrays (the message's own, values exactly as recorded):
  points     points_m (n, 3), m, world
  PointData  pressure_pa (n,) and Cp = (p − p∞) / q∞ of it as `cp` (the scenario's
             [flow] free stream, report/fields.py); any other array of length n
  CellData   triangle_pressure_pa (m,) and its `triangle_cp`, body_index (m,) into
             body_names; any other array of length m
  FieldData  TimeValue (s, ParaView's time), step, body_names (strings)
A field without points or triangles is named in the result's notes and left out.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..progress import Progress
from ..report.fields import POINT_WORDS, find_array, free_stream_pressures
from ..runfile import check_readable, iter_decoded, read_scenario, total_messages
from .vtkxml import Attributes, write_collection, write_polydata

READ = ("field/**",)


@dataclass
class VtkExport:
    out_dir: Path
    series: dict[str, Path] = field(default_factory=dict)  # field/<source>/<name> -> .pvd
    snapshots: dict[str, list[Path]] = field(default_factory=dict)  # same key -> .vtp files
    notes: list[str] = field(default_factory=list)


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text)


def field_attributes(message: dict, n_points: int, n_cells: int, free) -> Attributes:
    """Each array on the points, on the triangles or for the whole snapshot by its length;
    Cp beside every pressure."""
    out = Attributes(field={"TimeValue": np.array([float(message["t"])]),
                            "step": np.array([int(message["step"])], np.int64)})
    for name, value in sorted(message["arrays"].items()):
        value = np.asarray(value)
        if value.dtype.kind in "USO":
            out.field[name] = [str(v) for v in value.reshape(-1)]
        elif value.ndim >= 1 and len(value) == n_points and name not in out.point:
            out.point[name] = value
        elif value.ndim >= 1 and len(value) == n_cells:
            out.cell[name] = value
        else:
            out.field[name] = value.reshape(-1)
    if free is not None:
        for group in (out.point, out.cell):
            for name in [k for k in group if "pressure" in k and group[k].ndim == 1]:
                group[name.replace("pressure_pa", "cp").replace("pressure", "cp")] = free.cp(group[name])
    return out


def _geometry(arrays: dict) -> tuple[str, str] | None:
    point_key = find_array(arrays, POINT_WORDS)
    ints = {k: v for k, v in arrays.items() if np.asarray(v).dtype.kind in "iu"}
    tri_key = find_array(ints, ("tri",))
    if point_key is None or tri_key is None:
        return None
    return point_key, tri_key


def export_vtk(path: str | Path, out_dir: str | Path, show_progress: bool = False) -> VtkExport:
    path = check_readable(path)
    free = free_stream_pressures(read_scenario(path))
    result = VtkExport(Path(out_dir))
    result.out_dir.mkdir(parents=True, exist_ok=True)
    times: dict[str, list[tuple[float, Path]]] = {}
    progress = Progress("export-vtk", total_messages(path, READ), show_progress)
    for n, (suffix, message) in enumerate(iter_decoded(path, READ), start=1):
        progress.update(n)
        arrays = {k: np.asarray(v) for k, v in message["arrays"].items()}
        geometry = _geometry(arrays)
        if geometry is None:
            result.notes.append(f"{suffix} step {message['step']}: no points and triangles "
                                f"(arrays {sorted(arrays)}), left out")
            continue
        stem = _slug(f"{message['source']}_{message['name']}")
        folder = result.out_dir / stem
        folder.mkdir(exist_ok=True)
        points, triangles = arrays.pop(geometry[0]), arrays.pop(geometry[1])
        attributes = field_attributes({**message, "arrays": arrays}, len(points), len(triangles), free)
        snapshot = write_polydata(folder / f"{_slug(message['name'])}_{len(times.get(suffix, [])):06d}.vtp",
                                  points, triangles, attributes)
        times.setdefault(suffix, []).append((float(message["t"]), snapshot))
        result.snapshots.setdefault(suffix, []).append(snapshot)
    progress.close()
    for suffix, entries in times.items():
        source, name = suffix.split("/", 2)[1:]
        result.series[suffix] = write_collection(result.out_dir / f"{_slug(f'{source}_{name}')}.pvd", entries)
    if not times:
        result.notes.append("no field/* message with points and triangles in this run")
    return result


def cmd_export_vtk(args) -> int:
    result = export_vtk(args.mcap, args.out, show_progress=not args.quiet)
    for note in result.notes:
        print(f"  left out: {note}")
    for suffix, pvd in result.series.items():
        print(f"{suffix}: {pvd} ({len(result.snapshots[suffix])} snapshots)")
    return 0


def add_cli(subparsers) -> None:
    p = subparsers.add_parser("export-vtk", help="write the run's flow fields (field/*) as ParaView "
                                                 "files: one .vtp per snapshot, a .pvd time series")
    p.add_argument("mcap", help="the run's MCAP file")
    p.add_argument("out", help="output folder")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=cmd_export_vtk)
