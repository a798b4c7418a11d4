"""The dynamics model on DART: rigid bodies, releasable joints, spring ejectors, thrusters.

    from jettison.services.dynamics.solver import DynamicsSolver
    solver = DynamicsSolver(load_scenario("config/standard.toml"))
    result = solver.advance(t, dt, {"booster_right": (force_world, moment_world)})

Modules, one job each: world (DART skeletons from the scenario, state save and
restore), joints (releasable DART joint constraints), release (release conditions,
one named variant per `release.kind`), springs (the ejector force law and its
states), thrusters, events (event records, bisection inside a step), reactions
(joint reactions by Newton–Euler), clearance (minimum distance between bodies of
revolution), results (StepResult), solver (the stepping and event loop).
The bus participant that wraps the solver lives elsewhere; nothing here imports it.
"""
