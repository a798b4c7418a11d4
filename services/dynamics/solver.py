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
of each kick as leapfrog does, with h_prev the previous step (0 at the start):

    kick over step n = (h_prev F_old(t_n) + h_n F_new(t_n)) / 2

F_old being the force set just before an event or load change at t_n (for a joint
release it includes the joint's last reaction) and F_new the one after; without an
event both are the same force. Gravity is applied the same way (DART's own gravity
is off). Reported velocities are brought from t - h/2 to t by half a kick.

Run `python -m jettison.services.dynamics.solver SCENARIO` to integrate a scenario
without air to t_end and print the events and each body's motion.
"""

from __future__ import annotations

import numpy as np

from jettison.interface.clearance import ClearancePair
from jettison.interface.shapes import revolution_from_scenario

from . import events as ev
from .joints import build_joints
from .reactions import constraint_wrench, split_among_joints
from .results import BodyState, JointState, SpringState, StepResult
from .springs import ACTIVE, DETACHED, INACTIVE, build_springs
from .thrusters import build_thrusters
from .world import build_world, cross, quaternion_wxyz, restore_state, save_state, step_world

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
        self._h_prev = 0.0
        self.dart_steps = 0  # every DART step taken, bisection probes included
        self._old_pushes: list | None = None
        self.joints = build_joints(scenario, self.bodies, self.world)
        self.springs = build_springs(scenario, self.bodies)
        self.thrusters = build_thrusters(scenario, self.bodies)
        self.internal_dt = float(scenario["dynamics"]["internal_dt"])
        self.tolerance = float(scenario["dynamics"]["event_tolerance"])
        self.event_times: dict[str, float] = {}
        self._loads: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self._applied: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self._history: list[tuple[float, dict]] = [(self.time, self._velocities())]
        self._pairs = _clearance_pairs(scenario, self.joints)
        self._min_clearance: dict[str, dict] = {}
        self._in_contact = {key: False for key in self._pairs}
        self._clearance_now: dict[str, float] = {}
        self._update_clearance([])

    @property
    def time(self) -> float:
        return float(self.world.getTime())

    # -- stepping ---------------------------------------------------------------
    def advance(self, t: float, dt: float,
                loads: dict[str, tuple[np.ndarray, np.ndarray]] | None = None) -> StepResult:
        """Integrate from t to t + dt under `loads` held constant; the state at t + dt."""
        if abs(t - self.time) > 1e-9 * max(1.0, abs(t)):
            raise ValueError(f"advance(t={t}): the solver is at t={self.time}")
        if self._old_pushes is None:
            self._old_pushes = self._pushes()  # with the previous step's loads
        self._loads = _checked_loads(loads or {}, self.bodies)
        found: list[dict] = []
        self._fire_due(found)
        t_end = t + dt
        while t_end - self.time > 1e-12 * max(1.0, abs(t_end)):
            self._internal_step(min(self.internal_dt, t_end - self.time))
            if abs(t_end - self.time) <= 1e-12 * max(1.0, abs(t_end)):
                self.world.setTime(t_end)  # no drift of the clock over many steps
            self._fire_due(found)
        self._update_clearance(found)
        return self._result(found)

    def _internal_step(self, h: float) -> None:
        t0 = self.time
        t_scheduled = self._next_scheduled(t0)
        cut = t_scheduled - t0 <= h
        h = min(h, max(t_scheduled - t0, 0.0))
        start = save_state(self.world, self.bodies)
        before = self._step(h)
        if self._state_condition_flipped():
            def flipped(h_try: float) -> bool:
                restore_state(self.world, self.bodies, start)
                self._step(h_try)
                return self._state_condition_flipped()
            h = ev.earliest_flip(flipped, h, self.tolerance)
            restore_state(self.world, self.bodies, start)
            before = self._step(h)
            cut = False
        if cut:  # land on the scheduled time itself, not t0 + (t_s - t0) in floating point
            self.world.setTime(t_scheduled)
        self._record_step(before, h)

    def _step(self, h: float) -> dict:
        """One DART step of length h under the weighted kick; the velocities before it."""
        before = self._velocities()
        self._apply_forces(h)
        step_world(self.world, self.bodies, h)
        self.dart_steps += 1
        return before

    def _record_step(self, before: dict, h: float) -> None:
        """Keep a step that stands: velocity history, reactions, the kick bookkeeping."""
        self._h_prev, self._old_pushes = h, None
        # A stored velocity is the leapfrog one, at the middle of the step that made it.
        self._history = (self._history + [(self.time - 0.5 * h, self._velocities())])[-4:]
        if h >= SHORT_STEP * self.internal_dt:
            self._update_reactions(before, h)

    def _pushes(self) -> list[tuple[str, np.ndarray, np.ndarray, np.ndarray]]:
        """(body, force_world, point_world, couple_world) of gravity, loads, springs, thrust."""
        pushes = [(n, b.mass * self.gravity_world, b.position_world(), np.zeros(3))
                  for n, b in self.bodies.items() if not b.fixed]
        pushes += [(n, f, self.bodies[n].position_world(), m) for n, (f, m) in self._loads.items()]
        forces = [p for s in self.springs.values() for p in s.pushes(self.bodies)]
        forces += [p for th in self.thrusters.values() for p in th.pushes(self.bodies, self.time)]
        return pushes + [(n, f, p, np.zeros(3)) for n, f, p in forces]

    def _apply_forces(self, h: float) -> None:
        """The leapfrog-weighted kick: (h_prev F_old + h F_new) / (2 h) over this step."""
        self._applied = {}
        new = self._pushes()
        if self._old_pushes is None:  # no event: one force, weight (h_prev + h) / (2 h)
            kicks = ((new, 0.5 * (1.0 + self._h_prev / h)),)
        else:
            kicks = ((new, 0.5), (self._old_pushes, 0.5 * self._h_prev / h))
        for pushes, weight in kicks:
            for name, force, point, couple in pushes:
                self._add(name, weight * force, point, weight * couple)

    def _add(self, name: str, force: np.ndarray, point_world: np.ndarray, couple: np.ndarray):
        body = self.bodies[name]
        if body.fixed:
            return
        body.node.addExtForce(force, point_world, False, False)
        body.node.addExtTorque(couple, False)
        f, m = self._applied.get(name, (np.zeros(3), np.zeros(3)))
        arm = point_world - body.position_world()
        self._applied[name] = (f + force, m + couple + cross(arm, force))

    def _velocities(self) -> dict:
        return {n: (b.velocity_world(), b.angular_velocity_world())
                for n, b in self.bodies.items()}

    # -- events -----------------------------------------------------------------
    def _next_scheduled(self, t0: float) -> float:
        times = [j.release.scheduled_time(self.event_times) for j in self.joints.values()
                 if j.engaged]
        times = [t for t in times if t is not None and t > t0]
        return min(times, default=np.inf)

    def _state_condition_flipped(self) -> bool:
        for joint in self.joints.values():
            if joint.engaged and joint.release.bisectable:
                margin = joint.release.margin(joint)
                if margin is not None and margin >= 0.0:
                    return True
        return any(s.state == ACTIVE and s.detach_margin(self.bodies) >= 0.0
                   for s in self.springs.values())

    def _fire_due(self, found: list[dict]) -> None:
        """Fire every event due now, and those they trigger at once (e.g. alpha = 0)."""
        fired, before = True, None
        while fired:
            fired = False
            for joint in self.joints.values():
                if joint.engaged and self._joint_due(joint):
                    before = self._forces_before(before) + _reaction_pushes(joint)
                    joint.disengage(self.world)
                    self._record(found, ev.JOINT_RELEASE, joint.name, joint.bodies)
                    fired = True
            for spring in self.springs.values():
                if spring.state == ACTIVE and spring.detach_margin(self.bodies) >= 0.0:
                    before = self._forces_before(before)
                    spring.state = DETACHED
                    self._record(found, ev.SPRING_DETACH, spring.name,
                                 [spring.body_a, spring.body_p])
                    fired = True

        if before is not None:
            self._old_pushes = before

    def _forces_before(self, before: list | None) -> list:
        """The force set just before this step boundary's first event."""
        if before is not None:
            return before
        return self._pushes() if self._old_pushes is None else self._old_pushes

    def _joint_due(self, joint) -> bool:
        t = self.time
        scheduled = joint.release.scheduled_time(self.event_times)
        # Within half the event tolerance it is due now: a DART step of nanoseconds would
        # turn the joints' drift correction (error / h) into a spurious velocity.
        if scheduled is not None and scheduled <= t + 0.5 * self.tolerance:
            return True
        margin = joint.release.margin(joint)
        return margin is not None and margin >= 0.0

    def _record(self, found: list[dict], kind: str, name: str, bodies: list[str]) -> None:
        """Log an event and start what waits on it (springs, thrusters, after_event).

        The named events others wait on are a joint's release, a spring's detachment
        and a thruster's ignition; a spring's activation is logged only."""
        t = self.time
        found.append(ev.event(t, kind, name, bodies))
        if kind == ev.SPRING_ACTIVATE:
            return
        self.event_times.setdefault(name, t)
        for spring in self.springs.values():
            if spring.state == INACTIVE and spring.active_on == name:
                spring.state = ACTIVE
                self._record(found, ev.SPRING_ACTIVATE, spring.name,
                             [spring.body_a, spring.body_p])
        for thruster in self.thrusters.values():
            if thruster.t_ignition is None and thruster.ignite_on == name:
                thruster.t_ignition = t
                self._record(found, ev.THRUSTER_IGNITION, thruster.name, [thruster.body])

    # -- reactions, clearance, results ------------------------------------------
    def _update_reactions(self, before: dict, h: float) -> None:
        for name, body in self.bodies.items():
            if body.fixed:
                continue
            touching = [j for j in self.joints.values()
                        if j.engaged and body in (j.body0, j.body1)]
            owned = [j for j in touching if j.body0 is body or j.body0.fixed]
            if not owned:
                continue
            applied = self._applied.get(name, (np.zeros(3), np.zeros(3)))
            wrench = constraint_wrench(body, np.zeros(3), applied, before[name], h)
            split = split_among_joints(body, touching, wrench)
            for joint in owned:
                joint.reaction_force_world, joint.reaction_moment_world = split[joint.name]

    def _update_clearance(self, found: list[dict]) -> None:
        t = self.time
        for key, (name_a, name_b, pair) in self._pairs.items():
            a, b = self.bodies[name_a], self.bodies[name_b]
            value = pair((a.position_world(), a.rotation_world()),
                         (b.position_world(), b.rotation_world()))
            self._clearance_now[key] = value
            best = self._min_clearance.get(key)
            if best is None or value < best["value"]:
                self._min_clearance[key] = {"value": value, "t": t}
            separating = any(not j.engaged for j in self.joints.values()
                             if {j.body0.name, j.body1.name} == {name_a, name_b})
            if value <= 0.0 and separating and not self._in_contact[key]:
                found.append(ev.event(t, ev.CONTACT, key, [name_a, name_b]))
            self._in_contact[key] = value <= 0.0 and separating

    def _accelerations(self) -> dict:
        """Finite differences of the mid-step velocities, over at least internal_dt / 2."""
        t1, v1 = self._history[-1]
        t0, v0 = self._history[0]
        for t_k, v_k in reversed(self._history[:-1]):
            if t1 - t_k >= 0.5 * self.internal_dt:
                t0, v0 = t_k, v_k
                break
        if t1 <= t0:
            return {n: (np.zeros(3), np.zeros(3)) for n in self.bodies}
        return {n: ((v1[n][0] - v0[n][0]) / (t1 - t0), (v1[n][1] - v0[n][1]) / (t1 - t0))
                for n in self.bodies}

    def current(self) -> StepResult:
        """The state now, without advancing (the initial stage publishes it at t0)."""
        return self._result([])

    def _result(self, found: list[dict]) -> StepResult:
        accelerations = self._accelerations()
        bodies = {}
        for name, b in self.bodies.items():
            rotation, omega = b.rotation_world(), b.angular_velocity_world()
            acc, alpha = accelerations[name]
            # Stored velocities are at t - h_prev/2 (leapfrog): half a kick to t.
            lag = self.time - self._history[-1][0]
            velocity = b.velocity_world() + lag * acc
            omega = omega + lag * alpha
            bodies[name] = BodyState(b.position_world(), quaternion_wxyz(rotation),
                                     velocity, omega, rotation.T @ omega, acc, alpha)
        springs = {n: SpringState(**s.report(self.bodies)) for n, s in self.springs.items()}
        joints = {n: JointState(j.engaged, j.reaction_force_world.copy(),
                                j.reaction_moment_world.copy()) for n, j in self.joints.items()}
        return StepResult(self.time, bodies, springs, joints, found,
                          dict(self._clearance_now))

    def summary_extra(self) -> dict:
        """{"min_clearance": {"A-B": {"value": m, "t": s}}} over the run so far."""
        return {"min_clearance": {k: dict(v) for k, v in self._min_clearance.items()}}


def _reaction_pushes(joint) -> list:
    """A joint's last reaction as a push on both bodies: part of F_old at its release."""
    point = joint.body0.point_world(joint.point_body0)
    force, couple = joint.reaction_force_world, joint.reaction_moment_world
    return [(joint.body0.name, force, point, couple), (joint.body1.name, -force, point, -couple)]


def _clearance_pairs(scenario: dict, joints: dict) -> dict:
    """A ClearancePair for every pair of bodies that a joint joins, keyed "A-B"."""
    pairs = {}
    for joint in joints.values():
        name_a, name_b = joint.bodies
        key = f"{name_a}-{name_b}"
        if key in pairs or f"{name_b}-{name_a}" in pairs:
            continue
        tables = [scenario["bodies"][n] for n in (name_a, name_b)]
        if any(t["shape"]["kind"] != "revolution" for t in tables):
            continue  # clearance is computed for bodies of revolution only
        shapes = [revolution_from_scenario(t["shape"], t["cm_world"]) for t in tables]
        pairs[key] = (name_a, name_b, ClearancePair(*shapes))
    return pairs


def _checked_loads(loads: dict, bodies: dict) -> dict:
    checked = {}
    for name, (force, moment) in loads.items():
        if name not in bodies:
            raise ValueError(f"loads[{name!r}]: no such body; bodies: {list(bodies)}")
        checked[name] = (np.asarray(force, float).reshape(3), np.asarray(moment, float).reshape(3))
    return checked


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


def _report(scenario: dict, result: StepResult, events: list[dict]) -> str:
    """Events and, per free body, its motion relative to the reference body at t_end."""
    from .world import rotation_from_wxyz
    lines = [f"{e['t']:.7f} s  {e['kind']:<18} {e['name']:<24} {e['bodies']}" for e in events]
    reference = scenario["run"]["reference_body"]
    ref = result.bodies[reference] if reference else None
    lines.append(f"at t = {result.t:.4f} s, relative to {reference or 'world'}"
                 " (reference frame, its CM):")
    for name, b in result.bodies.items():
        if scenario["bodies"][name]["fixed"]:
            continue
        rot = rotation_from_wxyz(ref.orientation_wxyz) if ref else np.eye(3)
        dx = rot.T @ (b.position_world - (ref.position_world if ref else 0.0))
        dv = rot.T @ (b.velocity_world - (ref.velocity_world if ref else 0.0))
        lines.append(f"  {name:<16} dX {dx[0]:+.6f} m  dY {dx[1]:+.6f} m  dVx {dv[0]:+.6f} m/s"
                     f"  dVy {dv[1]:+.6f} m/s  yaw rate r {b.angular_velocity_body[2]:+.6f} rad/s")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    import sys

    from jettison.scenario import load_scenario
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m jettison.services.dynamics.solver SCENARIO.toml")
        return 2
    scenario = load_scenario(args[0])
    solver = DynamicsSolver(scenario)
    result, events = run_to_end(solver, scenario)
    print(_report(scenario, result, events))
    for key, v in solver.summary_extra()["min_clearance"].items():
        print(f"  min clearance {key}: {v['value']:.5f} m at t = {v['t']:.4f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
