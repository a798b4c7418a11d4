"""Watches the bodies' states and warns when two joined bodies come too close.

It uses nothing but `jettison.interface` (and `jettison.settings` for its [safety]
declaration, settings.py): it reads state/<body>, computes the
minimum distance between the surfaces of each pair of bodies that a joint joins,
publishes it on monitor/clearance/<pair>, and publishes a `clearance_warning`
event on events/clearance_monitor the first time a pair falls below the
scenario's [safety] min_clearance. It is an observer: not in the lockstep, so it
can attach to a run that is already going.
"""

from __future__ import annotations

import numpy as np

from jettison.interface import messages, topics
from jettison.interface.clearance import joined_pairs
from jettison.interface.frames import quat_to_matrix
from jettison.interface.participant import Participant, RunContext
from jettison.settings import from_table

from .settings import SafetySettings


def monitor_topic(pair: str) -> str:
    return f"monitor/clearance/{pair}"


class ClearanceMonitor(Participant):
    reads = ("state/*",)
    writes = ("monitor/clearance/*", "events/clearance_monitor")
    observer = True
    software = "jettison clearance monitor"
    linger_s = 2.0  # the final status may overtake the last states: wait for them
    settle_links_s = 0.5  # it attaches to runs already going (Participant.settle_links_s)

    def setup(self, run: RunContext) -> None:
        self.run = run
        self.threshold = from_table(SafetySettings, run.scenario["safety"]).min_clearance
        self.pairs = joined_pairs(run.scenario)
        self.states: dict[str, dict] = {}
        self.minimum: dict[str, tuple[float, float]] = {}  # pair -> (distance, t)
        self.warned: set[str] = set()
        self.last_t: dict[str, float] = {}

    def settled(self) -> bool:
        """Every pair has been checked at t_end."""
        return all(self.last_t.get(pair, -1.0) >= self.run.t_end - 1e-9 for pair in self.pairs)

    def on_sample(self, suffix: str, payload: bytes) -> None:
        state = messages.decode(payload)
        self.states[state["body"]] = state
        for pair, (a, b, clearance) in self.pairs.items():
            if state["body"] in (a, b) and self._same_step(a, b):
                self._check(pair, a, b, clearance)

    def _same_step(self, a: str, b: str) -> bool:
        sa, sb = self.states.get(a), self.states.get(b)
        return sa is not None and sb is not None and sa["step"] == sb["step"]

    def _check(self, pair: str, a: str, b: str, clearance) -> None:
        sa, sb = self.states[a], self.states[b]
        distance = clearance(pose(sa), pose(sb))
        step, t = sa["step"], sa["t"]
        self.last_t[pair] = t
        if pair not in self.minimum or distance < self.minimum[pair][0]:
            self.minimum[pair] = (distance, t)
        self.run.publish(monitor_topic(pair), messages.make(
            "jettison.Clearance", pair=pair, distance=distance), step=step, t=t)
        if distance < self.threshold and pair not in self.warned:
            self.warned.add(pair)
            self.run.publish(topics.events("clearance_monitor"), messages.make(
                "jettison.Event", kind="clearance_warning", name=pair, event_t=t, bodies=[a, b],
                detail={"distance": distance, "threshold": self.threshold}), step=step, t=t)


def pose(state: dict) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(state["position_world"]), quat_to_matrix(state["orientation_wxyz"])
