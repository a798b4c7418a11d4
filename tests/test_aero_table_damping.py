"""The aero table's rate damping: the fit, the mirror rule, the provider, the identification."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jettison.services.aero_table.damping import fit_rate_damping, identify, interpolation_error, with_damping
from jettison.services.aero_table.table import MIRROR_Y, AeroTable

CONFIG = Path(__file__).parents[1] / "config"
AXES = {"dx_m": np.array([-1.0, 3.0]), "dy_m": np.array([-1.0, 3.0]), "yaw_deg": np.array([-10.0, 10.0])}


def test_fit_recovers_a_known_derivative():
    """Exact data: the derivative itself and nothing left over; noisy data: within four
    standard errors of the truth (the fit's own error estimate)."""
    rng = np.random.default_rng(2)
    rates = rng.uniform(-0.7, 0.0, 40)
    exact = fit_rate_damping(rates, -3000.0 * rates)
    assert abs(exact["n_r_n_m_s"] + 3000.0) < 1e-9 and exact["rms_after_n_m"] < 1e-9
    noisy = fit_rate_damping(rates, -3000.0 * rates + rng.normal(0.0, 300.0, 40))
    assert abs(noisy["n_r_n_m_s"] + 3000.0) < 4.0 * noisy["stderr_n_m_s"]
    assert noisy["rms_after_n_m"] < noisy["rms_before_n_m"]


def table(damping=None, mirror=None) -> AeroTable:
    zero = np.zeros((2, 2, 2, 3))
    mirror = mirror or {"right": 1.0, "left": -1.0}
    return AeroTable(dict(AXES), {b: zero for b in mirror}, {b: zero for b in mirror}, mirror,
                     {"scenario": "test"}, None, damping)


def test_the_mirror_image_gets_the_mirrored_moment():
    """Moment and angular velocity are axial vectors: mirrored in y they become -S M and
    -S ω (S = diag(1, -1, 1)), so the left body rotating as the right one's mirror image
    feels the mirror image of its moment, whatever the damping matrix."""
    rng = np.random.default_rng(4)
    t = table(rng.normal(size=(3, 3)) * 1000.0)
    for _ in range(10):
        omega = rng.normal(size=3)
        right = t.damping_moment("right", omega)
        np.testing.assert_allclose(t.damping_moment("left", -MIRROR_Y @ omega), -MIRROR_Y @ right, rtol=1e-12)


def test_rate_damping_survives_the_file_and_an_old_file_has_none(tmp_path):
    damping = np.diag([0.0, 0.0, -3000.0])
    table(damping).save(tmp_path / "d.npz")
    np.testing.assert_array_equal(AeroTable.load(tmp_path / "d.npz").rate_damping, damping)
    np.savez(tmp_path / "old.npz", **{k: v for k, v in np.load(tmp_path / "d.npz").items()
                                      if k != "rate_damping"})
    assert not AeroTable.load(tmp_path / "old.npz").rate_damping.any()


def test_the_provider_adds_the_damping_of_the_rotation_relative_to_the_core(tmp_path):
    """Zero table loads and D_zz = -3000 N m s: a body yawing at 0.2 rad/s feels -600 N m;
    rotating with the core at the same rate, nothing."""
    from tools_runs import still_state

    from jettison.interface import messages
    from jettison.interface.participant import Inputs, RunContext
    from jettison.services.aero_table.provider import AeroTableProvider

    table(np.diag([0.0, 0.0, -3000.0]), {"b": 1.0}).save(tmp_path / "d.npz")
    scenario = {"run": {"reference_body": "core"}, "meta": {"files": [str(tmp_path / "s.toml")]},
                "bodies": {"core": {"cm_world": [0.0, 0.0, 0.0]}, "b": {"cm_world": [2.0, 1.0, 0.0]}}}
    provider = AeroTableProvider()
    provider.setup(RunContext(run_id="t", name="aero", scenario=scenario, t_start=0.0, t_end=1.0,
                              dt=1e-3, stage=1, options={"table": "d.npz"}))

    def state(body, position, r):
        return messages.make("jettison.BodyState", **still_state(body, position)
                             | {"angular_velocity_world": [0.0, 0.0, r]})

    for core_r, expected in ((0.0, -600.0), (0.2, 0.0)):
        inputs = Inputs({"state/core": state("core", [0, 0, 0], core_r),
                         "state/b": state("b", [2, 1, 0], 0.2)})
        moment = provider.step(0.0, 1e-3, inputs)["loads/b"]["moment_world"]
        np.testing.assert_allclose(moment, [0.0, 0.0, expected], atol=1e-9)


def test_identification_recovers_the_damping_of_a_table_driven_run(tmp_path):
    """A second method without CFD: a table-driven run whose table carries a known D_zz,
    identified with the same table's undamped loads as the "steady" solution, gives D_zz
    back to round-off; so the samples pair each load with the pose and rate it came from."""
    from jettison.in_process import run_in_process

    shipped = AeroTable.load(CONFIG / "tables" / "standard-coarse.npz")
    damped = with_damping(shipped, {"n_r_n_m_s": -3000.0})
    damped.save(tmp_path / "damped.npz")
    case = tmp_path / "case.toml"
    case.write_text(f'extends = "{CONFIG / "standard-aerotable.toml"}"\n[run]\nt_end = 0.3\n'
                    f'[participants.aero_table]\noptions = {{ table = "{tmp_path / "damped.npz"}" }}\n')
    run_in_process(case, tmp_path / "run")

    def undamped(scenario, body, points, workers):
        return [shipped.loads(body, point)[:2] for point in points]

    # Every 0.02 s to 0.3 s: the air (stage 1) answers the poses the dynamics (stage 0) just reached.
    found = identify(damped, tmp_path / "run", every_s=0.02, progress=lambda _line: None, steady=undamped)
    assert found["samples"] == 15 and found["body"] == "booster_right"
    assert abs(found["n_r_n_m_s"] + 3000.0) < 1e-6 and found["rms_after_n_m"] < 1e-6
    # The "steady" loads are the table's own, so it interpolates them exactly.
    assert found["interpolation"]["samples"] == 15
    assert max(found["interpolation"][k] for k in ("rms_fx_n", "rms_fy_n", "rms_mz_n_m")) < 1e-9


def test_interpolation_error_is_the_rms_of_a_known_offset():
    """Steady loads that differ from the table's by a known amount at every pose give that
    amount as the rms, and the amount over the steady loads' rms as the share."""
    shipped = AeroTable.load(CONFIG / "tables" / "standard-coarse.npz")
    points = [{"dx_m": 0.3 * i, "dy_m": 0.1 + 0.2 * i, "yaw_deg": -2.0 * i} for i in range(5)]
    samples = []
    for i, point in enumerate(points):
        force, moment, _ = shipped.loads("booster_right", point)
        sign = 1.0 if i % 2 else -1.0  # the offsets' rms is their size whatever the signs
        samples.append({"point": point,
                        "steady_force_core": (force + sign * np.array([10.0, 20.0, 0.0])).tolist(),
                        "steady_moment_core": (moment + sign * np.array([0.0, 0.0, 30.0])).tolist()})
    found = interpolation_error(shipped, "booster_right", samples)
    steady_fy = np.array([s["steady_force_core"][1] for s in samples])
    assert found["rms_fx_n"] == pytest.approx(10.0) and found["rms_fy_n"] == pytest.approx(20.0)
    assert found["rms_mz_n_m"] == pytest.approx(30.0)
    assert found["rms_fy_share"] == pytest.approx(20.0 / np.sqrt(np.mean(steady_fy**2)))


def test_table_check_of_a_run_of_the_same_table_finds_no_difference(tmp_path):
    """The check's plumbing: a "coupled" run that is itself driven by the table is matched
    by the check's own table-driven run exactly, figure for figure."""
    import json

    from jettison.in_process import run_in_process
    from jettison.verification.table_check import compare

    case = tmp_path / "case.toml"
    case.write_text(f'extends = "{CONFIG / "standard-aerotable.toml"}"\n[run]\nt_end = 0.2\n')
    run_in_process(case, tmp_path / "reference")
    (tmp_path / "reference" / "run.json").write_text(json.dumps({"scenario_path": str(case)}))
    result = compare(CONFIG / "tables" / "standard-coarse.npz", [tmp_path / "reference"], tmp_path / "check")
    right = result["cases"]["reference"]["booster_right"]
    assert right["table"] == right["coupled"] and right["table"]["dY_from_t0_m"] > 0.0
    assert set(right["difference_pct"].values()) == {0.0}
