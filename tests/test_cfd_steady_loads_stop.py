"""The steady solve's loads stop (services/cfd/time/settled.py): its measure of change,
when it fires on a known convergence history, and that a flow stopped on its loads
carries the loads of the flow converged on its residual."""

from __future__ import annotations

import numpy as np
from test_cfd_block import GAMMA, HEIGHT, LENGTH, MACH, _ramp

from jettison.services.cfd.euler.gas import FreeStream
from jettison.services.cfd.euler.loads import integrate_loads, wall_pressure
from jettison.services.cfd.euler.residual import SpatialOperator
from jettison.services.cfd.mesh.boxmesh import box_mesh
from jettison.services.cfd.mesh.finite_volume import build_fv_mesh
from jettison.services.cfd.mesh.raw import Patch
from jettison.services.cfd.settings import DualTimeSettings, OperatorSettings, SteadySettings
from jettison.services.cfd.time.dual import DualTimeStepper
from jettison.services.cfd.time.settled import LoadsMonitor, LoadsProbe, loads_change, watched_bodies
from jettison.services.cfd.time.steady import SteadySolver


def _sample(force, moment):
    return np.array([list(force) + list(moment)], float)


def test_the_change_is_the_largest_relative_distance_from_the_newest_sample():
    """By hand: |F| = 5 (3, 4, 0), |M| = 10; an old sample 0.1 off in F_x and 0.3 in M_z
    gives max(0.1 / 5, 0.3 / 10) = 0.03."""
    newest = _sample((3.0, 4.0, 0.0), (0.0, 0.0, 10.0))
    old = _sample((3.1, 4.0, 0.0), (0.0, 0.0, 10.3))
    assert np.isclose(loads_change([old, newest], np.array([1.0])), 0.03, rtol=1e-12)


def test_a_moment_near_zero_is_judged_against_a_tenth_of_the_force_times_the_length():
    """A body at zero incidence: M ~ 1e-3 N m of noise; with |F| = 100 N and a length of
    2 m the moment's scale is 0.1 * 100 * 2 = 20 N m, so a 0.2 N m swing is 1 %, not
    the 20 000 % it would be against |M|."""
    newest = _sample((100.0, 0.0, 0.0), (0.0, 0.0, 1e-3))
    old = _sample((100.0, 0.0, 0.0), (0.0, 0.0, 0.2 + 1e-3))
    assert np.isclose(loads_change([old, newest], np.array([2.0])), 0.01, rtol=1e-12)


def test_the_monitor_fires_where_a_geometric_history_first_settles():
    """Loads L_k = L (1 + a r^k): the change over a window W seen at iteration k (every
    e-th sampled) is a r^(k-W) (1 - r^W) / (1 + a r^k); the monitor must fire at the
    first sampled k >= W where that is within the tolerance, not before."""
    a, r, window, every, tolerance = 0.3, 0.97, 50, 5, 1e-3
    k = np.arange(0, 2000)
    history = 1.0 + a * r ** k
    closed_form = a * r ** (k - window) * (1.0 - r ** window) / history
    expected = next(int(i) for i in k if i >= window and i % every == 0 and closed_form[i] <= tolerance)
    state = {"k": 0}
    monitor = LoadsMonitor(lambda: _sample((history[state["k"]] * 10.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
                           np.array([1.0]), tolerance, window, every)
    fired = None
    for i in k:
        state["k"] = int(i)
        if monitor.settled(int(i)):
            fired = int(i)
            break
    assert fired == expected, (fired, expected)


def test_a_reset_starts_the_window_again():
    """A mode change (e.g. the residual falling back below loads_min_drop) forgets the
    samples: constant loads settle again only a whole window after the reset."""
    monitor = LoadsMonitor(lambda: _sample((1.0, 0.0, 0.0), (0.0, 0.0, 0.0)), np.array([1.0]), 1e-3, 20, 5)
    assert [monitor.settled(i) for i in (0, 5, 10, 15, 20)] == [False] * 4 + [True]
    monitor.reset()
    assert [monitor.settled(i) for i in (25, 30, 35, 40, 45)] == [False] * 4 + [True]


def test_the_watched_bodies_are_the_free_ones():
    scenario = {"bodies": {"core": {"fixed": True}, "booster": {}}}
    assert watched_bodies(scenario, {"core", "booster"}) == ["booster"]
    assert watched_bodies({"bodies": {"core": {"fixed": True}}}, {"core"}) == ["core"]
    assert watched_bodies({"bodies": {"core": {"fixed": True}}}, {"core", "image"}) == ["core"]  # no cm_world


def _ramp_case(order: int = 2):
    patches = {side: Patch(side, "farfield") for side in ("xmin", "xmax", "ymax")}
    patches["ymin"] = Patch("ramp", "wall", "ramp")
    raw = box_mesh((30, 24, 1), (LENGTH, HEIGHT, LENGTH / 30), patches=patches, mapping=_ramp, jitter=0.1)
    mesh = build_fv_mesh(raw)
    fs = FreeStream(1.0, np.array([MACH * np.sqrt(GAMMA), 0.0, 0.0]), 1.0, GAMMA, 1.0)
    op = SpatialOperator(mesh, fs, OperatorSettings(venkat_k=5.0, order=order))
    return op, fs


def _ramp_loads(op, fs) -> np.ndarray:
    point = {"ramp": np.array([0.6, 0.0, 0.0])}
    loads = integrate_loads(op.mesh, wall_pressure(op.mesh, op.face_flux), fs.pressure, point)["ramp"]
    return np.array([loads["force"] + loads["moment"]])


def test_a_solve_stopped_on_its_loads_has_the_loads_of_the_converged_flow():
    """The 10° ramp (tests/test_cfd_block.py), block scheme. Converged on the residual to
    8 orders, and stopped on its loads (tolerance 1e-3 over 30 iterations): the loads stop
    ends the solve sooner, says so, and its ramp force and moment are within the
    tolerance of the converged ones (the solve converges geometrically, faster than
    halving per window, so what is left is below the last window's change)."""
    tolerance = 1e-3
    settings = SteadySettings(scheme="block", iterations=600, residual_drop=8.0)
    op, fs = _ramp_case()
    U = np.tile(fs.conservative(), (op.mesh.n_cells, 1))
    converged = SteadySolver(op, settings).solve(U)
    assert converged.stopped_on == "residual"
    reference = _ramp_loads(op, fs)

    op, fs = _ramp_case()
    U = np.tile(fs.conservative(), (op.mesh.n_cells, 1))
    monitor = LoadsMonitor(lambda: _ramp_loads(op, fs), np.array([LENGTH]), tolerance, 30, 5)
    stopped = SteadySolver(op, settings).solve(U, loads=monitor)
    assert stopped.stopped_on == "loads" and stopped.iterations < converged.iterations
    assert stopped.residual_drop >= settings.loads_min_drop and stopped.loads_change <= tolerance
    assert loads_change([_ramp_loads(op, fs), reference], np.array([LENGTH])) <= tolerance


def _ramp_dual_step(tolerance: float, subiterations: int, record=None):
    """One dual-time step (BDF1, dt of about 30 explicit steps) of the ramp at first order
    (no limiter: the sub-iterations contract smoothly) from a flow 40 block iterations
    into its start-up, so that the step has work to do."""
    op, fs = _ramp_case(order=1)
    U = np.tile(fs.conservative(), (op.mesh.n_cells, 1))
    SteadySolver(op, SteadySettings(scheme="block", iterations=40, loads_tolerance=0.0)).solve(U)
    dt = 30.0 * float(np.min(op.mesh.cell_volume / op.spectral))
    dual = DualTimeSettings(dual_subiterations=subiterations, dual_drop=12.0, dual_cfl=50.0,
                            dual_loads_tolerance=tolerance)
    stepper = DualTimeStepper(op, dual, dt, U)
    stepper.loads_probe = LoadsProbe(op, ["ramp"])
    stepper.loads_points = {"ramp": np.array([0.6, 0.0, 0.0])}
    if record is not None:  # every sub-iteration's loads, by the probe the stop uses
        probe = stepper.loads_probe
        stepper.loads_probe = lambda points: record.append(probe(points)) or record[-1]
        stepper.loads_probe.lengths = probe.lengths
    stats = stepper.step(U)
    return stats, stepper.loads_probe(stepper.loads_points), op


def test_a_dual_time_step_stopped_on_its_loads_is_within_the_contraction_bound():
    """The step's sub-iterations run to 40 (dual_drop out of reach) as the reference, and
    stop once one sub-iteration moved the loads by at most 1e-4. If the sub-iterations
    contract the loads' change by rho per sub-iteration, what the stop leaves is at most
    rho / (1 - rho) times the last change; rho is measured on the reference's own
    sequence (the largest ratio of successive changes after the stop's point; about 0.8
    here, so the bound is four times the tolerance)."""
    tolerance = 1e-4
    history: list[np.ndarray] = []
    full, reference, op = _ramp_dual_step(1e-300, 40, record=history)  # probed, never met
    stopped, loads, _ = _ramp_dual_step(tolerance, 40)
    assert full.subiterations == 40 and 2 < stopped.subiterations < 40
    lengths = np.array([LENGTH])
    changes = [loads_change([a, b], lengths) for a, b in zip(history[:-1], history[1:], strict=True)]
    tail = changes[stopped.subiterations - 2:]
    rho = max(b / a for a, b in zip(tail[:-1], tail[1:], strict=True) if a > 0.0)
    assert rho < 1.0, rho
    # What either solve leaves: the stop's at most tolerance, the reference's its last change.
    bound = (tolerance + changes[-1]) * rho / (1.0 - rho)
    assert loads_change([loads, reference], lengths) <= bound


def test_a_tolerance_that_is_met_at_once_still_runs_the_minimum():
    stats, _, _ = _ramp_dual_step(1.0, 10)
    assert stats.subiterations == DualTimeSettings().dual_min_subiterations + 1


def test_the_progress_eta_of_a_solve_stopped_on_its_loads_aims_at_that_stop():
    """The ramp stopped on its loads (as above): once the loads change has been measured
    for a few samples, the reported end (iteration + time left, at one clock tick per
    iteration) is within 35 % of the iteration the solve really stops at (measured: 138-142
    for 110), which the residual's own ETA (towards 8 orders) misses by far more (169-175):
    so the check can fail."""
    from jettison.interface.progress import IterationProgress, convergence_eta_s

    settings = SteadySettings(scheme="block", iterations=600, residual_drop=8.0)
    op, fs = _ramp_case()
    U = np.tile(fs.conservative(), (op.mesh.n_cells, 1))
    monitor = LoadsMonitor(lambda: _ramp_loads(op, fs), np.array([LENGTH]), 1e-3, 30, 5)
    ticks = iter(range(10_000))
    watch = IterationProgress(None, "steady flow", settings.iterations, settings.residual_drop,
                              clock=lambda: float(next(ticks)), loads_tolerance=1e-3)
    predicted, residual_only = {}, {}

    def watched(it, drop, change):
        watch(it, drop, change)
        if len(watch.loads) >= 3:
            predicted[it] = it + watch.eta_s()
            residual_only[it] = it + convergence_eta_s(watch.drops, watch.times_s, watch.target,
                                                       watch.iterations_max)

    stopped = SteadySolver(op, settings).solve(U, watch=watched, loads=monitor)
    assert stopped.stopped_on == "loads" and predicted
    end = stopped.iterations
    assert max(abs(p - end) / end for p in predicted.values()) <= 0.35
    assert max(abs(p - end) / end for p in residual_only.values()) > 0.35
