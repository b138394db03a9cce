"""``varbeam run``: run a scenario and write its results.

``--tolerance TOL`` sets ``solver.tolerance`` and removes the scenario's
``solver.step`` and ``mesh.elements`` (a scenario refuses those beside a tolerance):
:func:`varbeam.studies.accuracy.simulate_to_tolerance` then chooses both (or the modes of a
reduced model) from the scenario's spectrum, as for a file that gives
``[solver] tolerance`` and leaves them out.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from varbeam.presentation.cli.app import (
    CsvOption,
    DebugOption,
    FlushOption,
    MaxWallOption,
    PlotOption,
    ScenarioArg,
    StrictOption,
)
from varbeam.presentation.cli.common import (
    animation_destination,
    check_destinations,
    command_errors,
    load,
    plain_warnings,
    with_progress,
)
from varbeam.presentation.cli.interrupted import kept_on_disk
from varbeam.presentation.cli.output import finish_run

if TYPE_CHECKING:
    from varbeam.scenario import Scenario

__all__ = ["run", "to_tolerance"]


def to_tolerance(scenario: Scenario, tolerance: float) -> Scenario:
    """The scenario run to a tolerance on the tip position instead of its step and mesh.

    Parameters
    ----------
    scenario : Scenario
        The scenario as loaded (with its own ``solver.step`` and ``mesh.elements``,
        or their defaults).
    tolerance : float
        ``--tolerance``: the tip position tolerance (m).

    Returns
    -------
    Scenario
        ``solver.tolerance`` set and ``solver.step`` and ``mesh.elements`` removed
        (unset: the tolerance search chooses them); everything else as given.

    Raises
    ------
    ScenarioError
        ``--tolerance: ...``, where a tolerance is not used (``method = "radau"``,
        ``adaptive = true``), or ``tolerance`` is not > 0.
    """
    from varbeam.scenario import modified

    return modified(
        scenario,
        {"solver.tolerance": tolerance, "solver.step": None, "mesh.elements": None},
        source="--tolerance",
    )


def run(
    scenario: ScenarioArg,
    output: Annotated[Path | None, typer.Option("--output", "-o", help="write NetCDF here")] = None,
    csv: CsvOption = None,
    plot: PlotOption = None,
    modes: Annotated[
        str | None, typer.Option("--modes", help="Craig-Bampton modes B[,A] (0: full model)")
    ] = None,
    checkpoint_every: Annotated[
        float | None,
        typer.Option("--checkpoint-every", help="store the integrator state every T s (sim.)"),
    ] = None,
    flush_every: FlushOption = 5.0,
    strict: StrictOption = False,
    strain: Annotated[
        str | None,
        typer.Option("--strain", help="override beam.strain: linear (the paper's) | quadratic"),
    ] = None,
    error_estimate: Annotated[
        bool,
        typer.Option(
            "--error-estimate",
            help="estimate the discretisation error (time step, mesh, modes) by companion runs",
            metavar="",
        ),
    ] = False,
    tolerance: Annotated[
        float | None,
        typer.Option(
            "--tolerance",
            help="tip position tolerance (m): choose the step and the mesh (sets solver.tolerance)",
        ),
    ] = None,
    animate: Annotated[
        Path | None,
        typer.Option("--animate", help="at the end, write the animation: FILE.mp4|.gif|.html"),
    ] = None,
    max_wall: MaxWallOption = None,
    debug: DebugOption = False,
) -> None:
    """Run a scenario and write its results."""
    from varbeam.scenario import modified
    from varbeam.studies.accuracy import simulate

    def interrupted() -> str:
        # an interrupt that came after the time loop (the files were finished first),
        # a second one (at once), or one that cut short a sequence of runs (a
        # tolerance's sizing, or the companions of an error estimate)
        kept = kept_on_disk(output)
        if error_estimate or tolerance is not None:
            return f"the runs of the error estimate or of the tolerance were not finished; {kept}"
        return kept

    with plain_warnings():
        with command_errors(debug, scenario, interrupted=interrupted):
            if flush_every <= 0.0:
                raise ValueError(f"--flush-every must be > 0 s, got {flush_every}")
            sc = load(scenario, modes, strict, strain)
            if tolerance is not None:
                sc = to_tolerance(sc, tolerance)
            if max_wall is not None:
                sc = modified(sc, {"solver.max_wall": max_wall}, source="--max-wall")
            check_destinations(output, csv, plot)
            if animate is not None:
                animation_destination("--animate", animate)
            result = with_progress(
                sc.name or "run",
                sc.solver.t_end,
                lambda progress: simulate(
                    sc,
                    progress,
                    output=output,
                    checkpoint_every=checkpoint_every,
                    flush_every=flush_every,
                    error_estimate=error_estimate,
                ),
            )
        finish_run(result, output, csv, plot, sc.name or "run", animate)
