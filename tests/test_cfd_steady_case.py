"""The `cfd steady` command: the standard scenario end to end, and [cfd] key errors."""

import argparse
import copy
import json

import numpy as np
import pytest

from jettison.scenario import ScenarioError, builtin_scenario_path, load_scenario
from jettison.services.cfd.steady_case import add_cli, run_steady
from jettison.services.cfd.time.settled import loads_change

BOOSTER_LENGTH_M = 10.5  # nose cone 1.5 m + cylinder 9 m (config/standard.toml)


def _standard(**cfd):
    scenario = copy.deepcopy(load_scenario(builtin_scenario_path("standard")))
    scenario.setdefault("cfd", {}).update(cfd)
    return scenario


def test_run_steady_reports_whole_body_loads_on_the_half_domain():
    """Draft mesh, a few iterations: the result has the documented keys, and the loads
    of every body are the whole body's: on the z = 0 half domain with CMs on the plane
    the mirror makes Fz, Mx and My vanish identically (exact, up to round-off)."""
    lines = []
    result = run_steady(_standard(iterations=3, report_every=1), "draft", progress=lines.append)
    assert set(result) == {"cells", "iterations", "residual_drop", "stopped_on", "loads_change", "wall_s",
                           "mesh_s", "loads"}
    assert result["stopped_on"] == "cap"
    assert result["iterations"] == 3 and any("res_rho" in line for line in lines)
    assert set(result["loads"]) == {"core", "booster_right", "booster_left"}
    for body in result["loads"].values():
        force, moment = np.array(body["force"]), np.array(body["moment"])
        assert np.all(np.isfinite(force)) and np.all(np.isfinite(moment))
        scale = np.abs(force).max()
        assert abs(force[2]) < 1e-10 * scale and np.abs(moment[:2]).max() < 1e-9 * scale
        # By part: nose, afterbody and base, summing to the totals (round-off).
        assert set(body["parts"]) == {"nose", "afterbody", "base"}
        parts_force = sum(np.array(p["force"]) for p in body["parts"].values())
        assert np.allclose(parts_force, force, rtol=0.0, atol=1e-9 * scale)
    json.dumps(result)


def test_cli_registers_cfd_steady():
    parser = argparse.ArgumentParser()
    add_cli(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["cfd", "steady", "some.toml", "--preset", "medium"])
    assert args.scenario == "some.toml" and args.preset == "medium" and callable(args.func)


@pytest.mark.parametrize("key, value", [("flux", "\"ausm\""), ("limiter", "\"minmod\""), ("cfl", "-1.0"),
                                        ("iterations", "2.5"), ("order", "3")])
def test_bad_cfd_keys_are_refused_by_the_loader_naming_file_and_key(tmp_path, key, value):
    """Reference: the declared type and names of each key (services/cfd/settings.py);
    the error names the file that set the key, the dotted key and the value."""
    path = tmp_path / "bad.toml"
    path.write_text(f'extends = "{builtin_scenario_path("standard")}"\n[cfd]\n{key} = {value}\n')
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    assert err.value.file == str(path) and err.value.key == f"cfd.{key}"


@pytest.mark.slow
def test_standard_case_converges_six_orders_on_the_draft_mesh():
    """Regression for the stall at 2.5 orders the face-neighbour gradients gave (their
    unlimited scheme is unstable on tetrahedra: docs/numerics.md). With the vertex
    stencil the second-order solve drops the density residual 6 orders; the draft mesh
    needs about 140 iterations of the standard case's block scheme (1300 of LU-SGS), so
    2000 leaves room for round-off-level differences between machines without hiding a
    stall (which sits below 3 orders).
    At convergence the two boosters, mirror images, carry mirror-image loads: the mesh
    is mirrored about y = 0 (mesh/mirror.py), so to the convergence of the solve (the
    Gauss–Seidel sweeps visit a cell before its mirror): measured 2e-5 of the side
    force and 4e-6 of the axial force at 6 orders (it was 70 % at the stall, and a
    few percent on the unmirrored mesh)."""
    result = run_steady(_standard(iterations=2000, report_every=500, loads_tolerance=0.0), "draft",
                        progress=lambda _l: None)
    assert result["residual_drop"] >= 6.0 and result["stopped_on"] == "residual"
    right, left = (np.array(result["loads"][b]["force"]) for b in ("booster_right", "booster_left"))
    assert abs(right[1] + left[1]) < 1e-3 * abs(right[1])
    assert abs(right[0] - left[0]) < 1e-3 * abs(right[0])
    _the_loads_stop_gives_the_converged_boosters_loads(result)


def _the_loads_stop_gives_the_converged_boosters_loads(converged: dict) -> None:
    """The loads stop (time/settled.py) ends the draft solve before 6 orders with the
    boosters' loads of the 6-order flow within its tolerance (loads_change's measure);
    the core, fixed, is not watched. On draft the default (1e-3 over 50 iterations) is
    not met before the residual's 6 orders (135 iterations; coarse stops at 175 of 564,
    docs/numerics.md), so the test asks 2e-3 over 20 iterations."""
    tolerance = 2e-3
    stopped = run_steady(_standard(iterations=2000, report_every=500, loads_tolerance=tolerance,
                                   loads_window=20), "draft", progress=lambda _l: None)
    assert stopped["stopped_on"] == "loads" and stopped["iterations"] < converged["iterations"]
    for body in ("booster_right", "booster_left"):
        samples = [np.array([r["loads"][body]["force"] + r["loads"][body]["moment"]])
                   for r in (stopped, converged)]
        assert loads_change(samples, np.array([BOOSTER_LENGTH_M])) <= tolerance, body
