"""Checks that span tables: names that must exist, physics that must hold."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from jettison.settings.keys import ScenarioError

Origin = Callable[[str], str]


def cross_check(scenario: dict, origin: Origin) -> None:
    _check_run(scenario, origin)
    _check_bodies(scenario, origin)
    _check_links(scenario, origin)
    _check_participants(scenario, origin)


def _fail(origin: Origin, key: str, value, problem: str) -> None:
    raise ScenarioError(origin(key), key, value, problem)


def _check_run(scenario: dict, origin: Origin) -> None:
    run = scenario["run"]
    if run["t_end"] <= run["t_start"]:
        _fail(origin, "run.t_end", run["t_end"], f"must be after run.t_start = {run['t_start']}")
    if run["coupling_dt"] > run["t_end"] - run["t_start"]:
        _fail(origin, "run.coupling_dt", run["coupling_dt"],
              f"is longer than the run (run.t_end - run.t_start = {run['t_end'] - run['t_start']})")
    ref = run["reference_body"]
    if ref is not None and ref not in scenario["bodies"]:
        _fail(origin, "run.reference_body", ref, f"no such body; bodies: {list(scenario['bodies'])}")


def _check_bodies(scenario: dict, origin: Origin) -> None:
    for name, body in scenario["bodies"].items():
        inertia = np.asarray(body["inertia_body"], dtype=float)
        key = f"bodies.{name}.inertia_body"
        if inertia.shape != (3, 3):
            _fail(origin, key, body["inertia_body"], "must be a 3x3 matrix")
        if not np.allclose(inertia, inertia.T, rtol=1e-12, atol=0.0):
            _fail(origin, key, body["inertia_body"], "must be symmetric")
        eig = np.linalg.eigvalsh(inertia)
        if eig.min() <= 0.0:
            _fail(origin, key, body["inertia_body"], "must be positive definite")
        if eig.sum() - 2.0 * eig.max() < -1e-9 * eig.sum():
            _fail(origin, key, body["inertia_body"],
                  "violates the triangle inequality of principal moments (no rigid body has it)")


def _check_body_names(scenario: dict, origin: Origin, key: str, names: list[str]) -> None:
    for name in names:
        if name not in scenario["bodies"]:
            _fail(origin, key, name, f"no such body; bodies: {list(scenario['bodies'])}")
    if len(names) == 2 and names[0] == names[1]:
        _fail(origin, key, names, "a link needs two different bodies")


def _event_names(scenario: dict) -> set[str]:
    return set(scenario["joints"]) | set(scenario["springs"]) | set(scenario["thrusters"])


def _check_links(scenario: dict, origin: Origin) -> None:
    events = _event_names(scenario)
    for name, joint in scenario["joints"].items():
        _check_body_names(scenario, origin, f"joints.{name}.bodies", joint["bodies"])
        release = joint["release"]
        if release["kind"] == "after_event" and release["event"] not in events:
            _fail(origin, f"joints.{name}.release.event", release["event"],
                  f"no such joint, spring or thruster; known: {sorted(events)}")
        if joint["kind"] == "revolute" and joint["axis_world"] is None:
            _fail(origin, f"joints.{name}.axis_world", None, "a revolute joint needs an axis")
    for name, joint in scenario["joints"].items():
        release = joint["release"]
        if release["kind"] == "relative_angle" and release["angle_deg"] >= 180.0:
            _fail(origin, f"joints.{name}.release.angle_deg", release["angle_deg"],
                  "a rotation magnitude never reaches 180° or more")
    for name, spring in scenario["springs"].items():
        _check_body_names(scenario, origin, f"springs.{name}.bodies", spring["bodies"])
        if np.allclose(spring["anchor_world"], spring["point_world"], rtol=0.0, atol=1e-9):
            _fail(origin, f"springs.{name}.anchor_world", spring["anchor_world"],
                  "coincides with point_world: the spring has no direction")
        if spring["active_on"] not in events:
            _fail(origin, f"springs.{name}.active_on", spring["active_on"],
                  f"no such joint, spring or thruster; known: {sorted(events)}")
    for name, thruster in scenario["thrusters"].items():
        _check_body_names(scenario, origin, f"thrusters.{name}.body", [thruster["body"]])
        table = np.asarray(thruster["thrust_table"], dtype=float)
        if table.ndim != 2 or table.shape[1] != 2 or np.any(np.diff(table[:, 0]) <= 0):
            _fail(origin, f"thrusters.{name}.thrust_table", thruster["thrust_table"],
                  "must be rows [t, thrust] with increasing t")
        if np.any(table[:, 1] < 0):
            _fail(origin, f"thrusters.{name}.thrust_table", thruster["thrust_table"],
                  "thrust must be >= 0 (reverse the direction instead)")


def _check_participants(scenario: dict, origin: Origin) -> None:
    for name, part in scenario["participants"].items():
        key = f"participants.{name}"
        if (part["service"] is None) == (part["entry"] is None):
            _fail(origin, key, part, "give exactly one of `service` or `entry`")
        if part["entry"] is not None and ":" not in part["entry"]:
            _fail(origin, f"{key}.entry", part["entry"], "must be module:Class")


def resolve_springs(scenario: dict) -> None:
    """Fill each spring's force-law keys from [spring_defaults]; all must end up set."""
    defaults = scenario["spring_defaults"]
    for name, spring in scenario["springs"].items():
        for key, value in spring.items():
            if value is None and key in defaults:
                if defaults[key] is None:
                    raise ScenarioError(scenario.get("_file", "scenario"), f"springs.{name}.{key}",
                                        None, "is set neither here nor in [spring_defaults]")
                spring[key] = defaults[key]
