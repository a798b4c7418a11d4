"""The report's figures as data: what each one plots, before any drawing.

A Figure is a list of Panels, each a list of Series (x, y arrays with a label);
render.py draws them with matplotlib, and the tests read the same arrays. Several
runs overlay in every time figure (colour per run, line style per body), labelled
by scenario name: the paper's parametric-study figures.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .fields import FieldDataError, latest_fields, pressure_field
from .histories import RunHistory
from .outline import planform

AXES = ("x", "y", "z")


@dataclass
class Series:
    label: str
    x: np.ndarray
    y: np.ndarray
    run: int  # which run: the colour when several runs overlay
    member: int = 0  # which body/spring/joint in the run: colour or line style
    values: np.ndarray | None = None  # colour values of a scatter (pressure)
    triangles: np.ndarray | None = None  # (m, 3) to draw a surface instead of dots


@dataclass
class Panel:
    ylabel: str
    series: list[Series]
    xlabel: str = "t [s]"
    kind: str = "line"  # line | outline (equal axes) | scatter (coloured by `values`)
    events: list[tuple[float, str, int]] = field(default_factory=list)  # (t, text, run)
    colorbar: str = ""


@dataclass
class Figure:
    name: str  # file stem and HTML id
    title: str
    panels: list[Panel]
    note: str = ""  # shown under the figure in the HTML


def event_markers(runs: list[RunHistory]) -> list[tuple[float, str, int]]:
    """One marker per distinct event time of each run, naming what happened then."""
    out = []
    for i, run in enumerate(runs):
        by_time: dict[float, list[str]] = {}
        for e in run.events:
            by_time.setdefault(round(e["t"], 9), []).append(f"{e['name']} {e['kind']}")
        out += [(t, ", ".join(names), i) for t, names in sorted(by_time.items())]
    return out


def _vector_figure(name: str, title: str, runs: list[RunHistory], symbols: tuple[str, ...],
                   unit: str, pick: Callable[[RunHistory], dict[str, np.ndarray]]) -> Figure | None:
    """Three panels (one per component) of an (n, 3) array per member of each run."""
    panels = [Panel(f"{s} [{unit}]", [], events=event_markers(runs)) for s in symbols]
    for i, run in enumerate(runs):
        for j, (member, values) in enumerate(sorted(pick(run).items())):
            for k, panel in enumerate(panels):
                panel.series.append(Series(f"{run.label}: {member}", run.t, values[:, k], i, j))
    if not panels[0].series:
        return None
    return Figure(name, title, panels)


def relative_position(runs):
    return _vector_figure("relative_position", "CM position relative to the reference body "
                          "(ΔX, ΔY, ΔZ in its frame)", runs, ("ΔX", "ΔY", "ΔZ"), "m",
                          lambda r: {b: rel.position for b, rel in r.relative.items()})


def relative_velocity(runs):
    return _vector_figure("relative_velocity", "CM velocity relative to the reference body",
                          runs, ("ΔVx", "ΔVy", "ΔVz"), "m/s",
                          lambda r: {b: rel.velocity for b, rel in r.relative.items()})


def relative_acceleration(runs):
    return _vector_figure("relative_acceleration", "CM acceleration relative to the reference "
                          "body", runs, ("ΔAx", "ΔAy", "ΔAz"), "m/s²",
                          lambda r: {b: rel.acceleration for b, rel in r.relative.items()})


def body_rates(runs):
    return _vector_figure("body_rates", "Body rates p, q, r (body frame)", runs,
                          ("p", "q", "r"), "rad/s",
                          lambda r: {b: r.bodies[b].angular_velocity_body for b in r.relative})


def aero_forces(runs):
    return _vector_figure("aero_forces", "Aerodynamic forces (world frame)", runs,
                          ("Fx", "Fy", "Fz"), "N",
                          lambda r: {b: v["force_world"] for b, v in r.loads.items()})


def aero_moments(runs):
    return _vector_figure("aero_moments", "Aerodynamic moments about the CM (world frame)", runs,
                          ("Mx", "My", "Mz"), "N m",
                          lambda r: {b: v["moment_world"] for b, v in r.loads.items()})


def joint_reactions(runs):
    return _vector_figure("joint_reactions", "Joint reaction forces on bodies[0] (world frame)",
                          runs, ("Rx", "Ry", "Rz"), "N",
                          lambda r: {j: v["reaction_force_world"] for j, v in r.joints.items()})


def spring_forces(runs):
    panel = Panel("spring force [N]", [], events=event_markers(runs))
    for i, run in enumerate(runs):
        for j, (name, s) in enumerate(sorted(run.springs.items())):
            panel.series.append(Series(f"{run.label}: {name}", run.t, s["force"], i, j))
    return Figure("spring_forces", "Spring ejector forces", [panel]) if panel.series else None


def clearance(runs):
    """Each pair's surface distance, and the minimum over the pairs at each step."""
    panel = Panel("clearance [m]", [], events=event_markers(runs))
    for i, run in enumerate(runs):
        pairs = sorted(run.clearance.items())
        for j, (pair, distance) in enumerate(pairs):
            panel.series.append(Series(f"{run.label}: {pair}", run.t, distance, i, j + 1))
        if len(pairs) > 1:
            minimum = np.min(np.vstack([d for _p, d in pairs]), axis=0)
            panel.series.append(Series(f"{run.label}: minimum", run.t, minimum, i, 0))
    if not panel.series:
        return None
    return Figure("clearance", "Minimum surface distance between bodies", [panel])


def final_positions(runs):
    """Outlines of the bodies in the world x-y plane at each run's last recorded step."""
    panel = Panel("y_world [m]", [], xlabel="x_world [m]", kind="outline")
    times = []
    for i, run in enumerate(runs):
        if len(run.t) == 0:
            continue
        times.append(run.t[-1])
        for j, (body, history) in enumerate(sorted(run.bodies.items())):
            shape = run.shape_of(body)
            if shape is None or shape.get("kind") != "revolution":
                continue
            ring = planform(shape, run.scenario["bodies"][body]["cm_world"],
                            history.position_world[-1], history.orientation_wxyz[-1])
            panel.series.append(Series(f"{run.label}: {body}", ring[:, 0], ring[:, 1], i, j))
    if not panel.series:
        return None
    when = ", ".join(f"{t:.3f}" for t in sorted(set(np.round(times, 6))))
    return Figure("final_positions", f"Bodies at the final time (t = {when} s), seen along z",
                  [panel])


def field_figures(runs) -> tuple[list[Figure], list[str]]:
    """One figure per pressure field (its last message) of each run, and the problems met."""
    figures, problems = [], []
    for i, run in enumerate(runs):
        for message in latest_fields(run.fields):
            try:
                f = pressure_field(message)
            except FieldDataError as err:
                problems.append(f"{run.label}: {err}")
                continue
            series = Series(f"{run.label}: {f.source}/{f.name}", f.xy[:, 0], f.xy[:, 1], i,
                            values=f.pressure, triangles=f.triangles)
            panel = Panel("y_world [m]", [series], xlabel="x_world [m]", kind="scatter",
                          colorbar="pressure [Pa]")
            title = f"{f.kind.replace('_', ' ')}: {f.source}/{f.name} at t = {f.t:.4f} s ({run.label})"
            figures.append(Figure(_slug(f"field_{i}_{f.source}_{f.name}"), title, [panel]))
    return figures, problems


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text)


TIME_FIGURES = (relative_position, relative_velocity, relative_acceleration, body_rates,
                aero_forces, aero_moments, spring_forces, joint_reactions, clearance)


def all_figures(runs: list[RunHistory]) -> tuple[list[Figure], list[str]]:
    """Every figure the runs have data for, and notes on what was left out and why."""
    figures, notes = [], []
    for make in (*TIME_FIGURES, final_positions):
        fig = make(runs)
        if fig is None:
            notes.append(f"{make.__name__}: no data in these runs")
        else:
            figures.append(fig)
    fields, problems = field_figures(runs)
    if not fields and not problems:
        notes.append("pressure fields: no field/* messages in these runs")
    return figures + fields, notes + problems
