"""The Typer application of ``varbeam``, its exit statuses and the options commands share.

Each command lives in its own module as a plain function; :mod:`varbeam.presentation.cli` adds
them to :data:`app` with :func:`register` (``app.command`` with the help shown as a
plain flag), in the order ``varbeam --help`` lists them.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import typer
from typer.core import TyperCommand, TyperGroup

__all__ = [
    "EXIT_INCOMPLETE",
    "EXIT_INPUT",
    "EXIT_INTERRUPTED",
    "CsvOption",
    "DebugOption",
    "FlushOption",
    "MaxWallOption",
    "PlotOption",
    "ScenarioArg",
    "StrictOption",
    "app",
    "register",
]

#: Exit status of a refused input (nothing ran, or nothing was lost).
EXIT_INPUT = 2
#: Exit status of a run that did not finish, or whose results could not all be written.
EXIT_INCOMPLETE = 1
#: Exit status after Ctrl-C (128 + SIGINT).
EXIT_INTERRUPTED = 130


class _FlagHelp:
    """Show ``--help`` as a plain flag (typer labels every flag ``<bool>`` otherwise)."""

    def get_help_option(self, ctx):
        option = super().get_help_option(ctx)
        if option is not None:
            option.metavar = ""
        return option


class _Group(_FlagHelp, TyperGroup):
    pass


class _Command(_FlagHelp, TyperCommand):
    pass


app = typer.Typer(
    name="varbeam",
    help="Dynamics of flexible beams with time-varying length (VFE-FFRF and CMS-VFE-FFRF).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    cls=_Group,
)


def register(function: Callable[..., None]) -> None:
    """Add a command to :data:`app`, named after the function (``app.command``, with the
    plain ``--help`` flag); :mod:`varbeam.presentation.cli` registers each command module's command.

    Parameters
    ----------
    function : callable
        The command: its parameters are the options and arguments, its docstring the
        help.
    """
    app.command(cls=_Command)(function)


# -- options shared by several commands -------------------------------------------------

ScenarioArg = Annotated[str, typer.Argument(help="built-in scenario name or a TOML file")]
CsvOption = Annotated[Path | None, typer.Option("--csv", help="write the time series as CSV")]
PlotOption = Annotated[
    Path | None, typer.Option("--plot", help="write Figures 3 and 4 (PNG) into this directory")
]
FlushOption = Annotated[
    float, typer.Option("--flush-every", help="rewrite OUTPUT.partial every S wall seconds")
]
MaxWallOption = Annotated[
    float | None,
    typer.Option(
        "--max-wall",
        help="refuse a run estimated to take more than S wall seconds (sets solver.max_wall; "
        "default 7200)",
    ),
]
# metavar "": a flag takes no value (typer would show "<bool>")
DebugOption = Annotated[bool, typer.Option("--debug", help="show tracebacks", metavar="")]
StrictOption = Annotated[
    bool,
    typer.Option(
        "--strict",
        help="refuse likely unit mistakes (degrees, mm, MPa) instead of warning",
        metavar="",
    ),
]
