"""Symmetry planes of the CFD's reduced domain must be symmetries of the whole scenario.

`[cfd] symmetry = ["y"]` solves the air on y >= 0 alone and gives each body left out
the mirror image of its partner's loads (services/cfd/mesh/symmetry.py). The mesher
checks the bodies' shapes and poses, but only at the poses it meshes: a scenario whose
dynamics is not mirror-symmetric (one spring 2 % stronger, one anchor moved in z, a
gravity or free stream across the plane) starts symmetric and fails minutes later, at
the first remesh after the poses have parted, or it runs on with loads that no longer
belong to its bodies. This module refuses such a scenario before anything runs: every
body, joint, spring and thruster must have a mirror partner (itself, for one on the
plane) with the same settings, and gravity and the free stream must lie in the plane.

Mirror M about the plane k = 0 negates coordinate k. Partners are matched by position
(1e-6 m, the mesher's tolerance); their settings must agree to 1e-9 (relative). Points
and polar vectors map as M x; an angular velocity (a pseudo-vector) as -M ω; an inertia
tensor as M I M; a body's attitude R as M R M.
"""

from __future__ import annotations

import numpy as np

from jettison.interface.frames import quat_to_matrix
from jettison.services.cfd.mesh.raw import SYMMETRY_AXES
from jettison.services.cfd.mesh.symmetry import POSITION_TOLERANCE  # the mesher's, m
from jettison.settings.keys import ScenarioError

from .load import origin_of

RELATIVE_TOLERANCE = 1e-9


class _Refusal(Exception):
    def __init__(self, key: str, value, problem: str):
        self.key, self.value, self.problem = key, value, problem


def check_mirror_symmetry(scenario: dict) -> None:
    """Raise ScenarioError (file, key, value) where a [cfd] symmetry plane is not a
    symmetry of the dynamics; a scenario without a CFD participant is not checked."""
    if not any(p["service"] == "cfd" for p in scenario["participants"].values()):
        return
    for plane in scenario["cfd"]["symmetry"]:  # validated: each in SYMMETRY_AXES
        try:
            _check_plane(scenario, SYMMETRY_AXES[plane])
        except _Refusal as refusal:
            problem = (f"cfd.symmetry = {list(scenario['cfd']['symmetry'])} needs the scenario to be "
                       f"its own mirror image about {plane} = 0, but {refusal.problem}. Make it "
                       f"symmetric, or remove {plane!r} from cfd.symmetry to solve the full domain.")
            meta = scenario["meta"]
            file = origin_of(refusal.key, meta["origins"], meta["files"][-1])
            raise ScenarioError(file, refusal.key, refusal.value, problem) from None


def _check_plane(scenario: dict, axis: int) -> None:
    for key, vector in (("environment.gravity_world", scenario["environment"]["gravity_world"]),
                        ("flow.direction_world", scenario["flow"]["direction_world"])):
        if not _close(vector[axis], 0.0, 1.0):
            raise _Refusal(key, vector, "it has a component across the plane")
    bodies = _body_partners(scenario, axis)
    events = _link_partners(scenario, axis, bodies)
    for name, spring in scenario["springs"].items():
        _same_spring(name, spring, events[name], scenario["springs"][events[name]], events)
    for name, thruster in scenario["thrusters"].items():
        _same_thruster(name, thruster, events[name], scenario["thrusters"][events[name]], axis, events)


def mirrored(vector, axis: int) -> np.ndarray:
    out = np.array(vector, dtype=float)
    out[axis] = -out[axis]
    return out


def _mirror_matrix(axis: int) -> np.ndarray:
    return np.diag(mirrored([1.0, 1.0, 1.0], axis))


def _close(a, b, scale: float) -> bool:
    return np.allclose(a, b, rtol=RELATIVE_TOLERANCE, atol=RELATIVE_TOLERANCE * scale)


def _body_partners(scenario: dict, axis: int) -> dict[str, str]:
    """{body: its mirror partner} (a body on the plane is its own)."""
    bodies = scenario["bodies"]
    partners = {}
    for name, body in bodies.items():
        image = mirrored(body["cm_world"], axis)
        match = [other for other, b in bodies.items()
                 if np.allclose(b["cm_world"], image, rtol=0.0, atol=POSITION_TOLERANCE)]
        if not match:
            raise _Refusal(f"bodies.{name}.cm_world", body["cm_world"],
                           f"no body has its CM at the mirror point {image.tolist()} m")
        partners[name] = match[0]
        _same_body(name, body, match[0], bodies[match[0]], axis)
    return partners


def _same_body(name: str, body: dict, partner: str, other: dict, axis: int) -> None:
    mirror = _mirror_matrix(axis)
    attitude = quat_to_matrix(body["orientation_wxyz"])
    expected = {
        "mass": body["mass"],
        "inertia_body": mirror @ np.asarray(body["inertia_body"], float) @ mirror,
        "velocity_world": mirrored(body["velocity_world"], axis),
        "angular_velocity_body": -mirrored(body["angular_velocity_body"], axis),
        "fixed": body["fixed"],
    }
    for key, value in expected.items():
        _expect(f"bodies.{partner}.{key}", other[key], value, f"bodies.{name}.{key}")
    if not _close(quat_to_matrix(other["orientation_wxyz"]), mirror @ attitude @ mirror, 1.0):
        raise _Refusal(f"bodies.{partner}.orientation_wxyz", other["orientation_wxyz"],
                       f"it is not the mirror image of bodies.{name}.orientation_wxyz")


def _link_partners(scenario: dict, axis: int, bodies: dict[str, str]) -> dict[str, str]:
    """{joint, spring or thruster: its mirror partner}, matched by bodies and points."""
    partners = {}
    for table, point_keys in (("joints", ("point_world",)), ("springs", ("anchor_world", "point_world")),
                              ("thrusters", ("point_world",))):
        links = scenario[table]
        for name, link in links.items():
            mapped = [bodies[b] for b in _bodies_of(link)]
            match = [other for other, o in links.items() if _bodies_of(o) == mapped]
            for key in point_keys:
                image = mirrored(link[key], axis)
                match = [other for other in match
                         if np.allclose(links[other][key], image, rtol=0.0, atol=POSITION_TOLERANCE)]
                if not match:
                    raise _Refusal(f"{table}.{name}.{key}", link[key], f"no other of [{table}] joins "
                                   f"{mapped} with its {key} at the mirror point {image.tolist()} m")
            partners[name] = match[0]
    for name, joint in scenario["joints"].items():
        _same_joint(name, joint, partners[name], scenario["joints"][partners[name]], axis, partners)
    return partners


def _bodies_of(link: dict) -> list[str]:
    return list(link["bodies"]) if "bodies" in link else [link["body"]]


def _same_joint(name: str, joint: dict, partner: str, other: dict, axis: int, events: dict) -> None:
    _expect(f"joints.{partner}.kind", other["kind"], joint["kind"], f"joints.{name}.kind")
    if joint["axis_world"] is not None:
        _expect_axis(f"joints.{partner}.axis_world", other["axis_world"], joint["axis_world"], axis,
                     f"joints.{name}.axis_world")
    release, their = joint["release"], other["release"]
    _expect(f"joints.{partner}.release.kind", their["kind"], release["kind"], f"joints.{name}.release.kind")
    for key, value in release.items():
        where = f"joints.{partner}.release.{key}"
        if key == "axis":
            _expect_axis(where, their[key], value, axis, f"joints.{name}.release.axis")
        elif key == "event":
            _expect(where, their[key], events.get(value, value), f"the partner of {value!r}")
        elif key != "kind":
            _expect(where, their[key], value, f"joints.{name}.release.{key}")


def _same_spring(name: str, spring: dict, partner: str, other: dict, events: dict) -> None:
    for key, value in spring.items():
        if key in ("bodies", "anchor_world", "point_world"):
            continue  # matched with the partner
        expected = events.get(value, value) if key == "active_on" else value
        _expect(f"springs.{partner}.{key}", other[key], expected, f"springs.{name}.{key}")


def _same_thruster(name: str, thruster: dict, partner: str, other: dict, axis: int, events: dict) -> None:
    _expect(f"thrusters.{partner}.direction_body", other["direction_body"],
            mirrored(thruster["direction_body"], axis), f"thrusters.{name}.direction_body")
    _expect(f"thrusters.{partner}.thrust_table", other["thrust_table"], thruster["thrust_table"],
            f"thrusters.{name}.thrust_table")
    _expect(f"thrusters.{partner}.ignite_on", other["ignite_on"],
            events.get(thruster["ignite_on"], thruster["ignite_on"]), f"thrusters.{name}.ignite_on")


def _expect(key: str, value, expected, source: str) -> None:
    if isinstance(expected, (str, bool)) or expected is None:
        same = value == expected
    else:
        expected = np.asarray(expected, float)
        scale = float(np.abs(expected).max(initial=1.0))
        same = np.shape(value) == expected.shape and _close(value, expected, scale)
    if not same:
        shown = expected.tolist() if isinstance(expected, np.ndarray) else expected
        raise _Refusal(key, value, f"its mirror image from {source} is {shown!r}")


def _expect_axis(key: str, value, expected, axis: int, source: str) -> None:
    """An axis of rotation, either sense."""
    image = mirrored(expected, axis)
    if not (_close(value, image, 1.0) or _close(value, -image, 1.0)):
        raise _Refusal(key, value, f"its mirror image from {source} is ±{image.tolist()}")

