"""VTK XML files, written with numpy alone: PolyData (.vtp), UnstructuredGrid (.vtu)
and the ParaView collection (.pvd) that makes a time series of them.

The format is Kitware's "VTK XML file formats" (VTK User's Guide, ch. 19): arrays
inline as `format="binary"`, i.e. base64 of an UInt64 byte count followed by the
little-endian values, one base64 stream per array (header_type="UInt64"), which every
VTK >= 6 and ParaView read. Doubles are written as they are, so a reader gets back
the recorded values bit for bit. String arrays (names) go in FieldData as ASCII
character codes, each string closed by 0, in an <Array> element, as VTK writes them.
"""

from __future__ import annotations

import base64
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

VTK_TYPES = {"f8": "Float64", "f4": "Float32", "i8": "Int64", "i4": "Int32", "i2": "Int16",
             "i1": "Int8", "u8": "UInt64", "u4": "UInt32", "u2": "UInt16", "u1": "UInt8"}
VTK_TETRA = 10


def _vtk_array(values: np.ndarray) -> np.ndarray:
    """Little-endian, C order, a type VTK has (bool -> UInt8, other ints -> Int64)."""
    values = np.asarray(values)
    if values.dtype.kind == "b":
        values = values.astype(np.uint8)
    elif values.dtype.kind in "iu" and values.dtype.str[1:] not in VTK_TYPES:
        values = values.astype(np.int64)
    elif values.dtype.kind == "f" and values.dtype.str[1:] not in VTK_TYPES:
        values = values.astype(np.float64)
    return np.ascontiguousarray(values, dtype=values.dtype.newbyteorder("<"))


def data_array(name: str, values: np.ndarray) -> str:
    """One <DataArray>: (n,) scalars or (n, k) with k components."""
    values = _vtk_array(values)
    if values.dtype.str[1:] not in VTK_TYPES:
        raise ValueError(f"array {name!r}: dtype {values.dtype} has no VTK type")
    components = 1 if values.ndim == 1 else int(np.prod(values.shape[1:]))
    raw = values.tobytes()
    payload = base64.b64encode(np.array([len(raw)], "<u8").tobytes() + raw).decode("ascii")
    return (f"<DataArray type=\"{VTK_TYPES[values.dtype.str[1:]]}\" Name={quoteattr(name)} "
            f"NumberOfComponents=\"{components}\" NumberOfTuples=\"{len(values)}\" "
            f"format=\"binary\">{payload}</DataArray>")


def string_array(name: str, strings: list[str]) -> str:
    codes = " ".join(" ".join(str(b) for b in s.encode("utf-8")) + " 0" for s in strings)
    return (f"<Array type=\"String\" Name={quoteattr(name)} NumberOfTuples=\"{len(strings)}\" "
            f"format=\"ascii\">{codes}</Array>")


@dataclass
class Attributes:
    """Named arrays on points, on cells, and for the whole data set (field data)."""

    point: dict[str, np.ndarray] = field(default_factory=dict)
    cell: dict[str, np.ndarray] = field(default_factory=dict)
    field: dict[str, np.ndarray | list[str]] = field(default_factory=dict)

    def xml(self) -> str:
        point = "".join(data_array(k, v) for k, v in self.point.items())
        cell = "".join(data_array(k, v) for k, v in self.cell.items())
        return f"<PointData>{point}</PointData><CellData>{cell}</CellData>"

    def field_xml(self) -> str:
        parts = [string_array(k, v) if isinstance(v, list) else data_array(k, np.atleast_1d(v))
                 for k, v in self.field.items()]
        return f"<FieldData>{''.join(parts)}</FieldData>" if parts else ""


def _document(kind: str, body: str) -> str:
    return ("<?xml version=\"1.0\"?>\n"
            f"<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\" "
            f"header_type=\"UInt64\"><{kind}>{body}</{kind}></VTKFile>\n")


def write_polydata(path: Path, points: np.ndarray, triangles: np.ndarray, attributes: Attributes) -> Path:
    """Triangles (m, 3) on points (n, 3) as a .vtp file."""
    points, triangles = np.asarray(points, np.float64), np.asarray(triangles, np.int64)
    offsets = 3 * np.arange(1, len(triangles) + 1, dtype=np.int64)
    piece = (f"<Piece NumberOfPoints=\"{len(points)}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
             f"NumberOfStrips=\"0\" NumberOfPolys=\"{len(triangles)}\">{attributes.xml()}"
             f"<Points>{data_array('Points', points)}</Points>"
             f"<Polys>{data_array('connectivity', triangles.reshape(-1))}"
             f"{data_array('offsets', offsets)}</Polys></Piece>")
    path.write_text(_document("PolyData", attributes.field_xml() + piece), encoding="ascii")
    return path


def write_tetrahedra(path: Path, points: np.ndarray, tets: np.ndarray, attributes: Attributes) -> Path:
    """Tetrahedra (m, 4) on points (n, 3) as a .vtu file."""
    points, tets = np.asarray(points, np.float64), np.asarray(tets, np.int64)
    offsets = 4 * np.arange(1, len(tets) + 1, dtype=np.int64)
    types = np.full(len(tets), VTK_TETRA, np.uint8)
    piece = (f"<Piece NumberOfPoints=\"{len(points)}\" NumberOfCells=\"{len(tets)}\">"
             f"{attributes.xml()}<Points>{data_array('Points', points)}</Points>"
             f"<Cells>{data_array('connectivity', tets.reshape(-1))}{data_array('offsets', offsets)}"
             f"{data_array('types', types)}</Cells></Piece>")
    path.write_text(_document("UnstructuredGrid", attributes.field_xml() + piece), encoding="ascii")
    return path


def write_collection(path: Path, entries: list[tuple[float, Path]]) -> Path:
    """A .pvd time series: (time s, file) per snapshot, file names relative to the .pvd."""
    rows = "".join(f"<DataSet timestep=\"{float(t)!r}\" group=\"\" part=\"0\" "
                   f"file={quoteattr(Path(f).relative_to(path.parent).as_posix())}/>"
                   for t, f in entries)
    path.write_text("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
                    f"byte_order=\"LittleEndian\"><Collection>{rows}</Collection></VTKFile>\n",
                    encoding="ascii")
    return path
