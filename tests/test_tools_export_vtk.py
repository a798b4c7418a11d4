"""`jettison export-vtk`: the flow fields as ParaView files, read back with VTK itself.

The files are written by our own XML writer (numpy + base64); the reference reader
is Kitware's (the `vtk` package, vtkXMLPolyDataReader), so the test checks the
format, not our reading of it. The run is written by the recorder's code with Field
messages shaped as the CFD publishes them (services/cfd/coupled/flow.py: points_m,
triangles, pressure_pa per point, triangle_pressure_pa and body_index per triangle,
body_names), across a remesh (the point and triangle counts change).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from tools_runs import still_state, write_run
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader  # the reader alone: no rendering libraries

from jettison.cli import main
from jettison.tools.export_vtk import export_vtk

FLOW = {"mach": 1.6, "pressure": 4728.9, "temperature": 217.65, "gamma": 1.4, "gas_constant": 287.053}


def _surface(rng, n_points: int, n_triangles: int) -> dict:
    return {"points_m": rng.normal(size=(n_points, 3)) * 5.0,
            "triangles": rng.integers(0, n_points, size=(n_triangles, 3)).astype(np.int32),
            "pressure_pa": 4728.9 + rng.normal(size=n_points) * 1e3,
            "triangle_pressure_pa": 4728.9 + rng.normal(size=n_triangles) * 1e3,
            "body_index": rng.integers(0, 3, size=n_triangles).astype(np.int32),
            "body_names": np.array(["booster_left", "booster_right", "core"])}


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """Three surface snapshots (the mesh changes after the first: a remesh), two slices,
    and one field without triangles."""
    rng = np.random.default_rng(7)
    scenario = {"run": {"name": "vtk", "reference_body": None}, "flow": FLOW,
                "bodies": {"b": {"cm_world": [0, 0, 0], "orientation_wxyz": [1, 0, 0, 0]}}}
    msgs, fields = [], []
    for step, t, n, m in ((-1, 0.0, 40, 60), (1, 0.002, 44, 70), (3, 0.004, 44, 70)):
        msgs.append(("state/b", "jettison.BodyState", step, t, still_state("b", [t, 0, 0])))
        surface = _surface(rng, n, m)
        fields.append(("field/cfd/surface_pressure", t, step, surface))
        msgs.append(("field/cfd/surface_pressure", "jettison.Field", step, t, {
            "source": "cfd", "name": "surface_pressure", "kind": "surface_pressure", "arrays": surface}))
        if step != 1:
            plane = {k: v for k, v in _surface(rng, n + 5, m + 3).items()
                     if k not in ("body_index", "body_names")}
            fields.append(("field/cfd/slice_z0", t, step, plane))
            msgs.append(("field/cfd/slice_z0", "jettison.Field", step, t, {
                "source": "cfd", "name": "slice_z0", "kind": "slice", "arrays": plane}))
    msgs.append(("field/cfd/probe", "jettison.Field", 3, 0.004, {
        "source": "cfd", "name": "probe", "kind": "line", "arrays": {"pressure_pa": np.ones(4)}}))
    path = write_run(tmp_path_factory.mktemp("vtk-run") / "run.mcap", scenario, msgs)
    return path, fields


def _read(path):
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    assert reader.GetErrorCode() == 0, path
    return reader.GetOutput()


def _triangles(poly) -> np.ndarray:
    polys = poly.GetPolys()
    offsets = vtk_to_numpy(polys.GetOffsetsArray())
    assert np.all(np.diff(offsets) == 3)
    return vtk_to_numpy(polys.GetConnectivityArray()).reshape(-1, 3)


def test_every_snapshot_reads_back_equal_to_the_mcap(recorded, tmp_path):
    """Points, triangles, pressures per point and per triangle, body index and names and
    the time read back through VTK equal the recorded arrays exactly (doubles written
    as they are); Cp = (p − p∞) / q∞ with q∞ = γ p∞ M² / 2 (the ideal-gas identity) to
    1e-12. One .vtp per snapshot (the point count changes across the remesh)."""
    path, fields = recorded
    result = export_vtk(path, tmp_path)
    q_inf = 0.5 * FLOW["gamma"] * FLOW["pressure"] * FLOW["mach"] ** 2
    files = {k: list(v) for k, v in result.snapshots.items()}
    assert {k: len(v) for k, v in files.items()} == {"field/cfd/surface_pressure": 3,
                                                     "field/cfd/slice_z0": 2}
    for suffix, t, step, arrays in fields:
        poly = _read(files[suffix].pop(0))
        np.testing.assert_array_equal(vtk_to_numpy(poly.GetPoints().GetData()), arrays["points_m"])
        np.testing.assert_array_equal(_triangles(poly), arrays["triangles"])
        point, cell, whole = poly.GetPointData(), poly.GetCellData(), poly.GetFieldData()
        np.testing.assert_array_equal(vtk_to_numpy(point.GetArray("pressure_pa")), arrays["pressure_pa"])
        np.testing.assert_array_equal(vtk_to_numpy(cell.GetArray("triangle_pressure_pa")),
                                      arrays["triangle_pressure_pa"])
        np.testing.assert_allclose(vtk_to_numpy(point.GetArray("cp")),
                                   (arrays["pressure_pa"] - FLOW["pressure"]) / q_inf, rtol=1e-12)
        np.testing.assert_allclose(vtk_to_numpy(cell.GetArray("triangle_cp")),
                                   (arrays["triangle_pressure_pa"] - FLOW["pressure"]) / q_inf, rtol=1e-12)
        assert whole.GetArray("TimeValue").GetValue(0) == t and whole.GetArray("step").GetValue(0) == step
        if "body_index" in arrays:
            np.testing.assert_array_equal(vtk_to_numpy(cell.GetArray("body_index")), arrays["body_index"])
            names = whole.GetAbstractArray("body_names")
            assert [names.GetValue(i) for i in range(names.GetNumberOfValues())] == \
                list(arrays["body_names"])
    assert any("field/cfd/probe" in n and "no points and triangles" in n for n in result.notes)


def test_time_series_lists_the_snapshots_in_time_order(recorded, tmp_path):
    """The .pvd names each snapshot file (relative to it, existing) with its time, in the
    recorded order: what ParaView animates."""
    path, fields = recorded
    result = export_vtk(path, tmp_path)
    pvd = result.series["field/cfd/surface_pressure"]
    assert pvd == tmp_path / "cfd_surface_pressure.pvd"
    root = ET.parse(pvd).getroot()
    assert root.get("type") == "Collection"
    rows = [(float(d.get("timestep")), pvd.parent / d.get("file")) for d in root.iter("DataSet")]
    assert [t for t, _f in rows] == [t for s, t, _n, _a in fields if s == "field/cfd/surface_pressure"]
    assert [f for _t, f in rows] == result.snapshots["field/cfd/surface_pressure"]
    assert all(f.is_file() for _t, f in rows)


def test_command_line(recorded, tmp_path, capsys):
    path, _fields = recorded
    assert main(["export-vtk", str(path), str(tmp_path / "out"), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "cfd_surface_pressure.pvd (3 snapshots)" in out and "left out" in out
