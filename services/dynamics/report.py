"""The dynamics service's command-line report: a scenario without air, run to t_end.

    python -m jettison.services.dynamics.report SCENARIO.toml

prints the events and, per free body, its CM motion relative to the reference body
(scenario run.reference_body; the world when there is none) at t_end: dX, dY, dVx,
dVy in the reference body's frame as interface.frames.relative_motion defines them
(the velocity as seen from the rotating reference frame, the time derivative of the
position, which is also what summary.json reports), and the body's yaw rate r.
"""

from __future__ import annotations

import sys
from dataclasses import asdict

import numpy as np

from jettison.interface.frames import relative_motion

from .results import StepResult

#: The world frame as a reference state: at rest, axes of world.
WORLD = {"position_world": np.zeros(3), "velocity_world": np.zeros(3),
         "angular_velocity_world": np.zeros(3), "orientation_wxyz": np.array([1.0, 0.0, 0.0, 0.0])}


def relative_lines(scenario: dict, result: StepResult) -> list[str]:
    """Per free body, its motion relative to the reference body at result.t."""
    reference = scenario["run"]["reference_body"]
    ref = asdict(result.bodies[reference]) if reference else WORLD
    lines = [f"at t = {result.t:.4f} s, relative to {reference or 'world'}"
             " (reference frame, its CM):"]
    for name, b in result.bodies.items():
        if scenario["bodies"][name]["fixed"]:
            continue
        rel = relative_motion(ref, asdict(b))
        dx, dv = rel["position"], rel["velocity"]
        lines.append(f"  {name:<16} dX {dx[0]:+.6f} m  dY {dx[1]:+.6f} m  dVx {dv[0]:+.6f} m/s"
                     f"  dVy {dv[1]:+.6f} m/s  yaw rate r {b.angular_velocity_body[2]:+.6f} rad/s")
    return lines


def event_lines(events: list[dict]) -> list[str]:
    return [f"{e['t']:.7f} s  {e['kind']:<18} {e['name']:<24} {e['bodies']}" for e in events]


def main(argv: list[str] | None = None) -> int:
    from jettison.scenario import load_scenario

    from .solver import DynamicsSolver, run_to_end

    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m jettison.services.dynamics.report SCENARIO.toml")
        return 2
    scenario = load_scenario(args[0])
    solver = DynamicsSolver(scenario)
    result, events = run_to_end(solver, scenario)
    print("\n".join(event_lines(events) + relative_lines(scenario, result)))
    for key, v in solver.summary_extra()["min_clearance"].items():
        print(f"  min clearance {key}: {v['value']:.5f} m at t = {v['t']:.4f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
