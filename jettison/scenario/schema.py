"""The scenario's spec: every table, key, type and default that a scenario file may hold.

Sections owned by one service ([dynamics], [cfd], [safety]) are declared by that
service as frozen dataclasses in a light settings module (no heavy imports), whose
objects the service builds from the loaded table; SECTIONS collects them here.
"""

from __future__ import annotations

from jettison.services.cfd import settings as cfd_settings
from jettison.services.clearance_monitor import settings as safety_settings
from jettison.services.dynamics import settings as dynamics_settings
from jettison.settings.keys import (
    Key,
    NamedTables,
    Table,
    Variant,
    non_negative,
    nonzero_vector,
    one_of,
    positive,
    vector,
)

V3 = (vector(3),)
ZERO3 = [0.0, 0.0, 0.0]

RUN = Table({
    "name": Key("str", doc="the run's name, used for its directory"),
    "t_start": Key("float", 0.0),
    "t_end": Key("float", checks=(positive,)),
    "coupling_dt": Key("float", checks=(positive,), doc="s, the lockstep step"),
    "reference_body": Key("str", None, doc="body whose frame relative results use"),
    "join_timeout_s": Key("float", 120.0, (positive,)),
    "step_timeout_s": Key("float", 600.0, (positive,)),
})

ENVIRONMENT = Table({"gravity_world": Key("floats", ZERO3, V3)})

FLOW = Table({
    "mach": Key("float", checks=(positive,)),
    "pressure": Key("float", checks=(positive,)),
    "temperature": Key("float", checks=(positive,)),
    "gamma": Key("float", 1.4, (positive,)),
    "gas_constant": Key("float", 287.053, (positive,)),
    "direction_world": Key("floats", [1.0, 0.0, 0.0], (vector(3), nonzero_vector)),
}, optional=True)

PARTICIPANT = Table({
    "service": Key("str", None, doc="a built-in service name"),
    "entry": Key("str", None, doc="module:Class of a Participant subclass"),
    "stage": Key("int", 0, (non_negative,)),
    "provides_aero": Key("bool", False),
    "launch": Key("bool", True, doc="false: started by hand, the coordinator waits for it"),
    "enabled": Key("bool", True, doc="false: left out of the run (a variant can drop one)"),
    "options": Key("table", {}, doc="passed to the participant as it is"),
})

SEGMENT = Variant({
    "cone": Table({"length": Key("float", checks=(positive,)),
                   "radius_start": Key("float", None, (non_negative,)),
                   "radius_end": Key("float", checks=(non_negative,))}),
    "cylinder": Table({"length": Key("float", checks=(positive,)),
                       "radius": Key("float", checks=(positive,))}),
    "ogive": Table({"length": Key("float", checks=(positive,)),
                    "radius_end": Key("float", checks=(positive,))}),
})

SHAPE = Variant({
    "revolution": Table({
        "nose_world": Key("floats", checks=V3),
        "axis_world": Key("floats", [1.0, 0.0, 0.0], (vector(3), nonzero_vector)),
        "segments": Key("tables", element=SEGMENT),
    }),
    "stl": Table({"file": Key("str"), "scale": Key("float", 1.0, (positive,))}),
    "step": Table({"file": Key("str"), "scale": Key("float", 1.0, (positive,))}),
})

BODY = Table({
    "mass": Key("float", checks=(positive,)),
    "inertia_body": Key("matrix", doc="kg m², about the CM"),
    "cm_world": Key("floats", checks=V3),
    "orientation_wxyz": Key("floats", [1.0, 0.0, 0.0, 0.0], (vector(4), nonzero_vector)),
    "velocity_world": Key("floats", ZERO3, V3),
    "angular_velocity_body": Key("floats", ZERO3, V3),
    "fixed": Key("bool", False),
    "shape": SHAPE,
})

RELEASE = Variant({
    "time": Table({"t": Key("float", checks=(non_negative,))}),
    "relative_angle": Table({"axis": Key("floats", [0.0, 0.0, 1.0], (vector(3), nonzero_vector)),
                             "angle_deg": Key("float", checks=(positive,))}),
    "reaction_force": Table({"force": Key("float", checks=(positive,))}),
    "after_event": Table({"event": Key("str"), "delay": Key("float", 0.0, (non_negative,))}),
    "never": Table({}),
})

JOINT = Table({
    "kind": Key("str", "spherical", (one_of("spherical", "weld", "revolute"),)),
    "bodies": Key("strs", checks=(vector(2),)),
    "point_world": Key("floats", checks=V3),
    "axis_world": Key("floats", None, V3),
    "release": RELEASE,
})

SPRING_LAW = {
    "power": Key("float", None, (non_negative,)),
    "stiffness": Key("float", None, (non_negative,)),
    "damping": Key("float", None, (non_negative,)),
    "free_length": Key("float", None, (positive,)),
    "release_force": Key("float", None, (non_negative,)),
    "stroke": Key("float", None, (positive,)),
}

SPRING_DEFAULTS = Table({**SPRING_LAW, "power": Key("float", 1.0, (non_negative,))})

SPRING = Table({
    **SPRING_LAW,
    "bodies": Key("strs", checks=(vector(2),)),
    "anchor_world": Key("floats", checks=V3),
    "point_world": Key("floats", checks=V3),
    "force_max": Key("float", checks=(non_negative,)),
    "active_on": Key("str", doc="the event that arms it, e.g. a joint's name"),
})

THRUSTER = Table({
    "body": Key("str"),
    "point_world": Key("floats", checks=V3),
    "direction_body": Key("floats", checks=(vector(3), nonzero_vector)),
    "thrust_table": Key("matrix", doc="rows [t since ignition s, thrust N]"),
    "ignite_on": Key("str"),
})


DYNAMICS = Table(dynamics_settings.KEYS)
CFD = Table(cfd_settings.KEYS)
SAFETY = Table(safety_settings.KEYS)

SECTIONS = {"dynamics": DYNAMICS, "cfd": CFD, "safety": SAFETY}


def scenario_spec(sections: dict[str, Table] = SECTIONS) -> Table:
    return Table({
        "extends": Key("str", None),
        "run": RUN,
        "environment": ENVIRONMENT,
        "flow": FLOW,
        "participants": NamedTables(PARTICIPANT),
        "bodies": NamedTables(BODY),
        "joints": NamedTables(JOINT),
        "spring_defaults": SPRING_DEFAULTS,
        "springs": NamedTables(SPRING),
        "thrusters": NamedTables(THRUSTER),
        **sections,
    })
