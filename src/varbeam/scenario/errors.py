"""One-line, user-facing messages for scenario problems.

A scenario error names the file, the key path and what is allowed, in one line,
so that a user who mistyped a value sees at once what to fix.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from typing import Annotated, get_args, get_origin

from pydantic import BaseModel, ValidationError

__all__ = ["ScenarioError", "describe_field", "format_validation_error"]


class ScenarioError(ValueError):
    """A scenario that cannot be run; ``str(exc)`` is a one-line message."""


def _allowed_keys(model: type[BaseModel], path: Iterable[str | int]) -> list[str]:
    """Field names of the section at ``path`` (for did-you-mean suggestions)."""
    current: type[BaseModel] | None = model
    for part in path:
        if current is None or not isinstance(part, str):
            return []
        field = current.model_fields.get(part)
        if field is None:
            return []
        annotation = field.annotation
        candidates = getattr(annotation, "__args__", (annotation,))
        current = next(
            (c for c in candidates if isinstance(c, type) and issubclass(c, BaseModel)), None
        )
    return list(current.model_fields) if current is not None else []


def describe_field(model: type[BaseModel], path: tuple) -> str:
    """The description of the field at ``path`` (its documented unit and range), or ""."""
    current: type[BaseModel] | None = model
    field = None
    for part in path:
        if isinstance(part, int) and field is not None:
            break  # an item of a list: the list's description (its unit and range)
        if current is None or not isinstance(part, str):
            return ""
        field = current.model_fields.get(part)
        if field is None:
            return ""
        candidates = getattr(field.annotation, "__args__", (field.annotation,))
        current = next(
            (c for c in candidates if isinstance(c, type) and issubclass(c, BaseModel)), None
        )
    return field.description or "" if field is not None else ""


def _member_names(annotation) -> set[str]:
    """How pydantic names the members of a union in an error's location."""
    # (an Annotated member is named by the type it annotates)
    args = [a.__origin__ if get_origin(a) is Annotated else a for a in get_args(annotation)]
    return {str(a) for a in args} | {getattr(a, "__name__", "") for a in args} - {""}


def _key_path(model: type[BaseModel], loc: tuple) -> tuple:
    """The TOML key path of an error's location: without the union members' names.

    A key that takes a value or a table (``loads.drag.velocity``) is a union: pydantic
    names the member tried (``list[float]``, ``FluidVelocitySection``) in the location,
    which is no key of the file.
    """
    current: type[BaseModel] | None = model
    members: set[str] = set()
    out = []
    for part in loc:
        if isinstance(part, str) and (part in members or part.startswith("function-")):
            continue
        out.append(part)
        field = current.model_fields.get(part) if current and isinstance(part, str) else None
        if field is None:
            current, members = None, set()
            continue
        members = _member_names(field.annotation)
        candidates = getattr(field.annotation, "__args__", (field.annotation,))
        current = next(
            (c for c in candidates if isinstance(c, type) and issubclass(c, BaseModel)), None
        )
    return tuple(out)


#: Errors that say the input is of another type than a member of a union expects.
_OTHER_TYPE = {"list_type", "model_type", "dict_type", "model_attributes_type"}


def format_validation_error(exc: ValidationError, model: type[BaseModel], source: str) -> str:
    """Turn the first pydantic error into ``source: key.path: problem (allowed: ...)``."""
    errors = exc.errors(include_url=False)
    # an unknown key usually explains a "missing" one (a typo): report it first; and a
    # union reports every member it tried: the one of the input's type is what was meant
    err = min(errors, key=lambda e: (e["type"] != "extra_forbidden", e["type"] in _OTHER_TYPE))
    loc = _key_path(model, tuple(err["loc"]))
    key = ".".join(str(p) for p in loc) or "(top level)"
    kind = err["type"]
    given = err.get("input")
    if kind == "extra_forbidden":
        allowed = _allowed_keys(model, loc[:-1])
        guess = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
        hint = f"; did you mean '{guess[0]}'?" if guess else ""
        where = ".".join(str(p) for p in loc[:-1]) or "the top level"
        return f"{source}: unknown key '{key}'{hint} (allowed in {where}: {', '.join(allowed)})"
    if kind == "missing":
        desc = describe_field(model, loc)
        return f"{source}: {key} is missing" + (f" ({desc})" if desc else "")
    if kind == "value_error":
        msg = str(err["msg"]).removeprefix("Value error, ")
        return f"{source}: {msg}"
    desc = describe_field(model, loc)
    msg = err["msg"]
    shown = repr(given) if not isinstance(given, dict | list) else type(given).__name__
    if len(shown) > 60:
        shown = shown[:57] + "..."
    return f"{source}: {key}: {msg.lower()}, got {shown}" + (f" (expected {desc})" if desc else "")
