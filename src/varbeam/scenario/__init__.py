"""Scenario files (TOML): schema, validation, built-in examples."""

from .errors import ScenarioError
from .library import builtin_names, builtin_text, load_scenario, parse_scenario
from .schema import Scenario

__all__ = [
    "Scenario",
    "ScenarioError",
    "builtin_names",
    "builtin_text",
    "load_scenario",
    "parse_scenario",
]
