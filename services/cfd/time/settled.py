"""When a steady solve's loads have settled: the stop for a flow whose residual cannot.

On the medium mesh the core's Euler base wake is unsteady (docs/numerics.md): the
residual stalls near 2.5-3 orders and never reaches `residual_drop`, while the loads
the dynamics uses (the free bodies') settle after about 150 iterations. So a steady
solve may also stop on its loads: every `loads_every` iterations it samples each
watched body's force F and moment M (world frame, about its CM) and stops once no
sample of the last `loads_window` iterations differs from the newest by more than
`loads_tolerance`, measured for each body as

    max( |F_s - F| / |F| ,  |M_s - M| / max(|M|, |F| l / 10) ),

l the body's length (the extent of its wall faces). The floor on the moment's scale
is a centre of pressure a tenth of the body's length from its CM: a body whose moment
is nearly zero (a symmetric body at zero incidence) is judged by the moment's effect
on its motion, not by the noise around zero.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable

import numpy as np

MOMENT_ARM_FLOOR = 0.1  # of the body's length (see the module docstring)


def loads_change(samples: list[np.ndarray], lengths: np.ndarray) -> float:
    """The largest relative change of any sample from the newest, samples[-1]; each sample
    is (bodies, 6): F (N) then M (N m) per body; lengths (bodies,), m."""
    newest = samples[-1]
    force, moment = newest[:, :3], newest[:, 3:]
    force_scale = np.maximum(np.linalg.norm(force, axis=1), 1e-300)
    moment_scale = np.maximum(np.linalg.norm(moment, axis=1), MOMENT_ARM_FLOOR * force_scale * lengths)
    change = 0.0
    for sample in samples[:-1]:
        dF = np.linalg.norm(sample[:, :3] - force, axis=1) / force_scale
        dM = np.linalg.norm(sample[:, 3:] - moment, axis=1) / moment_scale
        change = max(change, float(np.max(dF)), float(np.max(dM)))
    return change


class LoadsMonitor:
    """Samples loads_of() -> (bodies, 6) every `every` iterations and says when the last
    `window` iterations moved them by no more than `tolerance` (loads_change)."""

    def __init__(self, loads_of: Callable[[], np.ndarray], lengths: np.ndarray,
                 tolerance: float, window: int, every: int):
        self.loads_of, self.lengths = loads_of, np.asarray(lengths, float)
        self.tolerance, self.window, self.every = tolerance, window, every
        self.samples: deque[tuple[int, np.ndarray]] = deque()
        self.change = np.inf  # of the last full window; inf until there is one

    def reset(self) -> None:
        """Forget the samples (the solve changed its mode: they are not comparable)."""
        self.samples.clear()
        self.change = np.inf

    def settled(self, iteration: int) -> bool:
        if iteration % self.every:
            return False
        self.samples.append((iteration, np.asarray(self.loads_of(), float)))
        while len(self.samples) > 1 and self.samples[1][0] <= iteration - self.window:
            self.samples.popleft()  # keep one sample at or before the window's start
        if self.samples[0][0] > iteration - self.window:
            return False  # the window is not yet covered
        self.change = loads_change([s for _, s in self.samples], self.lengths)
        return self.change <= self.tolerance


def watched_bodies(scenario: dict, loaded: set[str]) -> list[str]:
    """The bodies whose loads end a solve: the scenario's free ones the mesh loads (a
    fixed body's loads move nothing), or every loaded scenario body where none is free."""
    bodies = scenario.get("bodies", {})
    known = sorted(b for b in loaded if b in bodies)
    return [b for b in known if not bodies[b].get("fixed", False)] or known


class LoadsProbe:
    """The watched bodies' loads (bodies, 6: F N then M N m, world) of an operator's
    current face fluxes (the flow's own wall pressure), moments about given points."""

    def __init__(self, op, bodies: list[str]):
        from ..euler.loads import whole_body_faces

        self.op, self.bodies = op, bodies
        zero = np.zeros(op.mesh.n_faces)
        walls = [whole_body_faces(op.mesh, zero, 0.0, b)[0] for b in bodies]
        self.lengths = np.array([float(np.max(np.ptp(x, axis=0))) for x in walls])  # extent, m

    def __call__(self, points: dict[str, np.ndarray]) -> np.ndarray:
        from ..euler.loads import integrate_loads, wall_pressure

        mesh = self.op.mesh
        loads = integrate_loads(mesh, wall_pressure(mesh, self.op.face_flux), self.op.free_stream.pressure,
                                {b: points[b] for b in self.bodies}, parts=False)
        return np.array([loads[b]["force"] + loads[b]["moment"] for b in self.bodies])


def probe_for(op, scenario: dict) -> LoadsProbe | None:
    """A LoadsProbe of the watched bodies (watched_bodies) of the scenario, or None."""
    from ..euler.loads import loaded_bodies

    bodies = watched_bodies(scenario, loaded_bodies(op.mesh))
    return LoadsProbe(op, bodies) if bodies else None


def monitor_for(op, scenario: dict, settings) -> LoadsMonitor | None:
    """The LoadsMonitor of a SpatialOperator's flow (moments about each body's CM at t0,
    world) per the SteadySettings; None when loads_tolerance is 0."""
    probe = probe_for(op, scenario) if settings.loads_tolerance > 0.0 else None
    if probe is None:
        return None
    points = {b: scenario["bodies"][b]["cm_world"] for b in probe.bodies}
    return LoadsMonitor(lambda: probe(points), probe.lengths, settings.loads_tolerance,
                        settings.loads_window, settings.loads_every)
