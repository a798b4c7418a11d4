"""Mechanisms (mechanisms.py) alone, on stand-in joints, springs and thrusters.

Expectations from the documented rules: a joint whose scheduled time is due is
released; the force set's F_old is taken before it lets go (its last reaction on
both bodies, equal and opposite); its release activates the springs that wait on
it (logged), ignites the thrusters that wait on it, and starts the clock of an
after_event release, which fires once its delay has passed.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from jettison.services.dynamics import events as ev
from jettison.services.dynamics.mechanisms import Mechanisms
from jettison.services.dynamics.springs import ACTIVE, INACTIVE


class Scheduled:
    """A release at a fixed time, or `delay` after a named event."""

    bisectable = False

    def __init__(self, time=None, after=None, delay=0.0):
        self.time, self.after, self.delay = time, after, delay

    def scheduled_time(self, event_times):
        if self.after is None:
            return self.time
        return event_times[self.after] + self.delay if self.after in event_times else None

    def margin(self, joint):
        return None


class StandInJoint:
    def __init__(self, name, release, reaction):
        body = SimpleNamespace(name="core", point_world=lambda offset: np.array([1.0, 0.0, 0.0]))
        other = SimpleNamespace(name="booster")
        self.name, self.release, self.engaged = name, release, True
        self.body0, self.body1, self.point_body0 = body, other, np.zeros(3)
        self.bodies = ["core", "booster"]
        self.reaction_force_world, self.reaction_moment_world = reaction, np.zeros(3)

    def disengage(self, world):
        self.engaged = False


def test_a_release_starts_what_waits_on_it():
    fore = StandInJoint("fore", Scheduled(time=0.5), np.array([0.0, 40.0, 0.0]))
    aft = StandInJoint("aft", Scheduled(after="fore", delay=0.2), np.zeros(3))
    spring = SimpleNamespace(name="S1", state=INACTIVE, active_on="fore", body_a="core", body_p="booster",
                             detach_margin=lambda bodies: -1.0)
    thruster = SimpleNamespace(name="T1", t_ignition=None, ignite_on="fore", body="booster")
    mechanisms = Mechanisms({"fore": fore, "aft": aft}, {"S1": spring}, {"T1": thruster}, 1e-6)
    changes = []

    def before_change(extra):
        changes.append((fore.engaged, extra))

    found = []
    assert mechanisms.next_scheduled(0.0) == 0.5
    mechanisms.fire_due(0.4, None, {}, found, before_change)
    assert found == [] and changes == []
    mechanisms.fire_due(0.5, None, {}, found, before_change)
    assert [(e["kind"], e["name"]) for e in found] == [
        (ev.JOINT_RELEASE, "fore"), (ev.SPRING_ACTIVATE, "S1"), (ev.THRUSTER_IGNITION, "T1")]
    assert spring.state == ACTIVE and thruster.t_ignition == 0.5
    (engaged_then, extra), = changes
    assert engaged_then  # F_old is taken while the joint still holds
    assert [(p[0], p[1][1]) for p in extra] == [("core", 40.0), ("booster", -40.0)]
    assert mechanisms.next_scheduled(0.5) == 0.5 + 0.2 and aft.engaged
    mechanisms.fire_due(0.7, None, {}, found, before_change)
    assert not aft.engaged and found[-1]["name"] == "aft"
