"""DynamicsSolver: rigid bodies, releasable joints, spring ejectors and thrusters on DART.

`advance(t, dt, loads)` moves the world from t to t + dt in internal DART steps of
[dynamics].internal_dt (a shorter last one if dt is not a multiple). The external
loads {body: (force_world, moment_world about the CM)} are held over the step and
re-applied before every DART step, since DART clears external forces after each.

Events are not quantised to the step: a scheduled release (time, after_event) cuts
the step at its time; a state condition (relative angle, spring detachment) that
flips inside a step is located by bisection on the step length from the saved
start state, the step redone up to the event, and the rest of the step continues
with the joint removed or the spring detached.

Time stepping. DART's step is semi-implicit Euler: v += h a(x); x += h v. That is
leapfrog with the stored velocity read as v(t - h/2), so started from v(t0) as
given, or kicked across a force jump with the new force over the whole step, it is
first order: from rest it runs h/2 ahead (on the standard case every event came
5e-5 s early at h = 1e-4). The solver keeps it second order by weighting the force
of each kick as leapfrog does (kick.py), with h_prev the previous step (0 at the start):

    kick over step n = (h_prev F_old(t_n) + h_n F_new(t_n)) / 2

F_old being the force set just before an event or load change at t_n (for a joint
release it includes the joint's last reaction) and F_new the one after; without an
event both are the same force. Gravity is applied the same way (DART's own gravity
is off). Reported velocities are brought from t - h/2 to t by half a kick (midstep.py).

The parts: forces.py (the force set and applying a kick), mechanisms.py (which
event is due and what it starts), contact.py (clearance), reactions.py (joint
reactions), report.py (the command-line report).
"""

from __future__ import annotations

import numpy as np

from jettison.interface.frames import matrix_to_quat
from jettison.interface.products import mat_t_vec

from . import events as ev
from .contact import ContactTracker
from .forces import apply_kick, checked_loads, force_set
from .joints import build_joints
from .kick import LeapfrogKick, Push
from .mechanisms import Mechanisms
from .midstep import MidStepVelocities, Velocities, velocities_of
from .reactions import update_joint_reactions
from .results import BodyState, JointState, SpringState, StepResult
from .settings import DynamicsSettings
from .springs import build_springs
from .thrusters import build_thrusters
from .world import build_world, restore_state, save_state, step_world

#: A recorded step shorter than this fraction of internal_dt does not update the
#: reactions: its finite-difference accelerations are dominated by DART's drift
#: correction, which scales like error / h^2.
SHORT_STEP = 0.25


class DynamicsSolver:
    """The multibody model of a scenario (a resolved `load_scenario` dict)."""

    def __init__(self, scenario: dict):
        self.world, self.bodies = build_world(scenario)
        self.gravity_world = np.asarray(scenario["environment"]["gravity_world"], float)
        self.world.setGravity(np.zeros(3))  # applied as a weighted kick, see above
        self.kick = LeapfrogKick()
        self.dart_steps = 0  # every DART step taken, bisection probes included
        self.joints = build_joints(scenario, self.bodies, self.world)
        self.springs = build_springs(scenario, self.bodies)
        self.thrusters = build_thrusters(scenario, self.bodies)
        settings = DynamicsSettings.from_scenario(scenario)
        self.internal_dt = settings.internal_dt
        self.mechanisms = Mechanisms(self.joints, self.springs, self.thrusters, settings.event_tolerance)
        self._loads: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self._applied: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self._history = MidStepVelocities(self.time, velocities_of(self.bodies))
        self.contact = ContactTracker(scenario, self.joints)
        self.contact.update(self.time, self.bodies, self.joints, [])

    @property
    def time(self) -> float:
        return float(self.world.getTime())

    # -- stepping ---------------------------------------------------------------
    def advance(self, t: float, dt: float,
                loads: dict[str, tuple[np.ndarray, np.ndarray]] | None = None) -> StepResult:
        """Integrate from t to t + dt under `loads` held constant; the state at t + dt."""
        if abs(t - self.time) > 1e-9 * max(1.0, abs(t)):
            raise ValueError(f"advance(t={t}): the solver is at t={self.time}")
        self.kick.before_change(self._pushes)  # with the previous step's loads
        self._loads = checked_loads(loads or {}, self.bodies)
        found: list[dict] = []
        self._fire_due(found)
        t_end = t + dt
        while t_end - self.time > 1e-12 * max(1.0, abs(t_end)):
            self._internal_step(min(self.internal_dt, t_end - self.time))
            if abs(t_end - self.time) <= 1e-12 * max(1.0, abs(t_end)):
                self.world.setTime(t_end)  # no drift of the clock over many steps
            self._fire_due(found)
        self.contact.update(self.time, self.bodies, self.joints, found)
        return self._result(found)

    def _internal_step(self, h: float) -> None:
        t0 = self.time
        t_scheduled = self.mechanisms.next_scheduled(t0)
        cut = t_scheduled - t0 <= h
        h = min(h, max(t_scheduled - t0, 0.0))
        start = save_state(self.world, self.bodies)
        before = self._step(h)
        if self.mechanisms.condition_flipped(self.bodies):
            def flipped(h_try: float) -> bool:
                restore_state(self.world, self.bodies, start)
                self._step(h_try)
                return self.mechanisms.condition_flipped(self.bodies)
            h = ev.earliest_flip(flipped, h, self.mechanisms.tolerance)
            restore_state(self.world, self.bodies, start)
            before = self._step(h)
            cut = False
        if cut:  # land on the scheduled time itself, not t0 + (t_s - t0) in floating point
            self.world.setTime(t_scheduled)
        self._record_step(before, h)

    def _step(self, h: float) -> Velocities:
        """One DART step of length h under the weighted kick; the velocities before it."""
        before = velocities_of(self.bodies)
        self._applied = apply_kick(self.bodies, self.kick.weighted(self._pushes(), h))
        step_world(self.world, self.bodies, h)
        self.dart_steps += 1
        return before

    def _record_step(self, before: Velocities, h: float) -> None:
        """Keep a step that stands: velocity history, reactions, the kick bookkeeping."""
        self.kick.step_stands(h)
        # A stored velocity is the leapfrog one, at the middle of the step that made it.
        self._history.add(self.time - 0.5 * h, velocities_of(self.bodies))
        if h >= SHORT_STEP * self.internal_dt:
            update_joint_reactions(self.bodies, self.joints, self._applied, before, h)

    def _pushes(self) -> list[Push]:
        return force_set(self.bodies, self.gravity_world, self._loads, self.springs,
                         self.thrusters, self.time)

    def _fire_due(self, found: list[dict]) -> None:
        def before_change(extra: list[Push]) -> None:
            self.kick.before_change(self._pushes, extra)
        self.mechanisms.fire_due(self.time, self.world, self.bodies, found, before_change)

    # -- results ----------------------------------------------------------------
    def current(self) -> StepResult:
        """The state now, without advancing (the initial stage publishes it at t0)."""
        return self._result([])

    def _result(self, found: list[dict]) -> StepResult:
        accelerations = self._history.accelerations(0.5 * self.internal_dt)
        # Stored velocities are at t - h_prev/2 (leapfrog): half a kick to t.
        lag = self.time - self._history.latest_t
        bodies = {name: _body_state(b, *accelerations[name], lag) for name, b in self.bodies.items()}
        springs = {n: SpringState(**s.report(self.bodies)) for n, s in self.springs.items()}
        joints = {n: JointState(j.engaged, j.reaction_force_world.copy(),
                                j.reaction_moment_world.copy()) for n, j in self.joints.items()}
        return StepResult(self.time, bodies, springs, joints, found, dict(self.contact.now))

    def summary_extra(self) -> dict:
        """{"min_clearance": {"A-B": {"value": m, "t": s}}} over the run so far."""
        return {"min_clearance": {k: dict(v) for k, v in self.contact.minimum.items()}}


def _body_state(body, acc: np.ndarray, alpha: np.ndarray, lag: float) -> BodyState:
    """A body's reported state, its velocities brought forward by `lag` s of acceleration."""
    rotation = body.rotation_world()
    velocity = body.velocity_world() + lag * acc
    omega = body.angular_velocity_world() + lag * alpha
    return BodyState(body.position_world(), matrix_to_quat(rotation), velocity, omega,
                     mat_t_vec(rotation, omega), acc, alpha)


def run_to_end(solver: DynamicsSolver, scenario: dict,
               loads: dict | None = None) -> tuple[StepResult, list[dict]]:
    """Advance in coupling steps from t_start to t_end; the last result and every event."""
    run = scenario["run"]
    t, t_end, dt = run["t_start"], run["t_end"], run["coupling_dt"]
    events, result = [], None
    while t_end - t > 1e-12 * max(1.0, t_end):
        step = min(dt, t_end - t)
        result = solver.advance(t, step, loads or {})
        events += result.events
        t = result.t
    return result, events


if __name__ == "__main__":  # the documented command; the report lives in report.py
    from jettison.services.dynamics.report import main

    raise SystemExit(main())
