"""Loading scenarios: built-in names or TOML files."""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

from pydantic import ValidationError

from .errors import ScenarioError, format_validation_error
from .schema import Scenario

__all__ = ["builtin_names", "builtin_text", "load_scenario", "parse_scenario"]


def builtin_names() -> list[str]:
    """Names of the built-in scenarios."""
    files = resources.files("varbeam.scenario") / "builtin"
    return sorted(p.name.removesuffix(".toml") for p in files.iterdir() if p.name.endswith(".toml"))


def builtin_text(name: str) -> str:
    """TOML text of a built-in scenario."""
    path = resources.files("varbeam.scenario") / "builtin" / f"{name}.toml"
    if not path.is_file():
        raise ScenarioError(
            f"no built-in scenario '{name}' (built-in: {', '.join(builtin_names())})"
        )
    return path.read_text(encoding="utf-8")


def parse_scenario(text: str | bytes, source: str = "<scenario>") -> Scenario:
    """Validate TOML text; raise :class:`ScenarioError` with a one-line message."""
    if isinstance(text, bytes):
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise ScenarioError(f"{source}: not a UTF-8 text file (byte {exc.start})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{source}: malformed TOML: {exc}") from None
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(format_validation_error(exc, Scenario, source)) from None


def load_scenario(name_or_path: str | Path) -> Scenario:
    """A built-in scenario by name, or a scenario file by path."""
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        if path.is_dir():
            raise ScenarioError(f"{path}: is a directory, not a scenario file")
        if not path.is_file():
            raise ScenarioError(f"{path}: no such scenario file")
        try:
            raw = path.read_bytes()
        except OSError as exc:
            raise ScenarioError(f"{path}: cannot read ({exc.strerror})") from None
        scenario = parse_scenario(raw, str(path))
        return scenario if scenario.name else scenario.model_copy(update={"name": path.stem})
    scenario = parse_scenario(builtin_text(str(name_or_path)), f"built-in '{name_or_path}'")
    return scenario if scenario.name else scenario.model_copy(update={"name": str(name_or_path)})
