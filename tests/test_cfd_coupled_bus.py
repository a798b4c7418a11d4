"""The CFD in the loop: the standard case for five coupling steps through the whole bus.

tests/data/cfd_coupled_tiny.toml: standard.toml on the draft mesh (32k tets, half
domain), first order, five steps of 1 ms: dynamics (stage 0) and the CFD participant
(stage 1, ALE dual time) over Zenoh, recorded to MCAP.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jettison.interface.mcap_reader import read_messages
from jettison.launcher import Launcher
from jettison.scenario import load_scenario

SCENARIO = Path(__file__).parent / "data" / "cfd_coupled_tiny.toml"
BODIES = ("core", "booster_right", "booster_left")
MIRROR_Y = np.array([1.0, -1.0, 1.0])  # y -> -y: the left booster is the right one's mirror
pytestmark = pytest.mark.slow


def _pitot_pressure(mach: float, p_inf: float, gamma: float = 1.4) -> float:
    """Rayleigh pitot formula: stagnation pressure behind a normal shock, Pa."""
    m2 = mach * mach
    ratio = ((gamma + 1.0) ** 2 * m2 / (4.0 * gamma * m2 - 2.0 * (gamma - 1.0))) ** (gamma / (gamma - 1.0))
    return p_inf * ratio * (1.0 - gamma + 2.0 * gamma * m2) / (gamma + 1.0)


PITOT_PA = _pitot_pressure(1.6, 4728.9)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return Launcher(SCENARIO, tmp_path_factory.mktemp("cfd_bus") / "run", show_progress=False).run()


@pytest.fixture(scope="module")
def loads(run):
    """{step: {body: (force_world, moment_world)}} as recorded."""
    out: dict[int, dict] = {}
    for rec in read_messages(run.run_dir / "run.mcap", ["loads/*"]):
        m = rec.message
        pair = (np.asarray(m["force_world"]), np.asarray(m["moment_world"]))
        out.setdefault(m["step"], {})[m["body"]] = pair
    return out


def test_completes_with_loads_at_every_step(run, loads):
    assert run.status == "completed", run.error
    assert sorted(loads) == [-1, 0, 1, 2, 3, 4]  # the initial stage, then the five steps
    for step, by_body in loads.items():
        assert set(by_body) == set(BODIES), step
        for force, moment in by_body.values():
            assert np.all(np.isfinite(force)) and np.all(np.isfinite(moment))
            # A body on the symmetry plane z = 0 (whole body: mirror half added) has no
            # z force and no x or y moment, to round-off of the face sums.
            assert abs(force[2]) < 1e-6 * np.linalg.norm(force)
            assert np.abs(moment[:2]).max() < 1e-6 * np.linalg.norm(force)


def test_boosters_mirror_each_other(loads):
    """Reference: the case is symmetric about y = 0, so F_left = S F_right with
    S = diag(1, -1, 1), and the z moments are opposite: M_z,left = -M_z,right.
    The two boosters are meshed independently (unstructured, half domain in z only), so
    they differ by the discretisation error of a first-order scheme on the draft mesh:
    a few per cent of the pressure load (the 15° cone test: +1 % at second order on
    2.5k tets; first order on 6-8 cells per booster radius is coarser). Bounds: 3 % of
    |F| for the force and 3 % of |F| L (L = 10.5 m, the booster's length) for the moment.
    The change of the loads over the run, driven by the symmetric motion, must mirror
    far better: within 10 % of the larger change plus 0.2 % of |F| (the same mesh errors
    on the small increment)."""
    length = 10.5
    for step, by_body in loads.items():
        (fr, mr), (fl, ml) = by_body["booster_right"], by_body["booster_left"]
        scale = np.linalg.norm(fr)
        np.testing.assert_allclose(fl, MIRROR_Y * fr, atol=0.03 * scale, err_msg=f"step {step}")
        assert abs(ml[2] + mr[2]) < 0.03 * scale * length, step
    (fr0, _), (fl0, _) = loads[-1]["booster_right"], loads[-1]["booster_left"]
    (fr, _), (fl, _) = loads[4]["booster_right"], loads[4]["booster_left"]
    d_right, d_left = fr - fr0, fl - fl0
    bound = 0.1 * max(np.abs(d_right).max(), np.abs(d_left).max()) + 2e-3 * np.linalg.norm(fr0)
    np.testing.assert_allclose(d_left, MIRROR_Y * d_right, atol=bound)


def test_initial_and_step0_loads_match_an_independent_steady_solve(loads):
    """Reference: `solve_steady_on_mesh` (the steady CLI's path: its own FV mesh in a
    different cell order, its own operator and solver) on the same draft mesh and
    settings. t0 loads: both are the steady solution to the same 600 iterations, so
    they agree to the part not yet converged: 0.5 % of |F| (the residual has dropped
    ~3-4 orders; loads settle orders earlier). Step 0 (0 -> 1 ms) moves nothing yet:
    the joints hold until t = 1 ms, so the flow stays steady and the loads stay within
    the same bound."""
    from jettison.services.cfd.mesh.generate import generate_mesh
    from jettison.services.cfd.steady_case import solve_steady_on_mesh

    scenario = load_scenario(SCENARIO)
    steady = solve_steady_on_mesh(scenario, generate_mesh(scenario, "draft"), progress=None)["loads"]
    for step in (-1, 0):
        for body in BODIES:
            force, moment = loads[step][body]
            reference = np.asarray(steady[body]["force"])
            scale = np.linalg.norm(reference)
            np.testing.assert_allclose(force, reference, atol=5e-3 * scale, err_msg=f"{body} step {step}")
            np.testing.assert_allclose(moment, steady[body]["moment"], atol=5e-3 * scale * 10.5,
                                       err_msg=f"{body} step {step}")


def test_fields_and_timing_events(run):
    """Fields at t0 and every field_every = 2 steps, arrays the report tool reads; the
    final timing event names the parts of the CFD's wall time. Physical bound: no
    surface point exceeds the Rayleigh pitot pressure (stagnation behind a normal
    shock at Mach 1.6, 3.80 p_inf; 5 % margin for the first-order scheme's overshoot);
    cell pressures on the z = 0 slice are positive (the solver's update keeps p > 0)."""
    fields, events = [], []
    for rec in read_messages(run.run_dir / "run.mcap", ["field/cfd/*", "events/cfd"]):
        (fields if rec.message["schema"] == "jettison.Field" else events).append(rec.message)
    steps = sorted({(f["step"], f["name"]) for f in fields})
    assert steps == [(s, n) for s in (-1, 1, 3) for n in ("slice_z0", "surface_pressure")]
    for f in fields:
        points, pressure = np.asarray(f["arrays"]["points_m"]), np.asarray(f["arrays"]["pressure_pa"])
        triangles = np.asarray(f["arrays"]["triangles"])
        assert triangles.shape[1] == 3 and triangles.min() == 0 and triangles.max() == len(points) - 1
        assert points.shape == (len(pressure), 3) and len(pressure) > 100
        assert np.all(np.isfinite(pressure)) and pressure.max() < 1.05 * PITOT_PA
        if f["name"] == "slice_z0":
            assert np.abs(points[:, 2]).max() < 1e-9  # the symmetry plane is the z = 0 slice
            assert pressure.min() > 0.0
    timing = [e for e in events if e["kind"] == "cfd_timing"]
    assert len(timing) == 1 and timing[0]["detail"]["steps"] == 5
    assert set(timing[0]["detail"]) >= {"cfd_s", "motion_s", "remesh_s", "steady_s", "remeshes"}


def test_the_t0_flow_reports_its_progress(run):
    """While the t0 steady flow converges the CFD says how it goes (participants/cfd/
    progress, at most once a second, the first at once), each message counted in the
    initial stage's StepDone like an output. Reference: the steady event's own record
    of the same solve (iterations, final drop) and the [cfd] settings (600, 4 orders)."""
    records = list(read_messages(run.run_dir / "run.mcap", ["participants/cfd/*", "events/cfd"]))
    reports = [r.message for r in records if r.suffix == "participants/cfd/progress"]
    steady = next(r.message["detail"] for r in records if r.suffix == "events/cfd"
                  and r.message["kind"] == "steady")
    done = next(r.message for r in records if r.suffix == "participants/cfd/done" and r.message["step"] == -1)
    assert reports and done["published"]["participants/cfd/progress"] == len(reports)
    assert all(m["step"] == -1 and m["phase"] == "steady flow" for m in reports)
    assert {(m["iterations_max"], m["target_drop_orders"]) for m in reports} == {(600, 4.0)}
    iterations = [m["iteration"] for m in reports]
    assert iterations[0] == 0 and iterations == sorted(iterations) and iterations[-1] <= steady["iterations"]
    assert max(m["residual_drop_orders"] for m in reports) <= steady["residual_drop"] + 1e-3
    sent_s = np.diff([m["sent_ns"] for m in reports]) * 1e-9
    assert np.all(sent_s > 0.95), sent_s.min()  # sender wall clock: ~1 s apart at least
    assert all(m["eta_s"] >= 0.0 for m in reports[1:])


def test_summary_timing_splits_the_run(run):
    """Two clocks: the participant base times each step from outside (compute_s), the
    CFD's timers the parts inside. The CFD's flow and mesh motion happen inside its
    steps (its remesh time also holds the t0 mesh, made in setup), the t0 solve inside
    the initial stage; the stepping's wall time is the steps' compute plus the time in
    none of them (bus_s >= 0)."""
    t = run.summary["timing"]
    cfd_in_steps = t["cfd_s"] - t["initial_stage_s"]
    assert t["cfd_flow_s"] + t["cfd_mesh_motion_s"] <= cfd_in_steps + 0.01
    assert t["cfd_t0_s"] <= t["initial_stage_s"] + 0.001
    in_steps = t["cfd_s"] + t["dynamics_s"] - t["initial_stage_s"]
    assert t["bus_s"] >= 0.0 and t["stepping_s"] >= in_steps - 0.01
    assert abs(t["stepping_s"] - max(in_steps + t["bus_s"], 0.0)) < 0.01


def test_surface_field_integrates_to_the_published_loads(run, loads):
    """Reference: the loads message. The surface field is a triangle mesh of the walls
    (points, triangles ordered along the normal out of the fluid, the solver's pressure
    per triangle, the body of each triangle); integrating (p - p_inf) times each
    triangle's area vector over a body's triangles, then adding the z-mirror half
    (Fx, Fy, -Fz), must give that body's published force at the same step, to
    round-off: a wrong orientation, a missing body or stale node positions would not."""
    p_inf = load_scenario(SCENARIO)["flow"]["pressure"]
    recording = run.run_dir / "run.mcap"
    surfaces = [rec.message for rec in read_messages(recording, ["field/cfd/surface_pressure"])]
    assert surfaces
    for field in surfaces:
        a = {k: np.asarray(v) for k, v in field["arrays"].items()}
        corners = a["points_m"][a["triangles"]]
        area_vectors = 0.5 * np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        half_loads = (a["triangle_pressure_pa"] - p_inf)[:, None] * area_vectors
        assert set(a["body_names"]) == set(BODIES)
        for index, body in enumerate(a["body_names"]):
            half = half_loads[a["body_index"] == index].sum(axis=0)
            whole = half + half * [1.0, 1.0, -1.0]
            published = loads[field["step"]][str(body)][0]
            np.testing.assert_allclose(whole, published, rtol=0.0, atol=1e-9 * np.linalg.norm(published),
                                       err_msg=f"{body} step {field['step']}")


def test_stepping_time_counts_the_first_step():
    """Reference: a hand-made ledger of done messages. Two participants finish the
    initial stage at 10 s; steps 0 and 1 take 2 s (dynamics) + 3 s (cfd) each, one after
    the other as the stages order them, with 0.5 s of bus between: the last done is sent
    at 21 s. The stepping is 11 s (from the initial stage's end), in the steps 10 s, on
    the bus 1 s; timed from the first step's done instead it would miss that step."""
    from jettison import summary

    collector = summary.Collector()
    sent = {("dynamics", -1): 9.0, ("cfd", -1): 10.0, ("dynamics", 0): 12.0, ("cfd", 0): 15.5,
            ("dynamics", 1): 17.5, ("cfd", 1): 21.0}
    compute = {"dynamics": 2.0, "cfd": 3.0}
    for (name, step), at in sent.items():
        seconds = 1.0 if step < 0 else compute[name]
        collector.add(f"participants/{name}/done",
                      {"step": step, "compute_s": seconds, "sent_ns": int(at * 1e9)})
    t = summary.timing(collector.found)
    assert t["stepping_s"] == pytest.approx(11.0) and t["bus_s"] == pytest.approx(1.0)
