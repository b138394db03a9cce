"""``varbeam sweep``: a parameter study on Dask, its results in one Zarr store."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Annotated

import typer

from varbeam.presentation.cli.app import EXIT_INCOMPLETE, DebugOption
from varbeam.presentation.cli.common import (
    RESULT_SUFFIXES,
    check_destinations,
    command_errors,
    file_destination,
    result_suffix,
    say,
    stderr,
    writable_directory,
    wrote,
)

__all__ = ["sweep"]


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


def store_destination(store: Path) -> None:
    """Refuse a study store (``--output``) that is not, and cannot become, a directory.

    A Zarr store is a directory: a symbolic link to one is followed; a regular
    file, a FIFO, a socket or a device is refused (``--overwrite`` would delete it),
    and so is a result file's suffix (that is ``--netcdf``).

    Raises
    ------
    ValueError
        One line naming ``--output``, the path and what it is.
    """
    from varbeam.results.files import special_kind, write_target

    kind = special_kind(store)
    if kind is not None and kind != "a directory":
        raise ValueError(f"--output: '{store}' is {kind}, not a Zarr store (a directory)")
    if kind is None and store.exists():
        raise ValueError(f"--output: '{store}' exists and is not a Zarr store (a directory)")
    if kind is None and store.suffix.lower() in RESULT_SUFFIXES:
        raise ValueError(
            f"--output: '{store}' is the study's Zarr store (a directory, e.g. STUDY.zarr); "
            f"for a NetCDF file use --netcdf {store}"
        )
    target = write_target(store)
    writable_directory("--output", target.parent, store)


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
    con = stderr()
    with command_errors(debug):
        from varbeam.studies.sweep import load_study, plan_study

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
        store_destination(store)
        if netcdf is not None:
            file_destination("--netcdf", netcdf)
            result_suffix("--netcdf", netcdf, hints=False)
        check_destinations(plot=plot)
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
    from varbeam.studies.sweep import run_study
    from varbeam.studies.sweep.engine import summary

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
    # an input error is one line with status 2; anything else (the scheduler is
    # unreachable, a worker cannot start...) one line with status 1: finished
    # batches are kept in the store
    with command_errors(
        debug,
        interrupted=lambda: f"finished batches are in {store}; rerun the same command to continue",
        unexpected=True,
    ):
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
    status = ds["status"].values.astype(object)
    counts = {k: int((status == k).sum()) for k in ("complete", "stopped", "refused", "error")}
    con.print(summary(report, counts), highlight=False, markup=False, soft_wrap=True)
    written = [store]
    if netcdf is not None:
        from varbeam.studies.sweep.store import to_netcdf

        written.append(to_netcdf(ds, netcdf))
    if plot is not None:
        from varbeam.studies.sweep.plots import write_study_figures

        written.extend(write_study_figures(ds, plot, spec.name or "study"))
    wrote(written)
    if counts["error"]:
        say(
            "[bold yellow]incomplete:[/]",
            f"{counts['error']} case(s) failed unexpectedly (status 'error', reason in the store)",
        )
        raise typer.Exit(EXIT_INCOMPLETE)
