"""``varbeam resume``: continue a killed or interrupted run from its last checkpoint."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from varbeam.presentation.cli.app import (
    CsvOption,
    DebugOption,
    FlushOption,
    MaxWallOption,
    PlotOption,
)
from varbeam.presentation.cli.common import (
    check_destinations,
    command_errors,
    plain_warnings,
    with_progress,
)
from varbeam.presentation.cli.interrupted import kept_on_disk
from varbeam.presentation.cli.output import finish_run

__all__ = ["resume"]


def resume(
    output: Annotated[Path, typer.Argument(help="the run's output file RUN.nc")],
    csv: CsvOption = None,
    plot: PlotOption = None,
    flush_every: FlushOption = 5.0,
    max_wall: MaxWallOption = None,
    debug: DebugOption = False,
) -> None:
    """Continue a killed or interrupted run from its last checkpoint."""
    from varbeam.results.recorder import load_checkpoint
    from varbeam.run.simulation import resume as resume_run
    from varbeam.scenario import parse_scenario

    with plain_warnings():
        with command_errors(debug, interrupted=lambda: kept_on_disk(output)):
            stored = load_checkpoint(output).scenario_toml
            # the resumed run rewrites OUTPUT.partial and OUTPUT next to it
            check_destinations(output, csv, plot, output_option="resume")
            t_end = parse_scenario(stored).solver.t_end
            result = with_progress(
                output.name,
                t_end,
                lambda progress: resume_run(output, progress, flush_every, max_wall),
            )
        name = str(result.dataset.attrs.get("scenario_name") or "run")
        finish_run(result, output, csv, plot, name)
