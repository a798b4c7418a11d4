"""Clearance between joined bodies of revolution: the value now, the minimum, contact events.

Every pair of bodies that a joint joins gets a ClearancePair (the exact signed
distance of jettison.interface.clearance), keyed "A-B" after the first joint that
names them. A contact event is logged when the clearance of a pair that has begun
to separate (one of its joints released) reaches zero, once per touch.
"""

from __future__ import annotations

from jettison.interface.clearance import ClearancePair
from jettison.interface.shapes import revolution_from_scenario

from . import events as ev


def clearance_pairs(scenario: dict, joints: dict) -> dict[str, tuple[str, str, ClearancePair]]:
    """{"A-B": (A, B, ClearancePair)} for every pair of bodies of revolution a joint joins."""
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


class ContactTracker:
    """The clearance of each joined pair: now (m), its minimum so far and when, contact."""

    def __init__(self, scenario: dict, joints: dict):
        self.pairs = clearance_pairs(scenario, joints)
        self.now: dict[str, float] = {}
        self.minimum: dict[str, dict] = {}  # {"A-B": {"value": m, "t": s}}
        self._in_contact = {key: False for key in self.pairs}

    def update(self, t: float, bodies: dict, joints: dict, found: list[dict]) -> None:
        """Measure every pair at t; append a contact event to `found` where a touch begins."""
        for key, (name_a, name_b, pair) in self.pairs.items():
            a, b = bodies[name_a], bodies[name_b]
            value = pair((a.position_world(), a.rotation_world()),
                         (b.position_world(), b.rotation_world()))
            self.now[key] = value
            best = self.minimum.get(key)
            if best is None or value < best["value"]:
                self.minimum[key] = {"value": value, "t": t}
            separating = any(not j.engaged for j in joints.values()
                             if {j.body0.name, j.body1.name} == {name_a, name_b})
            if value <= 0.0 and separating and not self._in_contact[key]:
                found.append(ev.event(t, ev.CONTACT, key, [name_a, name_b]))
            self._in_contact[key] = value <= 0.0 and separating
