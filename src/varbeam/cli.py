"""The ``varbeam`` command line.

Heavy modules (NumPy, SciPy, Numba, xarray, matplotlib) are imported inside the
commands, so that ``varbeam --help`` and input errors answer at once.
"""

from __future__ import annotations

import contextlib
import sys
import warnings
from pathlib import Path
from typing import Annotated

import typer
from typer.core import TyperCommand, TyperGroup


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

EXIT_INPUT = 2
EXIT_INCOMPLETE = 1

# options shared by several commands
ScenarioArg = Annotated[str, typer.Argument(help="built-in scenario name or a TOML file")]
CsvOption = Annotated[Path | None, typer.Option("--csv", help="write the time series as CSV")]
PlotOption = Annotated[
    Path | None, typer.Option("--plot", help="write Figures 3 and 4 (PNG) into this directory")
]
FlushOption = Annotated[
    float, typer.Option("--flush-every", help="rewrite OUTPUT.partial every S wall seconds")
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


def _stderr():
    from rich.console import Console

    return Console(stderr=True)


def _say(label: str, message: str) -> None:
    """One labelled line on stderr; the message is literal text (no rich markup)."""
    from rich.markup import escape

    _stderr().print(f"{label} {escape(message)}", highlight=False, soft_wrap=True)


def _fail(message: str, debug: bool = False) -> None:
    """Print a one-line error (or re-raise under --debug) and exit with status 2."""
    if debug:
        raise
    _say("[bold red]error:[/]", message)
    raise typer.Exit(EXIT_INPUT)


def writable_directory(option: str, directory: Path, target: Path | None = None) -> None:
    """Create ``directory`` if missing and refuse it unless files can be created in it.

    ``os.access`` answers for ordinary permissions; a probe file catches what it
    cannot see (root on a read-only or virtual file system, access control lists).
    The message names the option and the user's path (``target``, a file to be
    written in ``directory``, or the directory itself).
    """
    import os
    import tempfile

    where = f"{option}: cannot write '{target or directory}'"
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise ValueError(f"{where}: a part of the path is not a directory") from None
    except OSError as exc:
        raise ValueError(f"{where}: {exc.strerror or exc}") from None
    if not directory.is_dir():
        raise ValueError(f"{where}: not a directory")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise ValueError(f"{where}: permission denied")
    try:
        fd, probe = tempfile.mkstemp(prefix=".varbeam-probe.", dir=directory)
    except OSError as exc:
        raise ValueError(f"{where}: {exc.strerror or exc}") from None
    os.close(fd)
    os.unlink(probe)


def check_destinations(
    output: Path | None = None,
    csv: Path | None = None,
    plot: Path | None = None,
    output_option: str = "--output",
) -> None:
    """Refuse, before a run, destinations its results could not be written to.

    Missing parent directories are created (as ``--plot`` creates its directory),
    and every directory that will receive a file is checked for writability, so
    that a long run never ends with nowhere to put its results.
    """
    for option, path in ((output_option, output), ("--csv", csv)):
        if path is None:
            continue
        if path.is_dir():
            raise ValueError(f"{option}: '{path}' is a directory; give a file name")
        writable_directory(option, path.parent, path)
    if output is not None and output.suffix.lower() == ".csv":
        raise ValueError(f"--output writes NetCDF, not CSV: use --csv {output} for CSV")
    if plot is not None:
        if plot.exists() and not plot.is_dir():
            raise ValueError(f"--plot: '{plot}' exists and is not a directory")
        writable_directory("--plot", plot)


def parse_modes(text: str) -> tuple[int, int]:
    """'B' or 'B,A' -> (bending, axial) mode counts."""
    parts = [p.strip() for p in text.split(",")]
    if not 1 <= len(parts) <= 2 or not all(p.isdigit() for p in parts):
        raise ValueError(f"--modes takes B or B,A with non-negative integers, got '{text}'")
    bending = int(parts[0])
    axial = int(parts[1]) if len(parts) == 2 else 0
    return bending, axial


def _load(name_or_file: str, modes: str | None, strict: bool = False, strain: str | None = None):
    from . import modified
    from .scenario import ScenarioError, load_scenario, unit_warnings
    from .simulation import with_modes

    scenario = load_scenario(name_or_file)
    problems = unit_warnings(scenario) if strict else []
    if problems:
        raise ScenarioError("; ".join(problems) + " (refused by --strict)")
    if strain is not None:
        if strain not in ("linear", "quadratic"):
            raise ValueError(f"--strain must be 'linear' or 'quadratic', got '{strain}'")
        scenario = modified(scenario, {"beam.strain": strain})
    if modes is not None:
        scenario = with_modes(scenario, *parse_modes(modes))
    return scenario


def _located(exc: Exception, source: str) -> str:
    """The message of an error found after loading, prefixed by the scenario's source."""
    message = str(exc)
    return message if message.startswith(source) else f"{source}: {message}"


def _with_progress(label: str, t_end: float, work):
    """Run ``work(progress_callback)`` under a progress bar on stderr (on a terminal).

    Elsewhere (a pipe, a log file) there is no bar: a transient bar would leave an
    empty first line behind.
    """
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    if not _stderr().is_terminal:
        return work(None)

    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("t = {task.completed:.3f} / {task.total:g} s"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=_stderr(), transient=True) as bar:
        task = bar.add_task(label, total=t_end)
        return work(lambda t: bar.update(task, completed=t))


@contextlib.contextmanager
def _plain_warnings():
    """Print each warning raised inside as one line ``warning: ...`` (once per message).

    Python's own format adds the source file and the code line, which mean nothing
    to a user of the command line.
    """
    shown: set[str] = set()

    def show(message, category, filename, lineno, file=None, line=None):
        text = str(message)
        if text not in shown:
            shown.add(text)
            _say("[yellow]warning:[/]", text)

    with warnings.catch_warnings():
        warnings.simplefilter("always", UserWarning)
        warnings.showwarning = show
        yield


def _summary(result) -> None:
    import json

    import numpy as np
    from rich.markup import escape

    ds = result.dataset
    con = _stderr()
    method = json.loads(ds.attrs.get("integrator_settings", "{}")).get("method", "")
    # Radau (SciPy) does its own Newton iterations and does not report them
    newton = (
        "" if method.startswith("radau") else f"{ds.attrs['newton_iterations']} Newton iterations, "
    )
    con.print(
        f"[bold]{escape(str(ds.attrs.get('scenario_name', '')))}[/] ({ds.attrs['model']}, "
        f"{ds.attrs['degrees_of_freedom']} coordinates): {ds.attrs['steps']} steps, "
        f"{newton}integration {ds.attrs['integration_wall_time_s']:.3f} s",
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


@app.command(cls=_Command)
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
    debug: DebugOption = False,
) -> None:
    """Run a scenario and write its results."""
    from .scenario import ScenarioError
    from .simulation import simulate

    with _plain_warnings():
        try:
            if flush_every <= 0.0:
                raise ValueError(f"--flush-every must be > 0 s, got {flush_every}")
            sc = _load(scenario, modes, strict, strain)
            if tolerance is not None:
                from .scenario import modified

                sc = modified(
                    sc,
                    {"solver.tolerance": tolerance, "solver.step": 1e-3, "mesh.elements": 5},
                )
            check_destinations(output, csv, plot)
            if animate is not None:
                _animation_destination("--animate", animate)
            result = _with_progress(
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
        except KeyboardInterrupt:
            # a single run returns what it computed; this is a sequence of runs (a
            # tolerance's sizing, or the companions of an error estimate) cut short
            kept = f"; the run's own results are in {output}" if output and output.exists() else ""
            _say(
                "[bold yellow]interrupted:[/]",
                f"the runs of the error estimate or of the tolerance were not finished{kept}",
            )
            raise typer.Exit(130) from None
        except (ScenarioError, ValueError, OSError) as exc:
            _fail(_located(exc, scenario), debug)
        _finish(result, output, csv, plot, sc.name or "run", animate)


def _finish(
    result,
    output: Path | None,
    csv: Path | None,
    plot: Path | None,
    name: str,
    animate: Path | None = None,
) -> None:
    """Summary, CSV, figures and animation after a run (the NetCDF file is already written)."""
    _summary(result)
    attrs = result.dataset.attrs
    if "tolerance_m" in attrs:
        met = "met" if attrs["tolerance_met"] else "NOT met"
        _stderr().print(
            f"tolerance {attrs['tolerance_m']:g} m {met}: chose {attrs['tolerance_choice']}",
            highlight=False,
            markup=False,
            soft_wrap=True,
        )
    if "error_estimate" in attrs:
        _stderr().print(attrs["error_estimate"], highlight=False, markup=False, soft_wrap=True)
    written = [output] if output is not None else []
    con = _stderr()
    try:
        if csv is not None:
            written.append(result.to_csv(csv))
        if plot is not None:
            from .plotting import write_figures

            written.extend(write_figures(result, plot, name))
        if animate is not None:
            try:
                written.append(_render_animation(result, animate))
            except ValueError as exc:  # e.g. a run that stopped at its first sample
                raise OSError(f"--animate: {exc}") from None
    except OSError as exc:
        # checked before the run; this is a destination that went away during it
        for path in written:
            con.print(f"  wrote {path}", highlight=False, markup=False)
        _say("[bold red]error:[/]", str(exc))
        raise typer.Exit(EXIT_INCOMPLETE) from None
    for path in written:
        con.print(f"  wrote {path}", highlight=False, markup=False)
    if not result.complete:
        _say("[bold yellow]incomplete:[/]", result.message)
        raise typer.Exit(EXIT_INCOMPLETE)


@app.command(cls=_Command)
def resume(
    output: Annotated[Path, typer.Argument(help="the run's output file RUN.nc")],
    csv: CsvOption = None,
    plot: PlotOption = None,
    flush_every: FlushOption = 5.0,
    debug: DebugOption = False,
) -> None:
    """Continue a killed or interrupted run from its last checkpoint."""
    from .results.recorder import load_checkpoint
    from .scenario import ScenarioError, parse_scenario
    from .simulation import resume as resume_run

    with _plain_warnings():
        try:
            stored = load_checkpoint(output).scenario_toml
            # the resumed run rewrites OUTPUT.partial and OUTPUT next to it
            check_destinations(output, csv, plot, output_option="resume")
            t_end = parse_scenario(stored).solver.t_end
            result = _with_progress(
                output.name, t_end, lambda progress: resume_run(output, progress, flush_every)
            )
        except (ScenarioError, ValueError, OSError) as exc:
            _fail(str(exc), debug)
        name = str(result.dataset.attrs.get("scenario_name") or "run")
        _finish(result, output, csv, plot, name)


@app.command(cls=_Command)
def scenarios() -> None:
    """List the built-in scenarios."""
    from .scenario import builtin_names, load_scenario

    for name in builtin_names():
        sc = load_scenario(name)
        typer.echo(f"{name:24s} {sc.description}")


@app.command(cls=_Command)
def show(name: Annotated[str, typer.Argument(help="built-in scenario name")]) -> None:
    """Print a built-in scenario's TOML (a starting point for your own file)."""
    from .scenario import ScenarioError, builtin_text

    try:
        typer.echo(builtin_text(name), nl=False)
    except ScenarioError as exc:
        _fail(str(exc))


@app.command(cls=_Command)
def validate(
    scenario: ScenarioArg, strict: StrictOption = False, debug: DebugOption = False
) -> None:
    """Check a scenario without running it."""
    from .scenario import ScenarioError
    from .simulation import build_system, preflight

    try:
        sc = _load(scenario, None, strict)
        model = sc.to_model()
        t_end, reason, notes = preflight(sc, model)
        disc = build_system(sc, model)
    except (ScenarioError, ValueError) as exc:
        _fail(_located(exc, scenario), debug)
    sys_ = disc.system
    for note in notes:
        _say("[yellow]warning:[/]", note)
    typer.echo(
        f"{scenario}: valid ({sys_.label}, {sys_.n_coordinates} coordinates, "
        f"{sc.mesh.elements} elements, t_end = {t_end:g} s"
        + (f"; {reason}" if reason else "")
        + ")"
    )


@app.command(cls=_Command)
def compare(
    scenario: ScenarioArg,
    modes: Annotated[
        str,
        typer.Option(
            "--modes", help="one reduced model per bending-mode count, e.g. 1,2,4 (see --axial)"
        ),
    ] = "1,2,4",
    axial: Annotated[int, typer.Option("--axial", help="axial modes added to each")] = 0,
    output_dir: Annotated[Path, typer.Option("--output-dir", help="where to write")] = Path("."),
    repeats: Annotated[
        int, typer.Option("--repeats", help="time each model this many times, keep the fastest")
    ] = 3,
    debug: DebugOption = False,
) -> None:
    """Full model against Craig-Bampton models: Fig. 4 overlay and Table 2 (Markdown, CSV)."""
    from .comparison import compare as run_compare
    from .comparison import write_comparison
    from .scenario import ScenarioError

    with _plain_warnings():
        try:
            parts = [m.strip() for m in modes.split(",") if m.strip()]
            if not parts or not all(p.isdigit() and int(p) >= 1 for p in parts):
                raise ValueError(
                    f"--modes takes bending-mode counts >= 1 separated by commas, got '{modes}'"
                )
            counts = [int(p) for p in parts]
            repeated = sorted({c for c in counts if counts.count(c) > 1})
            if repeated:
                raise ValueError(
                    f"--modes lists {', '.join(map(str, repeated))} more than once, got '{modes}' "
                    "(one reduced model per bending-mode count)"
                )
            if output_dir.exists() and not output_dir.is_dir():
                raise ValueError(f"--output-dir: '{output_dir}' exists and is not a directory")
            writable_directory("--output-dir", output_dir)
            if axial < 0:
                raise ValueError(f"--axial must be >= 0, got {axial}")
            sc = _load(scenario, None)
            results = run_compare(sc, counts, axial, repeats=repeats)
        except (ScenarioError, ValueError, OSError) as exc:
            _fail(str(exc), debug)
        paths = write_comparison(results, output_dir, sc.name or "run")
        typer.echo(paths[1].read_text(encoding="utf-8"))
        for path in paths:
            _stderr().print(f"  wrote {path}", highlight=False, markup=False)
        stopped = [(label, res) for label, res in results if not res.complete]
        for label, res in stopped:
            reached = float(res.dataset["time"].values[-1]) if res.dataset.sizes["time"] else 0.0
            _say(
                "[bold yellow]incomplete:[/]",
                f"{label} reached t = {reached:g} of {sc.solver.t_end:g} s: {res.message}",
            )
        if stopped:
            raise typer.Exit(EXIT_INCOMPLETE)


@app.command(cls=_Command)
def modes(
    scenario: ScenarioArg,
    lengths: Annotated[
        str | None,
        typer.Option(
            "--lengths", help="MIN:MAX:N lengths (m), or one length; default: the run's extremes"
        ),
    ] = None,
    hub_rate: Annotated[
        float | None, typer.Option("--hub-rate", help="hub rate (rad/s) to linearise about")
    ] = None,
    hub_rates: Annotated[
        str | None,
        typer.Option("--hub-rates", help="MIN:MAX:N hub rates (rad/s): a Campbell diagram"),
    ] = None,
    reduction: Annotated[
        str | None,
        typer.Option("--modes", help="compare with Craig-Bampton modes B[,A] (0: full only)"),
    ] = None,
    count: Annotated[int, typer.Option("--count", help="modes per model in the table")] = 4,
    plot: Annotated[
        Path | None,
        typer.Option("--plot", help="write frequency, Campbell and mode-shape figures (PNG) here"),
    ] = None,
    csv: Annotated[Path | None, typer.Option("--csv", help="write the table as CSV")] = None,
    strict: StrictOption = False,
    debug: DebugOption = False,
) -> None:
    """Natural frequencies and mode shapes against length and hub rate (full and reduced)."""
    from rich.markup import escape

    from .scenario import ScenarioError

    with _plain_warnings():
        try:
            from .modal_analysis import modal_survey, parse_range

            if hub_rate is not None and hub_rates is not None:
                raise ValueError("give --hub-rate R or --hub-rates A:B:N, not both")
            grid = None if lengths is None else parse_range(lengths, "--lengths", positive=True)
            rates = None if hub_rate is None else [hub_rate]
            if hub_rates is not None:
                rates = parse_range(hub_rates, "--hub-rates", positive=False)
            if count < 1:
                raise ValueError(f"--count must be an integer >= 1, got {count}")
            kept = None if reduction is None else parse_modes(reduction)
            check_destinations(csv=csv, plot=plot)
            sc = _load(scenario, None, strict)
            survey = modal_survey(sc, grid, rates, kept, count)
        except (ScenarioError, ValueError, OSError) as exc:
            if debug:
                raise
            message = str(exc) if str(exc).startswith("--") else _located(exc, scenario)
            # emoji=False: rich would draw "A:B:N" as "A", a B emoji, "N"
            _stderr().print(f"[bold red]error:[/] {escape(message)}", emoji=False, soft_wrap=True)
            raise typer.Exit(EXIT_INPUT) from None
        from rich.console import Console

        out = Console(width=None if Console().is_terminal else 160)
        out.print(survey.table())
        for note in survey.notes:
            _say("note:", note)
        written = []
        if csv is not None:
            written.append(survey.to_csv(csv))
        if plot is not None:
            from .modal_analysis import write_modal_figures

            written.extend(write_modal_figures(survey, plot))
        for path in written:
            _stderr().print(f"  wrote {path}", highlight=False, markup=False)


# ---------------------------------------------------------------- varbeam sweep


def _sweep_progress(console, total: int, label: str):
    """A rich progress bar (cases done, failed, time left) and its callback."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    bar = Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("cases, {task.fields[failed]} failed,"),
        TimeRemainingColumn(),
        TextColumn("left,"),
        TimeElapsedColumn(),
        console=console,
        transient=True,
    )
    task = bar.add_task(label, total=total, failed=0)
    state = {"first": True}

    def update(p) -> None:
        if state["first"]:
            state["first"] = False
            bar.reset(task, total=p.total, completed=p.done, failed=p.failed)
        else:
            bar.update(task, completed=p.done, failed=p.failed)

    return bar, update


@app.command(cls=_Command)
def sweep(
    study: Annotated[
        str,
        typer.Argument(
            help="study file (TOML) or built-in study: reverse-spaghetti-map, "
            "reverse-spaghetti-map-strain"
        ),
    ],
    output: Annotated[
        Path | None,
        typer.Option("--output", "-o", help="Zarr store (default: STUDY-NAME.zarr here)"),
    ] = None,
    netcdf: Annotated[
        Path | None, typer.Option("--netcdf", help="also write the dataset as NetCDF here")
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option("--scheduler", help="address of a Dask scheduler (default: a LocalCluster)"),
    ] = None,
    workers: Annotated[
        int | None, typer.Option("--workers", help="LocalCluster worker processes (default: cores)")
    ] = None,
    batch_size: Annotated[
        int | None, typer.Option("--batch-size", help="cases per Dask task (default: automatic)")
    ] = None,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="write the heat map and line plots (PNG) here")
    ] = None,
    overwrite: Annotated[
        bool,
        typer.Option("--overwrite", help="replace a store that holds another study", metavar=""),
    ] = False,
    dry_run: Annotated[
        bool,
        typer.Option("--dry-run", help="validate every case and stop (nothing runs)", metavar=""),
    ] = False,
    debug: DebugOption = False,
) -> None:
    """Run a parameter study on Dask; results in one Zarr store, continued on a rerun."""
    from .scenario import ScenarioError

    con = _stderr()
    try:
        from .study import load_study, plan_study

        if workers is not None and workers < 1:
            raise ValueError(f"--workers must be >= 1, got {workers}")
        if batch_size is not None and batch_size < 1:
            raise ValueError(f"--batch-size must be >= 1, got {batch_size}")
        if workers is not None and scheduler is not None:
            raise ValueError(
                "--workers sizes the LocalCluster; with --scheduler start the workers there"
            )
        spec, folder = load_study(study)
        plan = plan_study(spec, folder=folder)
        plan.validate()
        store = output or Path(f"{spec.name or 'study'}.zarr")
        if store.exists() and not store.is_dir():
            raise ValueError(f"--output: '{store}' exists and is not a Zarr store (a directory)")
        writable_directory("--output", store.parent, store)
        check_destinations(netcdf, None, plot, output_option="--netcdf")
    except (ScenarioError, ValueError, OSError) as exc:
        _fail(str(exc), debug)
    shape = " x ".join(str(n) for _, n in plan.dims)
    con.print(
        f"study {spec.name}: {plan.size} cases ({shape}: {', '.join(d for d, _ in plan.dims)}), "
        f"all valid; store {store}",
        highlight=False,
        markup=False,
        soft_wrap=True,
    )
    if dry_run:
        return
    from .study import run_study
    from .study.engine import summary

    bar = None
    started: dict[str, int] = {}

    def progress(p) -> None:
        if not started:
            started["done"] = p.done
            if p.done:
                con.print(
                    f"continuing: {p.done} of {p.total} cases already in the store, "
                    f"running {p.total - p.done}",
                    highlight=False,
                    markup=False,
                )
        if update is not None:
            update(p)

    update = None
    if con.is_terminal:
        bar, update = _sweep_progress(con, plan.size, spec.name or "sweep")
    try:
        with bar if bar is not None else contextlib.nullcontext():
            ds, report = run_study(
                plan,
                output=store,
                scheduler=scheduler,
                workers=workers,
                batch_size=batch_size,
                overwrite=overwrite,
                progress=progress,
            )
    except KeyboardInterrupt:
        _say(
            "[bold yellow]interrupted:[/]",
            f"finished batches are in {store}; rerun the same command to continue",
        )
        raise typer.Exit(130) from None
    except (ScenarioError, ValueError, OSError) as exc:
        _fail(str(exc), debug)
    except Exception as exc:  # the scheduler is unreachable, a worker cannot start...
        if debug:
            raise
        _say("[bold red]error:[/]", f"{type(exc).__name__}: {exc}")
        raise typer.Exit(EXIT_INCOMPLETE) from None
    status = ds["status"].values.astype(object)
    counts = {k: int((status == k).sum()) for k in ("complete", "stopped", "refused", "error")}
    con.print(summary(report, counts), highlight=False, markup=False, soft_wrap=True)
    written = [store]
    if netcdf is not None:
        from .study.store import to_netcdf

        written.append(to_netcdf(ds, netcdf))
    if plot is not None:
        from .study.plots import write_study_figures

        written.extend(write_study_figures(ds, plot, spec.name or "study"))
    for path in written:
        con.print(f"  wrote {path}", highlight=False, markup=False)
    if counts["error"]:
        _say(
            "[bold yellow]incomplete:[/]",
            f"{counts['error']} case(s) failed unexpectedly (status 'error', reason in the store)",
        )
        raise typer.Exit(EXIT_INCOMPLETE)


# ---------------------------------------------------------------- varbeam animate, plot


def _animation_destination(option: str, path: Path) -> None:
    """Refuse an animation file whose format is unknown or that cannot be written."""
    from .plotting.animation import animation_format

    animation_format(path, option)
    if path.is_dir():
        raise ValueError(f"{option}: '{path}' is a directory; give a file name")
    writable_directory(option, path.parent, path)


def _render_animation(result, path: Path, **options) -> Path:
    """Write the animation of ``result`` under a progress bar (simulated time of the
    frames); ``options`` are those of :class:`varbeam.plotting.BeamAnimation`."""
    from .plotting.animation import BeamAnimation

    anim = BeamAnimation(result, **options)
    return _with_progress(
        f"animate {path.name}", float(anim.times[-1]), lambda progress: anim.save(path, progress)
    )


ResultArg = Annotated[
    Path, typer.Argument(metavar="RUN.nc", help="a result file (RUN.nc, or RUN.nc.partial)")
]


@app.command(cls=_Command)
def animate(
    result_file: ResultArg,
    output: Annotated[
        Path | None,
        typer.Option("--output", "-o", help="the animation: FILE.mp4 | FILE.gif | FILE.html"),
    ] = None,
    fps: Annotated[float, typer.Option("--fps", help="frames per second")] = 30.0,
    speed: Annotated[
        float, typer.Option("--speed", help="simulated seconds per second (1: real time)")
    ] = 1.0,
    start: Annotated[
        float | None, typer.Option("--start", help="first simulated time shown (s)")
    ] = None,
    end: Annotated[
        float | None, typer.Option("--end", help="last simulated time shown (s)")
    ] = None,
    scale: Annotated[
        float, typer.Option("--scale", help="exaggerate the elastic deflection by this factor")
    ] = 1.0,
    debug: DebugOption = False,
) -> None:
    """Animate a result: the beam in the plane over time (MP4, GIF or HTML)."""
    from .results.stored import open_result
    from .scenario import ScenarioError

    with _plain_warnings():
        try:
            if output is None:
                raise ValueError("--output: give the animation file (allowed: .mp4, .gif, .html)")
            _animation_destination("--output", output)
            result = open_result(result_file)
            path = _render_animation(
                result, output, fps=fps, speed=speed, start=start, end=end, scale=scale
            )
        except (ScenarioError, ValueError, OSError) as exc:
            _fail(str(exc), debug)
    _stderr().print(f"  wrote {path}", highlight=False, markup=False, soft_wrap=True)


@app.command(cls=_Command)
def plot(
    result_files: Annotated[
        list[Path],
        typer.Argument(
            metavar="RUN.nc",
            help="result files (complete or not, or RUN.nc.partial); several share each figure",
        ),
    ],
    output_dir: Annotated[
        Path, typer.Option("--output-dir", "-o", help="where to write the PNG files")
    ] = Path("."),
    what: Annotated[
        list[str] | None,
        typer.Option(
            "--what",
            help="figures, repeated or comma-separated: path, tip, theta, rigid, shapes, "
            "deflection, loads, energy, frequencies, all (default: all, in this order)",
        ),
    ] = None,
    debug: DebugOption = False,
) -> None:
    """Figures from result files: motion, deflection, loads, energies, frequencies."""
    from .scenario import ScenarioError

    with _plain_warnings():
        try:
            from .plotting.figures import figure_names, write_plots
            from .results.stored import open_result

            names = figure_names(what)
            if output_dir.exists() and not output_dir.is_dir():
                raise ValueError(f"--output-dir: '{output_dir}' exists and is not a directory")
            writable_directory("--output-dir", output_dir)
            results = [open_result(path) for path in result_files]
            paths, notes = write_plots(results, output_dir, names)
        except (ScenarioError, ValueError, OSError) as exc:
            _fail(str(exc), debug)
    for note in notes:
        _say("note:", note)
    for path in paths:
        _stderr().print(f"  wrote {path}", highlight=False, markup=False, soft_wrap=True)


def main() -> None:
    """Console-script entry point."""
    try:
        app()
    except KeyboardInterrupt:
        sys.exit(130)


if __name__ == "__main__":
    main()
