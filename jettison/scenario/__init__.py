"""Scenario files: TOML that can extend another file, validated before anything runs."""

from jettison.settings.keys import ScenarioError

from .load import builtin_scenario_path, load_scenario

__all__ = ["ScenarioError", "builtin_scenario_path", "load_scenario"]
