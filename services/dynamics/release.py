"""Joint release conditions, one named variant per scenario `release.kind`.

Two families:
- scheduled: the release time is known in advance once its trigger has happened
  (`time`: t >= t_release; `after_event`: t >= t_event + delay; `never`);
- state: a margin g(state) that is < 0 while the joint holds and >= 0 once it must
  break; the solver locates g = 0 inside the internal step by bisection
  (`relative_angle`), or takes the reaction of a whole step (`reaction_force`,
  a step quantity in a time-stepping method: located to one internal step).

`make_release(table)` picks the variant whose `name` is the scenario's `kind`.
"""

from __future__ import annotations

import numpy as np

from jettison.interface.products import dot3, mat_t_mat, norm


class Release:
    """A release condition; `name` is the scenario's `release.kind`."""

    name = ""
    #: True when the margin is a function of the state alone, so bisection on the
    #: step size finds its zero; False when it is a per-step quantity.
    bisectable = True

    def __init__(self, table: dict):
        """Read the variant's keys from its scenario table (none here)."""

    def scheduled_time(self, event_times: dict[str, float]) -> float | None:
        """Release time once known (None: not scheduled, or state-driven)."""
        return None

    def margin(self, joint) -> float | None:
        """g >= 0 once the joint must break (None: not state-driven)."""
        return None


class TimeRelease(Release):
    """Breaks at t >= t_release."""

    name = "time"

    def __init__(self, table: dict):
        self.t = float(table["t"])

    def scheduled_time(self, event_times):
        return self.t


class AfterEventRelease(Release):
    """Breaks `delay` seconds after the named event (a joint, spring or thruster)."""

    name = "after_event"

    def __init__(self, table: dict):
        self.event, self.delay = table["event"], float(table["delay"])

    def scheduled_time(self, event_times):
        t_event = event_times.get(self.event)
        return None if t_event is None else t_event + self.delay


class NeverRelease(Release):
    """Holds for the whole run."""

    name = "never"


def twist_angle(rotation: np.ndarray, axis: np.ndarray) -> float:
    """Signed rotation angle about a unit axis (swing-twist split), rad, in (-pi, pi).

    For the quaternion q = (w, v) of R the twist about a is 2 atan2(v . a, w); with
    4 w v = (R32 - R23, R13 - R31, R21 - R12) = d and 4 w^2 = 1 + tr R, that is
    2 atan2(d . a, 1 + tr R) (w > 0: the relative rotation stays below 180 deg).
    """
    d = np.array([rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0],
                  rotation[1, 0] - rotation[0, 1]])
    return 2.0 * float(np.arctan2(dot3(d, axis), 1.0 + np.trace(rotation)))


class RelativeAngleRelease(Release):
    """Breaks when |psi_0 - psi_1| >= angle: the rotation of bodies[0] relative to
    bodies[1] (from their relative pose at t = 0) about `axis` of bodies[1]'s frame.
    The magnitude is used, so mirror-image boosters both release (paper's C_sep2)."""

    name = "relative_angle"

    def __init__(self, table: dict):
        axis = np.asarray(table["axis"], dtype=float)
        self.axis = axis / norm(axis)
        self.angle = np.radians(float(table["angle_deg"]))

    def margin(self, joint):
        r0, r1 = joint.body0.rotation_world(), joint.body1.rotation_world()
        relative = mat_t_mat(joint.initial_relative_rotation, mat_t_mat(r1, r0))
        return abs(twist_angle(relative, self.axis)) - self.angle


class ReactionForceRelease(Release):
    """A bolt: breaks once the joint's reaction force magnitude reaches `force`."""

    name = "reaction_force"
    bisectable = False

    def __init__(self, table: dict):
        self.force = float(table["force"])

    def margin(self, joint):
        return norm(joint.reaction_force_world) - self.force


VARIANTS = {cls.name: cls for cls in
            (TimeRelease, AfterEventRelease, NeverRelease, RelativeAngleRelease,
             ReactionForceRelease)}


def make_release(table: dict) -> Release:
    """The release variant named by `table["kind"]`."""
    kind = table["kind"]
    if kind not in VARIANTS:
        raise ValueError(f"release.kind = {kind!r}: unknown (known: {sorted(VARIANTS)})")
    return VARIANTS[kind](table)
