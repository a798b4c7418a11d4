"""Events and how they are located inside an internal step.

An event record is a plain dict {"t", "kind", "name", "bodies"}: kind is one of
joint_release, spring_detach, spring_activate, thruster_ignition, contact.

A state condition flips between the start and the end of a step of length h.
`earliest_flip` finds the shortest substep h* in (0, h] after which some condition
has flipped, by bisection: `flipped(h')` redoes the step from the saved start
state with length h'. Bisection assumes a single crossing inside the step; the
answer brackets the crossing to `tolerance`.
"""

from __future__ import annotations

from collections.abc import Callable

JOINT_RELEASE = "joint_release"
SPRING_DETACH = "spring_detach"
SPRING_ACTIVATE = "spring_activate"
THRUSTER_IGNITION = "thruster_ignition"
CONTACT = "contact"


def event(t: float, kind: str, name: str, bodies: list[str]) -> dict:
    return {"t": float(t), "kind": kind, "name": name, "bodies": list(bodies)}


def earliest_flip(flipped: Callable[[float], bool], h: float, tolerance: float) -> float:
    """Smallest substep h* (to `tolerance`) with flipped(h*) true; flipped(h) must be true."""
    lo, hi = 0.0, h
    while hi - lo > tolerance:
        mid = 0.5 * (lo + hi)
        if flipped(mid):
            hi = mid
        else:
            lo = mid
    return hi
