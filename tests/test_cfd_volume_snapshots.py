"""[cfd] volume_every: the CFD writes the flow in the cells as ParaView files.

The tiny coupled case (tests/data/cfd_coupled_tiny.toml: the standard case, draft mesh,
five steps of 1 ms through the whole bus) with volume_every = 2: snapshots at t0 and
after steps 2 and 4, into the run directory that `jettison run` names
($JETTISON_RUN_DIR). Read back with Kitware's own reader (vtkXMLUnstructuredGridReader)
and checked against the mesh made again here, the free stream computed here from [flow],
and the run's recorded symmetry-plane pressures.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from jettison.interface.mcap_reader import read_messages
from jettison.launcher import Launcher
from jettison.scenario import load_scenario

TINY = Path(__file__).parent / "data" / "cfd_coupled_tiny.toml"
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("volume")
    scenario = folder / "volume.toml"
    scenario.write_text(f'extends = "{TINY}"\n[cfd]\nvolume_every = 2\n')
    result = Launcher(scenario, folder / "run", show_progress=False).run()
    assert result.status == "completed", result.error
    return result.run_dir, load_scenario(scenario)


def _read(path: Path) -> dict:
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    grid = reader.GetOutput()
    cells = grid.GetCells()
    out = {"points": vtk_to_numpy(grid.GetPoints().GetData()),
           "tets": vtk_to_numpy(cells.GetConnectivityArray()).reshape(-1, 4),
           "offsets": vtk_to_numpy(cells.GetOffsetsArray()),
           "types": {grid.GetCellType(i) for i in range(grid.GetNumberOfCells())}}
    cell_data, field_data = grid.GetCellData(), grid.GetFieldData()
    for i in range(cell_data.GetNumberOfArrays()):
        out[cell_data.GetArrayName(i)] = vtk_to_numpy(cell_data.GetArray(i))
    for i in range(field_data.GetNumberOfArrays()):
        out[field_data.GetArrayName(i)] = vtk_to_numpy(field_data.GetArray(i))
    return out


@pytest.fixture(scope="module")
def snapshots(run):
    run_dir, _ = run
    series = ET.parse(run_dir / "cfd_volume.pvd").getroot().find("Collection")
    entries = [(float(d.get("timestep")), run_dir / d.get("file")) for d in series]
    return entries, [_read(path) for _t, path in entries]


@pytest.fixture(scope="module")
def t0_mesh(run):
    """The t0 mesh made again here, as the CFD made it (same scenario, same poses)."""
    from jettison.services.cfd.mesh.generate import generate_mesh
    from jettison.services.cfd.motion.moving_mesh import MovingMesh
    from jettison.services.cfd.participant import initial_poses
    from jettison.services.cfd.settings import CfdSettings

    _, scenario = run
    settings = CfdSettings.from_scenario(scenario)
    preset = settings.mesh.preset
    return MovingMesh(lambda p, box: generate_mesh(scenario, preset, p, box), initial_poses(scenario),
                      sweep_blocks=settings.steady.sweep_blocks)  # the cells numbered as the CFD numbers them


def _free_stream(flow: dict) -> tuple[float, np.ndarray, float]:
    """ρ∞ = p / (R T), V∞ = M √(γ R T) along the flow's direction: from [flow] itself."""
    rho = flow["pressure"] / (flow["gas_constant"] * flow["temperature"])
    speed = flow["mach"] * np.sqrt(flow["gamma"] * flow["gas_constant"] * flow["temperature"])
    direction = np.asarray(flow["direction_world"], float)
    return rho, speed * direction / np.linalg.norm(direction), flow["pressure"]


def test_snapshots_at_t0_and_every_second_step(snapshots):
    """t0 (the initial stage, step −1) and after steps 2 and 4 of the five (steps 1 and 3
    on the bus, 0-based), each file named in the series at its time; every cell a tetrahedron."""
    entries, data = snapshots
    assert [t for t, _p in entries] == pytest.approx([0.0, 0.002, 0.004], abs=1e-15)
    assert [p.name for _t, p in entries] == [f"volume_{k:06d}.vtu" for k in range(3)]
    assert [int(d["step"][0]) for d in data] == [-1, 1, 3]
    assert [float(d["TimeValue"][0]) for d in data] == [t for t, _p in entries]
    for d in data:
        assert d["types"] == {10}  # VTK_TETRA
        np.testing.assert_array_equal(d["offsets"], 4 * np.arange(len(d["tets"]) + 1))


def test_cells_and_nodes_are_the_mesh_at_each_snapshot(run, snapshots, t0_mesh):
    """Reference: the t0 mesh made again here: the same cells (count and node indices)
    and, at t0, the same node positions exactly; at the later snapshots the nodes where
    the mesh's deformation puts them for the poses recorded at that step (state/*), to
    1e-9 m. No remesh in five steps (the files say so), so the cells stay the same."""
    run_dir, _ = run
    _entries, data = snapshots
    fv = t0_mesh.mesh
    states = {}
    for rec in read_messages(run_dir / "run.mcap", ["state/*"]):
        m = rec.message
        states.setdefault(m["step"], {})[m["body"]] = (np.asarray(m["position_world"]),
                                                       np.asarray(m["orientation_wxyz"]))
    n_nodes = len(fv.nodes)
    for d in data:
        assert int(d["remeshes"][0]) == 0
        points, tets = _meshed_part(d, fv)
        np.testing.assert_array_equal(tets, fv.tets)
        step = int(d["step"][0])
        if step < 0:
            np.testing.assert_array_equal(points, _on_the_plane(fv.nodes))
        else:
            poses = {**t0_mesh.reference_poses, **states[step]}
            expected = t0_mesh.deformation.node_positions(t0_mesh.motions(poses))
            np.testing.assert_allclose(points, expected, rtol=0, atol=1e-9)
            assert np.abs(points - fv.nodes).max() > 1e-9  # the bodies did move
        # The quarter domain's snapshot is completed by the mirror image about y = 0:
        # each node's image, each cell's with two nodes swapped (positive volume).
        np.testing.assert_array_equal(d["points"][n_nodes:], points * [1.0, -1.0, 1.0])
        np.testing.assert_array_equal(d["tets"][fv.n_cells:], tets[:, [1, 0, 2, 3]] + n_nodes)
        velocity = d["velocity_world_m_s"]
        np.testing.assert_array_equal(velocity[fv.n_cells:], velocity[:fv.n_cells] * [1.0, -1.0, 1.0])


def _on_the_plane(nodes: np.ndarray) -> np.ndarray:
    """The nodes gmsh put at |y| ~ 1e-16 on the plane y = 0 exactly on it, as the
    snapshot's mirror completion puts them (and the half domain's mirrored mesh has them)."""
    out = nodes.copy()
    out[np.abs(out[:, 1]) <= 1e-9, 1] = 0.0
    return out


def _meshed_part(snapshot: dict, fv) -> tuple[np.ndarray, np.ndarray]:
    """The snapshot's nodes and cells of the meshed domain (the quarter y >= 0, z >= 0 of
    the standard case): they come first, and the mirror images double them."""
    assert fv.symmetry_planes == ("y", "z")
    assert len(snapshot["tets"]) == 2 * fv.n_cells and len(snapshot["points"]) == 2 * len(fv.nodes)
    return snapshot["points"][:len(fv.nodes)], snapshot["tets"][:fv.n_cells]


def test_free_stream_ahead_of_the_bow_shock_and_the_definitions_per_cell(run, snapshots):
    """Reference: [flow] (ρ∞ = p∞ / (R T∞), V∞ = M∞ a∞). Ahead of the bow shock the
    supersonic free stream is undisturbed: every cell whose nodes all lie more than 1 m
    ahead of the foremost nose (the shock stands off it by centimetres) keeps ρ∞, p∞, V∞,
    Mach 1.6 and Cp 0. Not to round-off: the upwind flux of a face whose normal Mach
    number is subsonic (a face along the flow) carries a little of the downstream state
    upstream, and the t0 flow is converged to 4 orders; on this mesh that leaves 2e-11
    of p∞ at 1 m and 4e-10 at 0.5 m ahead, hence 1e-9. In every cell, to round-off,
    Cp = (p − p∞)/(½ ρ∞ |V∞|²) and Mach = |v| / √(γ p / ρ); and Cp between vacuum and
    the free stream's isentropic stagnation."""
    _, scenario = run
    flow = scenario["flow"]
    rho_inf, v_inf, p_inf = _free_stream(flow)
    q_inf = 0.5 * rho_inf * float(v_inf @ v_inf)
    gamma = flow["gamma"]
    nose_x = min(b["shape"]["nose_world"][0] for b in scenario["bodies"].values())
    for d in snapshots[1]:
        rho, v, p = d["density_kg_m3"], d["velocity_world_m_s"], d["pressure_pa"]
        np.testing.assert_allclose(d["cp"], (p - p_inf) / q_inf, rtol=0, atol=1e-12)
        np.testing.assert_allclose(d["mach"], np.linalg.norm(v, axis=1) / np.sqrt(gamma * p / rho),
                                   rtol=1e-12)
        ahead = d["points"][d["tets"]][:, :, 0].max(axis=1) < nose_x - 1.0
        assert ahead.sum() >= 20, ahead.sum()  # the draft mesh's far field is 1.9 m ahead
        np.testing.assert_allclose(rho[ahead], rho_inf, rtol=1e-9)
        np.testing.assert_allclose(p[ahead], p_inf, rtol=1e-9)
        np.testing.assert_allclose(v[ahead], np.broadcast_to(v_inf, v[ahead].shape), rtol=0,
                                   atol=1e-9 * np.linalg.norm(v_inf))
        np.testing.assert_allclose(d["mach"][ahead], flow["mach"], rtol=1e-9)
        np.testing.assert_allclose(d["cp"][ahead], 0.0, atol=1e-9)
        # Disturbed near the bodies, within what any flow can reach: above vacuum (p = 0)
        # and below the isentropic stagnation of the free stream, p0 = p∞ (1 + (γ−1)/2 M²)^(γ/(γ−1)).
        p_total = p_inf * (1.0 + 0.5 * (gamma - 1.0) * flow["mach"] ** 2) ** (gamma / (gamma - 1.0))
        assert -p_inf / q_inf < d["cp"].min() < -0.1 and 0.1 < d["cp"].max() < (p_total - p_inf) / q_inf


def test_t0_pressures_are_the_recorded_symmetry_plane_pressures(run, snapshots, t0_mesh):
    """A second path to the same numbers: at t0 the run recorded slice_z0 on the bus, the
    pressure of each symmetry-plane face's owner cell (from the solver's own primitive
    conversion); the snapshot's cell pressures at those owners agree to round-off."""
    from jettison.services.cfd.mesh.finite_volume import SYMMETRY

    run_dir, _ = run
    fv = t0_mesh.mesh
    slices = [r.message for r in read_messages(run_dir / "run.mcap", ["field/cfd/slice_z0"])]
    t0 = next(m for m in slices if m["step"] == -1)
    faces = np.nonzero((fv.face_kind == SYMMETRY) & (np.abs(fv.face_normal[:, 2]) > 0.999))[0]
    pressure = snapshots[1][0]["pressure_pa"]
    recorded = np.asarray(t0["arrays"]["triangle_pressure_pa"])
    assert len(recorded) == 2 * len(faces)  # and their mirror images about y = 0
    np.testing.assert_allclose(pressure[fv.face_owner[faces]], recorded[:len(faces)], rtol=1e-12)
    np.testing.assert_array_equal(recorded[len(faces):], recorded[:len(faces)])
