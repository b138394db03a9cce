"""Scenario files (TOML): schema, validation, built-in examples."""

from .checks import scenario_warnings, unit_warnings
from .errors import ScenarioError
from .library import builtin_names, builtin_text, load_scenario, modified, parse_scenario
from .schema import Scenario

__all__ = [
    "Scenario",
    "ScenarioError",
    "builtin_names",
    "builtin_text",
    "load_scenario",
    "modified",
    "parse_scenario",
    "scenario_warnings",
    "unit_warnings",
]
