"""The joints, springs and thrusters as a whole: which event is due, and what it starts.

A joint is released when its release condition holds: a scheduled one (time,
after_event) at its time, a state condition (relative angle, reaction force) when
its margin reaches zero. A spring detaches when its detach margin reaches zero. An
event that others wait on (a joint's release, a spring's detachment, a thruster's
ignition) activates the springs and ignites the thrusters that name it, and starts
the clocks of the after_event releases; a spring's activation is logged only.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from . import events as ev
from .forces import reaction_pushes
from .kick import Push
from .springs import ACTIVE, DETACHED, INACTIVE


class Mechanisms:
    """The scenario's joints, springs and thrusters, and the time of each named event."""

    def __init__(self, joints: dict, springs: dict, thrusters: dict, tolerance: float):
        self.joints, self.springs, self.thrusters = joints, springs, thrusters
        self.tolerance = tolerance  # s, how closely a state condition's flip is located
        self.event_times: dict[str, float] = {}

    def next_scheduled(self, t0: float) -> float:
        """The earliest scheduled release after t0 (inf if none)."""
        times = [j.release.scheduled_time(self.event_times) for j in self.joints.values()
                 if j.engaged]
        times = [t for t in times if t is not None and t > t0]
        return min(times, default=np.inf)

    def condition_flipped(self, bodies: dict) -> bool:
        """Whether some state condition (a bisectable release, a spring detachment) holds now."""
        for joint in self.joints.values():
            if joint.engaged and joint.release.bisectable:
                margin = joint.release.margin(joint)
                if margin is not None and margin >= 0.0:
                    return True
        return any(s.state == ACTIVE and s.detach_margin(bodies) >= 0.0
                   for s in self.springs.values())

    def fire_due(self, t: float, world, bodies: dict, found: list[dict],
                 before_change: Callable[[list[Push]], None]) -> None:
        """Fire every event due at t, and those they trigger at once (e.g. alpha = 0).

        `before_change(extra)` is called just before each change of the force set, with
        the forces that the change ends outside the set (a released joint's reaction)."""
        fired = True
        while fired:
            fired = False
            for joint in self.joints.values():
                if joint.engaged and self._joint_due(joint, t):
                    before_change(reaction_pushes(joint))
                    joint.disengage(world)
                    self._record(found, t, ev.JOINT_RELEASE, joint.name, joint.bodies)
                    fired = True
            for spring in self.springs.values():
                if spring.state == ACTIVE and spring.detach_margin(bodies) >= 0.0:
                    before_change([])
                    spring.state = DETACHED
                    self._record(found, t, ev.SPRING_DETACH, spring.name,
                                 [spring.body_a, spring.body_p])
                    fired = True

    def _joint_due(self, joint, t: float) -> bool:
        scheduled = joint.release.scheduled_time(self.event_times)
        # Within half the event tolerance it is due now: a DART step of nanoseconds would
        # turn the joints' drift correction (error / h) into a spurious velocity.
        if scheduled is not None and scheduled <= t + 0.5 * self.tolerance:
            return True
        margin = joint.release.margin(joint)
        return margin is not None and margin >= 0.0

    def _record(self, found: list[dict], t: float, kind: str, name: str, bodies: list[str]) -> None:
        """Log an event and start what waits on it (springs, thrusters, after_event)."""
        found.append(ev.event(t, kind, name, bodies))
        if kind == ev.SPRING_ACTIVATE:
            return
        self.event_times.setdefault(name, t)
        for spring in self.springs.values():
            if spring.state == INACTIVE and spring.active_on == name:
                spring.state = ACTIVE
                self._record(found, t, ev.SPRING_ACTIVATE, spring.name,
                             [spring.body_a, spring.body_p])
        for thruster in self.thrusters.values():
            if thruster.t_ignition is None and thruster.ignite_on == name:
                thruster.t_ignition = t
                self._record(found, t, ev.THRUSTER_IGNITION, thruster.name, [thruster.body])
