"""Scenario files: TOML that can extend another file, validated before anything runs."""

from .load import builtin_scenario_path, load_scenario
from jettison.settings.keys import ScenarioError

__all__ = ["ScenarioError", "builtin_scenario_path", "load_scenario"]
