"""What follows a run (``run``, ``resume``): its summary, the CSV file, the figures with
the rigid counterpart they compare with, the animation.

* :func:`summary` - the run's size and cost (with :func:`step_account`: the step
  halvings and the smallest step), then one line a simulated second.
* :func:`rigid_counterpart_of` - the rigid variable-length pendulum of a result's own
  scenario, run through the run layer (:func:`varbeam.run.simulation.simulate`) for the
  ``rigid`` figure: plotting runs no simulation, it is given this result as data.
* :func:`render_animation` - an animation under a progress bar.
* :func:`finish_run` - all of it after ``run`` and ``resume``, with their exit status
  (and, after a run without ``--output``, the line :func:`unsaved`).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from varbeam.presentation.cli.app import EXIT_INCOMPLETE, EXIT_INTERRUPTED
from varbeam.presentation.cli.common import note, say, stderr, with_progress, wrote

if TYPE_CHECKING:
    from varbeam.results.result import SimulationResult

__all__ = [
    "finish_run",
    "render_animation",
    "rigid_counterpart_of",
    "rigid_counterparts",
    "step_account",
    "summary",
    "unsaved",
]


def step_account(attrs, settings: dict) -> str:
    """What the steps were: ``" (h = 0.001 s; 12 halvings, smallest step 0.000125 s)"``.

    A "fixed" step is halved after a Newton failure (and retried): the run may take
    many more, and smaller, steps than its nominal count, so the halvings and the
    smallest step are always stated. Adaptive steps state their range and the steps
    rejected by the error control besides the halvings.

    Parameters
    ----------
    attrs : mapping
        The result's attributes (``steps``, ``rejected_steps``, ``step_halvings``,
        ``smallest_step_s``, ``largest_step_s``; files of older versions lack the
        last three: then only the rejected steps are stated).
    settings : dict
        The integrator's settings (``method``, ``step``, ``adaptive``).

    Returns
    -------
    str
        The parenthesis, with a leading space; empty for a run without steps.
    """
    import math

    if not int(attrs.get("steps", 0)):
        return ""
    rejected = int(attrs.get("rejected_steps", 0))
    if "smallest_step_s" not in attrs:
        return f" ({rejected} rejected)"
    halvings = int(attrs.get("step_halvings", 0))
    smallest, largest = float(attrs["smallest_step_s"]), float(attrs["largest_step_s"])
    if not math.isfinite(smallest):
        return ""
    method = str(settings.get("method", ""))
    if method.startswith("radau"):
        return f" (from {smallest:.3g} to {largest:.3g} s)"
    halved = (
        f"{halvings} halving{'s' if halvings != 1 else ''} after Newton failures"
        if halvings
        else "no halvings"
    )
    if settings.get("adaptive"):
        control = rejected - halvings
        return (
            f" (from {smallest:.3g} to {largest:.3g} s; {control} rejected by the error "
            f"control, {halved})"
        )
    nominal = settings.get("step")
    step = f"h = {float(nominal):g} s; " if nominal is not None else ""
    return f" ({step}{halved}, smallest step {smallest:.3g} s)"


def summary(result: SimulationResult) -> None:
    """Print a run's summary on stderr: its size and cost (time loop and post-processing),
    then one line a simulated second.

    The per-second lines show tip X, theta and L; with a driven hub (theta is
    prescribed) the tip deflection w in the hub frame and the largest hub torque
    since the previous line instead.

    Parameters
    ----------
    result : SimulationResult
        A run, complete or not.
    """
    import json

    import numpy as np
    from rich.markup import escape

    ds = result.dataset
    con = stderr()
    settings = json.loads(ds.attrs.get("integrator_settings", "{}"))
    method = settings.get("method", "")
    # Radau (SciPy) does its own Newton iterations and does not report them
    newton = (
        "" if method.startswith("radau") else f"{ds.attrs['newton_iterations']} Newton iterations, "
    )
    # the post-processing's own time, beside the time loop's (files of older versions
    # do not have it)
    building = ds.attrs.get("result_wall_time_s")
    results = "" if building is None else f", results {float(building):.3f} s"
    con.print(
        f"[bold]{escape(str(ds.attrs.get('scenario_name', '')))}[/] ({ds.attrs['model']}, "
        f"{ds.attrs['degrees_of_freedom']} coordinates): {ds.attrs['steps']} steps"
        f"{escape(step_account(ds.attrs, settings))}, "
        f"{newton}integration {ds.attrs['integration_wall_time_s']:.3f} s{results}",
        highlight=False,
        soft_wrap=True,
    )
    t = ds["time"].values
    hub = "hub_torque" in ds
    marks = [s for s in np.arange(1.0, t[-1] + 1e-9, 1.0)] if t.size else []
    previous = 0
    for s in marks:
        k = int(np.argmin(np.abs(t - s)))
        if hub:
            # theta is prescribed (tip X follows from it): show the deflection in the hub
            # frame and the largest torque since the previous line
            torque = float(np.max(np.abs(ds["hub_torque"].values[previous : k + 1])))
            line = (
                f"  t = {t[k]:5.2f} s  tip w = {ds['tip_w'].values[k]: .6f} m  "
                f"max |hub torque| = {torque:.6g} N m  L = {ds['length'].values[k]:.4f} m"
            )
            previous = k
        else:
            line = (
                f"  t = {t[k]:5.2f} s  tip X = {ds['tip_x'].values[k]: .6f} m  "
                f"theta = {ds['theta'].values[k]: .6f} rad  L = {ds['length'].values[k]:.4f} m"
            )
        con.print(line, highlight=False)


def rigid_counterpart_of(result: SimulationResult) -> SimulationResult | None:
    """Run the rigid counterpart of a result, for the ``rigid`` figure.

    The result's stored scenario with the beam rigid
    (:func:`varbeam.run.simulation.rigid_counterpart`: the rigid variable-length
    pendulum with the same length profile, support, payload and loads), run up to
    the time the result reached, with only the series the figure compares
    (:data:`varbeam.run.simulation.RIGID_SERIES`): a fraction of a second. Its warnings
    are not shown (they are about the rigid run, not the user's).

    Parameters
    ----------
    result : SimulationResult
        A run (complete or not) or a result read from a file.

    Returns
    -------
    SimulationResult or None
        The rigid run; None for a result without samples (nothing to compare), for a
        driven hub (its theta is prescribed: the rigid pendulum's would be the same,
        and its figures are the hub's) and where the stored scenario cannot be read
        back or run rigid.
    """
    from varbeam.presentation.plotting.figures import is_hub_run
    from varbeam.run.simulation import RIGID_SERIES, rigid_counterpart, simulate
    from varbeam.scenario import ScenarioError, parse_scenario

    ds = result.dataset
    time = ds["time"].values
    if not time.size or is_hub_run(result):
        return None
    try:
        rigid = rigid_counterpart(parse_scenario(str(ds.attrs["scenario"]), "stored scenario"))
        t_reached = float(time[-1])
        if t_reached < rigid.solver.t_end:
            rigid = rigid.model_copy(
                update={"solver": rigid.solver.model_copy(update={"t_end": t_reached})}
            )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return simulate(rigid, series=RIGID_SERIES)
    except (KeyError, ScenarioError, ValueError):
        return None


def rigid_counterparts(results: Sequence[SimulationResult]) -> list[SimulationResult | None]:
    """The rigid counterpart of each result (:func:`rigid_counterpart_of`), in order.

    Parameters
    ----------
    results : sequence of SimulationResult
        Runs or results read from files.

    Returns
    -------
    list of SimulationResult or None
        One entry per result, for :func:`varbeam.presentation.plotting.write_plots` (``rigid=``).
    """
    return [rigid_counterpart_of(result) for result in results]


def render_animation(result: SimulationResult, path: Path, **options: float | None) -> Path:
    """Write the animation of a result under a progress bar (simulated time of the frames).

    Parameters
    ----------
    result : SimulationResult
        The run to animate.
    path : Path
        The animation file (``.mp4``, ``.gif`` or ``.html``).
    **options
        Those of :class:`varbeam.presentation.plotting.BeamAnimation` (``fps``, ``speed``,
        ``start``, ``end``, ``scale``).

    Returns
    -------
    Path
        The file written.
    """
    from varbeam.presentation.plotting.animation import BeamAnimation

    anim = BeamAnimation(result, **options)
    return with_progress(
        f"animate {path.name}", float(anim.times[-1]), lambda progress: anim.save(path, progress)
    )


def unsaved(csv: Path | None, plot: Path | None, animate: Path | None) -> str:
    """The one line that says a run without ``--output`` kept no result file.

    Parameters
    ----------
    csv, plot, animate : Path, optional
        The run's other destinations (what it did keep).

    Returns
    -------
    str
        What was not saved, and the option that saves it.
    """
    others = (("the CSV table", csv), ("the figures", plot), ("the animation", animate))
    kept = [what for what, given in others if given is not None]
    read = "varbeam plot, animate and resume read it"
    if not kept:
        return f"nothing was saved: run with -o RUN.nc to keep the results ({read})"
    return (
        f"no result file was written, only {' and '.join(kept)}: run with -o RUN.nc to "
        f"keep the results ({read})"
    )


def finish_run(
    result: SimulationResult,
    output: Path | None,
    csv: Path | None,
    plot: Path | None,
    name: str,
    animate: Path | None = None,
) -> None:
    """Summary, CSV, figures and animation after a run (the NetCDF file is already written).

    Without ``output`` a last line says that no result file was kept
    (:func:`unsaved`).

    Parameters
    ----------
    result : SimulationResult
        The run, complete or not.
    output : Path, optional
        The NetCDF file the run wrote (listed with the files written).
    csv : Path, optional
        ``--csv``: write the time series here.
    plot : Path, optional
        ``--plot``: write the figures of :func:`varbeam.presentation.plotting.write_figures` into
        this directory, the rigid counterpart (:func:`rigid_counterpart_of`) run for
        them first.
    name : str
        The figures' file name prefix (the scenario's name).
    animate : Path, optional
        ``--animate``: write the animation here.

    Raises
    ------
    typer.Exit
        Status 1 (:data:`EXIT_INCOMPLETE`) if a file could not be written (a
        destination that went away during the run) or the run did not finish;
        status 130 (:data:`EXIT_INTERRUPTED`) if SIGINT or SIGTERM stopped it, after
        the CSV file (no figures, no animation) and one line on what was kept.
    """
    from varbeam.presentation.cli.interrupted import kept_on_disk
    from varbeam.run.simulation import was_interrupted

    interrupted = was_interrupted(result)
    if interrupted:  # a stopped run goes no further than its data
        plot = animate = None
    summary(result)
    attrs = result.dataset.attrs
    con = stderr()
    if "tolerance_m" in attrs:
        met = "met" if attrs["tolerance_met"] else "NOT met"
        con.print(
            f"tolerance {attrs['tolerance_m']:g} m {met}: chose {attrs['tolerance_choice']}",
            highlight=False,
            markup=False,
            soft_wrap=True,
        )
    if "error_estimate" in attrs:
        con.print(attrs["error_estimate"], highlight=False, markup=False, soft_wrap=True)
    written = [output] if output is not None else []
    try:
        if csv is not None:
            written.append(result.to_csv(csv))
        if plot is not None:
            from varbeam.presentation.plotting import write_figures

            rigid = rigid_counterpart_of(result)
            written.extend(write_figures(result, plot, name, rigid=rigid))
        if animate is not None:
            try:
                written.append(render_animation(result, animate))
            except ValueError as exc:  # e.g. a run that stopped at its first sample
                raise OSError(f"--animate: {exc}") from None
    except OSError as exc:
        # checked before the run; this is a destination that went away during it
        wrote(written)
        say("[bold red]error:[/]", str(exc))
        raise typer.Exit(EXIT_INCOMPLETE) from None
    wrote(written)
    if interrupted:
        stopped = result.message.removeprefix("interrupted ")  # "by SIGINT at t = 2.33 s"
        say("[bold yellow]interrupted:[/]", f"{stopped}; {kept_on_disk(output)}")
        raise typer.Exit(EXIT_INTERRUPTED)
    if output is None:
        note(unsaved(csv, plot, animate))
    if not result.complete:
        say("[bold yellow]incomplete:[/]", result.message)
        raise typer.Exit(EXIT_INCOMPLETE)
