"""Loads on a quarter domain: a body beside a symmetry plane is not mirrored into itself.

Reference (a second method): the half domain (`symmetry = ["z"]`) meshes both boosters
and mirrors none of them about y. At a pose that is mirror symmetric about y = 0 but
where no booster touches y = 0 (each yawed 5 deg nose out about its CM, 1 m aft and
0.5 m out), the quarter domain (`["y", "z"]`) must give the right booster the half
domain's load within the two meshes' discretisation difference, and the left booster
exactly the mirror image of the right's (its mesh is the right's, mirrored).
Before the fix the quarter domain added each booster's own y-mirror: Fy = 0 and Fx
doubled (issue: "CFD loads you can quote", part 2).
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from jettison.scenario import load_scenario
from jettison.services.cfd.euler.gas import free_stream_from_flow
from jettison.services.cfd.euler.loads import integrate_loads, loaded_bodies, wall_pressure
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.generate import generate_mesh
from jettison.services.cfd.settings import OperatorSettings, SteadySettings
from jettison.services.cfd.time.steady import SteadySolver

STANDARD = Path(__file__).resolve().parents[1] / "config" / "standard.toml"
YAW = np.radians(5.0)
# First order on the draft mesh converges in a few hundred iterations; both domains
# use the same discretisation, so their difference is the meshes' alone.
OPERATOR = OperatorSettings(order=1)
STEADY = SteadySettings(iterations=600, residual_drop=4.0, cfl=50.0)


def displaced_poses(scenario: dict) -> dict:
    """Each booster 1 m aft, 0.5 m out, yawed 5 deg nose out about its CM; mirrored."""
    poses = {}
    for name, side in (("booster_right", 1.0), ("booster_left", -1.0)):
        cm = np.asarray(scenario["bodies"][name]["cm_world"], float) + [1.0, 0.5 * side, 0.0]
        half = -0.5 * side * YAW  # the nose is upstream (-x of the CM): -5 deg about z turns it out
        poses[name] = (cm, np.array([np.cos(half), 0.0, 0.0, np.sin(half)]))
    return poses


def steady_loads(planes: list[str]) -> dict:
    scenario = copy.deepcopy(load_scenario(STANDARD))
    scenario["cfd"]["symmetry"] = planes
    poses = displaced_poses(scenario)
    raw = generate_mesh(scenario, "draft", poses)
    free_stream = free_stream_from_flow(scenario["flow"])
    mesh = build_fv_mesh(raw, order_along=free_stream.velocity_world)
    op = SpatialOperator(mesh, free_stream, OPERATOR)
    U = np.tile(free_stream.conservative(), (mesh.n_cells, 1))
    result = SteadySolver(op, STEADY).solve(U)
    assert result.residual_drop >= STEADY.residual_drop
    op.residual(U, np.zeros_like(U))  # face fluxes of the converged U
    cms = {name: pose[0] for name, pose in poses.items()}
    cms["core"] = np.asarray(scenario["bodies"]["core"]["cm_world"], float)
    assert loaded_bodies(mesh) == set(cms)
    loads = integrate_loads(mesh, wall_pressure(mesh, op.face_flux), free_stream.pressure, cms)
    return {body: {k: np.array(v) for k, v in load.items()} for body, load in loads.items()}


@pytest.fixture(scope="module")
def half_and_quarter():
    return steady_loads(["z"]), steady_loads(["y", "z"])


def test_quarter_domain_matches_the_half_domain_for_a_body_beside_the_plane(half_and_quarter):
    half, quarter = half_and_quarter
    right_half, right_quarter = half["booster_right"], quarter["booster_right"]
    scale = np.linalg.norm(right_half["force"])
    # The side force is a large part of the load at 5 deg of yaw: a real check.
    assert abs(right_half["force"][1]) > 0.1 * scale
    # Two meshes of the same geometry: their first-order loads differ by the
    # discretisation. Measured (draft, first order, 4 orders): Fx 0.8 %, Fy 2.0 %, Mz 2.5 %;
    # the half domain's own left/right mismatch (its mesh is not y-symmetric) is 4 % in
    # force. The old defect gave Fy = 0 and Fx doubled.
    assert np.allclose(right_quarter["force"], right_half["force"], atol=0.05 * scale, rtol=0.0)
    moment_scale = np.linalg.norm(right_half["moment"])
    assert abs(right_quarter["moment"][2] - right_half["moment"][2]) < 0.06 * moment_scale


def test_the_left_out_booster_gets_the_mirror_image_of_its_partner(half_and_quarter):
    half, quarter = half_and_quarter
    flip = np.array([1.0, -1.0, 1.0])
    right, left = quarter["booster_right"], quarter["booster_left"]
    scale = np.linalg.norm(right["force"])
    # Exact on the quarter domain (the same faces, mirrored): round-off only.
    assert np.allclose(left["force"], flip * right["force"], atol=1e-12 * scale, rtol=0.0)
    # A mirror reverses the moment's x and z components (an axial vector).
    assert np.allclose(left["moment"], -flip * right["moment"],
                       atol=1e-12 * np.linalg.norm(right["moment"]), rtol=0.0)
    # On the half domain the left booster has its own mesh: mirror image to mesh noise
    # (measured 4 % in force on draft).
    assert np.allclose(half["booster_left"]["force"], flip * half["booster_right"]["force"],
                       atol=0.06 * scale, rtol=0.0)


def test_the_core_on_both_planes_is_mirrored_about_both(half_and_quarter):
    """The core sits on y = 0 and z = 0: its quarter is mirrored three times, so its
    side force vanishes to round-off on the quarter domain; its axial force agrees with
    the half domain's to the meshes' difference (measured 10 % on draft at first order:
    the core's large flat base is the most resolution-sensitive surface)."""
    half, quarter = half_and_quarter
    core_half, core_quarter = half["core"]["force"], quarter["core"]["force"]
    assert abs(core_quarter[1]) < 1e-9 * abs(core_quarter[0])
    assert core_quarter[0] == pytest.approx(core_half[0], rel=0.15)
