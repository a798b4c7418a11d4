"""An independent reference for the no-air standard case: planar rigid-body ODEs by scipy.

No DART here. One booster in the xy plane of the fixed core (the case is symmetric
in z, so each ±z spring pair acts in-plane and nothing leaves the plane):

- both joints engaged: nothing moves (gravity is along the line through the two
  joints' axis, and no spring acts yet);
- only the aft joint engaged (after the forward one's time release): a hinge about
  the fixed joint point p, (Izz + m |c - p|²) psi'' = sum_z (x_i - p) × F_i;
- free: m x'' = sum F, Izz psi'' = sum_z (x_i - c) × F_i.

Forces: gravity m g at the CM; each active spring F = alpha (Fmax - K x - C dx/dt)
(push only) along A -> P with A fixed on the core. Phase changes and spring
detachments are solve_ivp events (|psi| = angle; alpha F_release - F = 0;
x - stroke = 0), integrated at rtol 1e-11, each phase restarted from the event state.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

RTOL, ATOL = 1e-11, 1e-13


@dataclass
class PlanarSpring:
    name: str
    anchor: np.ndarray  # (3,) world, fixed on the core
    point_rel: np.ndarray  # (3,) P - CM at psi = 0
    force_max: float
    stiffness: float
    damping: float
    free_length: float
    release_force: float
    stroke: float
    power: float
    active_on: str
    state: str = "inactive"


@dataclass
class PlanarBooster:
    mass: float
    izz: float
    cm0: np.ndarray  # (3,)
    gravity: np.ndarray  # (3,)
    time_joint: tuple[str, float]  # (name, release time)
    angle_joint: tuple[str, np.ndarray, float]  # (name, point, angle rad)
    springs: list[PlanarSpring]
    events: dict[str, float] = field(default_factory=dict)


def _rot(psi: float) -> np.ndarray:
    c, s = np.cos(psi), np.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def booster_from_scenario(scenario: dict, booster: str) -> PlanarBooster:
    body = scenario["bodies"][booster]
    time_joint = angle_joint = None
    for name, j in scenario["joints"].items():
        if j["bodies"][0] != booster:
            continue
        if j["release"]["kind"] == "time":
            time_joint = (name, j["release"]["t"])
        else:
            angle_joint = (name, np.array(j["point_world"], float),
                           np.radians(j["release"]["angle_deg"]))
    cm0 = np.array(body["cm_world"], float)
    springs = [PlanarSpring(n, np.array(s["anchor_world"], float),
                            np.array(s["point_world"], float) - cm0, s["force_max"],
                            s["stiffness"], s["damping"], s["free_length"], s["release_force"],
                            s["stroke"], s["power"], s["active_on"])
               for n, s in scenario["springs"].items() if s["bodies"][1] == booster]
    return PlanarBooster(body["mass"], body["inertia_body"][2][2], cm0,
                         np.array(scenario["environment"]["gravity_world"], float),
                         time_joint, angle_joint, springs)


def _spring_state(s: PlanarSpring, cm, vel, psi, omega):
    """(P, force vector on P, force, extension)."""
    arm = _rot(psi) @ s.point_rel
    point = cm + arm
    gap = point - s.anchor
    r = np.linalg.norm(gap)
    u = gap / r
    v_point = vel + np.cross([0.0, 0.0, omega], arm)
    x, xdot = r - s.free_length, u @ v_point
    force = max(0.0, s.power * (s.force_max - s.stiffness * x - s.damping * xdot))
    return point, force * u, force, x


def _wrench(b: PlanarBooster, cm, vel, psi, omega, about):
    """Total force and z-moment about `about` of gravity and the active springs."""
    force = b.mass * b.gravity
    moment = np.cross(cm - about, force)[2]
    for s in b.springs:
        if s.state == "active":
            point, f, _, _ = _spring_state(s, cm, vel, psi, omega)
            force = force + f
            moment += np.cross(point - about, f)[2]
    return force, moment


def _hinge_pose(b, psi, omega):
    pivot = b.angle_joint[1]
    arm = _rot(psi) @ (b.cm0 - pivot)
    return pivot + arm, np.cross([0.0, 0.0, omega], arm)


def _hinge_rhs(b):
    pivot = b.angle_joint[1]
    i_pivot = b.izz + b.mass * np.sum((b.cm0 - pivot)[:2] ** 2)

    def rhs(t, y):
        cm, vel = _hinge_pose(b, y[0], y[1])
        _, moment = _wrench(b, cm, vel, y[0], y[1], pivot)
        return [y[1], moment / i_pivot]
    return rhs


def _free_rhs(b):
    def rhs(t, y):
        cm, vel = np.array([y[0], y[1], b.cm0[2]]), np.array([y[3], y[4], 0.0])
        force, moment = _wrench(b, cm, vel, y[2], y[5], cm)
        return [y[3], y[4], y[5], force[0] / b.mass, force[1] / b.mass, moment / b.izz]
    return rhs


def _spring_events(b, pose):
    """Event functions, one per active spring and limit; each crosses zero upward."""
    funcs = []
    for s in b.springs:
        if s.state != "active":
            continue
        def force_event(t, y, s=s):
            _, _, force, _ = _spring_state(s, *pose(y))
            return s.power * s.release_force - force
        def stroke_event(t, y, s=s):
            return _spring_state(s, *pose(y))[3] - s.stroke
        for f in (force_event, stroke_event):
            f.terminal, f.direction, f.spring = True, 1.0, s
            funcs.append(f)
    return funcs


def _activate(b: PlanarBooster, event_name: str, t: float, pose0) -> None:
    b.events[event_name] = t
    for s in b.springs:
        if s.state == "inactive" and s.active_on == event_name:
            s.state = "active"
            _, _, force, x = _spring_state(s, *pose0)
            if s.power * s.release_force - force >= 0.0 or x >= s.stroke:
                s.state = "detached"  # alpha = 0: no force at all
                b.events[s.name] = t


def _detach_due(b: PlanarBooster, t: float, pose) -> None:
    """Detach every spring at its limit now: twins (the ±z pair) reach it together."""
    for s in b.springs:
        if s.state == "active":
            _, _, force, x = _spring_state(s, *pose)
            if s.power * s.release_force - force >= -1e-6 or x - s.stroke >= -1e-9:
                s.state = "detached"
                b.events[s.name] = t


def _run_phase(b, rhs, pose, y0, t0, t1, extra_events=()):
    """Integrate until t1 or the first event; mark a detached spring. (t, y, event)."""
    events = list(extra_events) + _spring_events(b, pose)
    sol = solve_ivp(rhs, (t0, t1), y0, method="DOP853", rtol=RTOL, atol=ATOL, events=events)
    for k, times in enumerate(sol.t_events):
        if len(times):
            return sol.t_events[k][0], sol.y_events[k][0], events[k]
    return sol.t[-1], sol.y[:, -1], None


def simulate(b: PlanarBooster, t_end: float) -> dict:
    """Event times and the state (x, y, psi, vx, vy, omega) at t_end."""
    t = b.time_joint[1]
    _activate(b, b.time_joint[0], t, (b.cm0, np.zeros(3), 0.0, 0.0))
    # Hinge phase about the aft joint.
    hinge_pose = lambda y: (*_hinge_pose(b, y[0], y[1]), y[0], y[1])  # noqa: E731
    angle = lambda t, y: abs(y[0]) - b.angle_joint[2]  # noqa: E731
    angle.terminal, angle.direction = True, 1.0
    y = np.array([0.0, 0.0])
    while True:
        t, y, hit = _run_phase(b, _hinge_rhs(b), hinge_pose, y, t, t_end, [angle])
        if hit is None or hit is angle:
            break
        _detach_due(b, t, hinge_pose(y))
    if hit is None:
        cm, vel = _hinge_pose(b, y[0], y[1])
        return {"events": b.events, "state": np.array([*cm[:2], y[0], *vel[:2], y[1]])}
    cm, vel = _hinge_pose(b, y[0], y[1])
    _activate(b, b.angle_joint[0], t, (cm, vel, y[0], y[1]))
    # Free flight: springs until they detach, then ballistic.
    free_pose = lambda y: (np.array([y[0], y[1], b.cm0[2]]),  # noqa: E731
                           np.array([y[3], y[4], 0.0]), y[2], y[5])
    y = np.array([cm[0], cm[1], y[0], vel[0], vel[1], y[1]])
    while t < t_end:
        t, y, hit = _run_phase(b, _free_rhs(b), free_pose, y, t, t_end)
        if hit is None:
            break
        _detach_due(b, t, free_pose(y))
    return {"events": b.events, "state": y}


def hinge_reaction(b: PlanarBooster, t: float) -> np.ndarray:
    """The aft joint's reaction on the booster at time t of the hinge phase, world, N:
    R = m a_cm - (gravity + springs), a_cm = psi'' z x arm - psi'^2 arm."""
    pivot = b.angle_joint[1]
    _activate(b, b.time_joint[0], b.time_joint[1], (b.cm0, np.zeros(3), 0.0, 0.0))
    sol = solve_ivp(_hinge_rhs(b), (b.time_joint[1], t), [0.0, 0.0], method="DOP853",
                    rtol=RTOL, atol=ATOL)
    psi, omega = sol.y[:, -1]
    cm, vel = _hinge_pose(b, psi, omega)
    force, moment = _wrench(b, cm, vel, psi, omega, pivot)
    i_pivot = b.izz + b.mass * np.sum((b.cm0 - pivot)[:2] ** 2)
    arm = cm - pivot
    accel = np.cross([0.0, 0.0, moment / i_pivot], arm) - omega**2 * arm
    return b.mass * accel - force
