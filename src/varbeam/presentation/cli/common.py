"""What the commands of ``varbeam`` share: errors, messages, progress, checks, scenarios.

* :func:`command_errors` - the one place where an input error (a
  :class:`~varbeam.scenario.ScenarioError`, ``ValueError`` or ``OSError``) becomes
  the one-line ``error: ...`` on stderr and exit status 2 (the traceback with
  ``--debug``), and where Ctrl-C becomes an ``interrupted: ...`` line.
* :func:`say`, :func:`warn`, :func:`note`, :func:`wrote` - labelled lines on stderr,
  literal text (no rich markup).
* :func:`plain_warnings`, :func:`with_progress` - Python warnings as one line each,
  a progress bar on a terminal.
* :func:`writable_directory`, :func:`check_destinations`, :func:`file_destination`,
  :func:`directory_destination`, :func:`output_directory`,
  :func:`animation_destination`, :func:`result_suffix` - destinations refused before
  a run, so that a long run never ends with nowhere to put its results and no
  destination is destroyed (a symbolic link is followed to its target; a FIFO, a
  socket, a device or a directory is refused).
* :func:`load`, :func:`parse_modes`, :func:`located` - a scenario with the
  command-line overrides, and messages that name it.

What follows a run (summary, files, figures, animation) is in
:mod:`varbeam.presentation.cli.output`.

Heavy modules (NumPy, SciPy, Numba, xarray, matplotlib) are imported inside the
functions, so that ``varbeam --help`` and input errors answer at once.
"""

from __future__ import annotations

import contextlib
import math
import sys
import warnings
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

import typer

from varbeam.presentation.cli.app import EXIT_INCOMPLETE, EXIT_INPUT, EXIT_INTERRUPTED

if TYPE_CHECKING:
    import numpy as np
    from rich.console import Console

    from varbeam.scenario import Scenario

__all__ = [
    "INPUT_ERRORS",
    "RESULT_SUFFIXES",
    "animation_destination",
    "check_destinations",
    "command_errors",
    "directory_destination",
    "eta_text",
    "file_destination",
    "load",
    "located",
    "note",
    "output_directory",
    "parse_modes",
    "parse_range",
    "plain_warnings",
    "result_suffix",
    "say",
    "stderr",
    "warn",
    "with_progress",
    "writable_directory",
    "wrote",
]

#: What a command reports as one line with exit status 2 (ScenarioError is a ValueError).
INPUT_ERRORS: tuple[type[Exception], ...] = (ValueError, OSError)

_T = TypeVar("_T")

# -- messages on stderr -----------------------------------------------------------------


def stderr() -> Console:
    """A rich console on the current ``sys.stderr``.

    Returns
    -------
    rich.console.Console
        A new console each call, so that it writes where ``sys.stderr`` points now
        (a test runner swaps it for each invocation). Where stderr is not a terminal
        its lines are never wrapped (``soft_wrap``).
    """
    from rich.console import Console

    console = Console(stderr=True)
    if not console.is_terminal:
        # a log file or a pipe has no width: a line wrapped at 80 columns there reads
        # "L = 10.0000" and "m" on the next line
        console.soft_wrap = True
    return console


def say(label: str, message: str) -> None:
    """Print one labelled line on stderr.

    Parameters
    ----------
    label : str
        Rich markup, e.g. ``"[bold red]error:[/]"``.
    message : str
        Literal text: brackets are not markup and ``:name:`` is not an emoji (rich
        would draw "A:B:N" as "A", a B emoji, "N").
    """
    from rich.markup import escape

    stderr().print(f"{label} {escape(message)}", highlight=False, soft_wrap=True, emoji=False)


def warn(message: str) -> None:
    """Print ``warning: <message>`` on stderr.

    Parameters
    ----------
    message : str
        Literal text.
    """
    say("[yellow]warning:[/]", message)


def note(message: str) -> None:
    """Print ``note: <message>`` on stderr.

    Parameters
    ----------
    message : str
        Literal text.
    """
    say("note:", message)


def wrote(paths: Sequence[Path | str]) -> None:
    """Print ``  wrote <path>`` on stderr for each file written.

    Parameters
    ----------
    paths : sequence of Path or str
        The files (or Zarr stores) written, in order; a symbolic link is shown with
        the target that received the file.
    """
    from varbeam.results.files import write_target

    con = stderr()
    for path in paths:
        target = write_target(path)
        via = f" (the link's target {target})" if target != Path(path) else ""
        con.print(f"  wrote {path}{via}", highlight=False, markup=False, soft_wrap=True)


def located(exc: BaseException, source: str) -> str:
    """The message of an error, prefixed by the scenario's source unless it starts with it.

    Parameters
    ----------
    exc : BaseException
        An error found while loading the scenario (whose message names the file
        already) or after it (which does not).
    source : str
        The scenario argument as given (a built-in name or a file).

    Returns
    -------
    str
        ``"<source>: <message>"``, or the message itself if it starts with ``source``.
    """
    message = str(exc)
    return message if message.startswith(source) else f"{source}: {message}"


@contextlib.contextmanager
def command_errors(
    debug: bool = False,
    source: str | None = None,
    *,
    bare_options: bool = False,
    interrupted: Callable[[], str] | None = None,
    unexpected: bool = False,
) -> Iterator[None]:
    """Turn what the body of a command raises into one line on stderr and an exit status.

    An input error (:data:`INPUT_ERRORS`: a ``ScenarioError``, another
    ``ValueError``, an ``OSError``) prints ``error: <message>`` and exits with
    status 2 (:data:`EXIT_INPUT`); under ``--debug`` it propagates with its
    traceback instead.

    Parameters
    ----------
    debug : bool
        The command's ``--debug``: re-raise instead of the one line.
    source : str, optional
        The scenario argument: messages are prefixed with it (:func:`located`).
    bare_options : bool
        With ``source``: messages about an option (starting with ``--``) are not
        prefixed.
    interrupted : callable, optional
        On Ctrl-C, print ``interrupted: <interrupted()>`` and exit with status 130
        (:data:`EXIT_INTERRUPTED`); by default Ctrl-C propagates
        (:func:`varbeam.presentation.cli.main`
        exits with 130 without a message).
    unexpected : bool
        Also report any other exception as ``error: <type>: <message>`` with exit
        status 1 (:data:`EXIT_INCOMPLETE`), for work that may have been partly done
        (a sweep whose scheduler cannot be reached).

    Raises
    ------
    typer.Exit
        With the exit status, after the message.
    """
    try:
        yield
    except (typer.Exit, typer.Abort):
        raise
    except KeyboardInterrupt:
        if interrupted is None:
            raise
        say("[bold yellow]interrupted:[/]", interrupted())
        # an interrupt can leave an object half-built (an h5netcdf File cut short in
        # its constructor), whose __del__ then fails at exit: not the user's concern
        sys.unraisablehook = lambda unraisable: None
        raise typer.Exit(EXIT_INTERRUPTED) from None
    except INPUT_ERRORS as exc:
        if debug:
            raise
        message = str(exc)
        if source is not None and not (bare_options and message.startswith("--")):
            message = located(exc, source)
        say("[bold red]error:[/]", message)
        raise typer.Exit(EXIT_INPUT) from None
    except Exception as exc:
        if debug or not unexpected:
            raise
        say("[bold red]error:[/]", f"{type(exc).__name__}: {exc}")
        raise typer.Exit(EXIT_INCOMPLETE) from None


@contextlib.contextmanager
def plain_warnings() -> Iterator[None]:
    """Print each warning raised inside as one line ``warning: ...`` (once per message).

    Python's own format adds the source file and the code line, which mean nothing
    to a user of the command line.
    """
    shown: set[str] = set()

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        text = str(message)
        if text not in shown:
            shown.add(text)
            warn(text)

    with warnings.catch_warnings():
        warnings.simplefilter("always", UserWarning)
        warnings.showwarning = show
        yield


def eta_text(remaining: float | None) -> str:
    """The progress bar's ETA: ``"ETA 1:02:03"``, ``"ETA 4:05"``; ``"ETA --:--"`` while the
    rate is not known yet (before two progress reports), ``"ETA > 99 h"`` beyond.

    Parameters
    ----------
    remaining : float or None
        Wall seconds left at the current rate, None if unknown.
    """
    if remaining is None or not remaining == remaining:  # None or NaN
        return "ETA --:--"
    seconds = round(max(remaining, 0.0))
    if seconds >= 99 * 3600:
        return "ETA > 99 h"
    hours, rest = divmod(seconds, 3600)
    minutes, secs = divmod(rest, 60)
    return f"ETA {hours}:{minutes:02d}:{secs:02d}" if hours else f"ETA {minutes}:{secs:02d}"


def with_progress(
    label: str, t_end: float, work: Callable[[Callable[[float], None] | None], _T]
) -> _T:
    """Run ``work(progress_callback)`` under a progress bar on stderr (on a terminal),
    with the simulated time, the elapsed wall time and an ETA (:func:`eta_text`).

    Elsewhere (a pipe, a log file) there is no bar: a transient bar would leave an
    empty first line behind.

    Parameters
    ----------
    label : str
        The bar's description.
    t_end : float
        The simulated time (s) at which the work is done.
    work : callable
        Called with a callback taking the simulated time reached (s), or with None
        where there is no bar.

    Returns
    -------
    object
        What ``work`` returns.
    """
    from rich.progress import BarColumn, Progress, ProgressColumn, TextColumn, TimeElapsedColumn
    from rich.text import Text

    if not stderr().is_terminal:
        return work(None)

    class Remaining(ProgressColumn):
        """The ETA from the rate of simulated time over the last 30 s (rich's speed)."""

        def render(self, task) -> Text:
            return Text(eta_text(task.time_remaining), style="progress.remaining")

    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("t = {task.completed:.3f} / {task.total:g} s"),
        TimeElapsedColumn(),
        Remaining(),
    )
    with Progress(*columns, console=stderr(), transient=True) as bar:
        task = bar.add_task(label, total=t_end)
        return work(lambda t: bar.update(task, completed=t))


# -- destinations, checked before a run -------------------------------------------------


def writable_directory(option: str, directory: Path, target: Path | None = None) -> None:
    """Create ``directory`` if missing and refuse it unless files can be created in it.

    ``os.access`` answers for ordinary permissions; a probe file catches what it
    cannot see (root on a read-only or virtual file system, access control lists).

    Parameters
    ----------
    option : str
        The option the message names (``--csv``).
    directory : Path
        The directory that will receive a file.
    target : Path, optional
        The file to be written in ``directory``, named by the message as the user
        gave it (default: the directory itself).

    Raises
    ------
    ValueError
        ``<option>: cannot write '<target>': <why>``.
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


#: The suffixes of a result file (NetCDF-4, an HDF5 file), for ``run --output`` and
#: ``sweep --netcdf``.
RESULT_SUFFIXES = (".nc", ".nc4", ".h5")


def result_suffix(option: str, path: Path, hints: bool = True) -> None:
    """Refuse a result file whose suffix is not a result format's (:data:`RESULT_SUFFIXES`).

    Parameters
    ----------
    option : str
        The option the message names (``--output``).
    path : Path
        The result file.
    hints : bool
        Name the option of ``run`` that writes a CSV file or an animation when the
        suffix is theirs.

    Raises
    ------
    ValueError
        One line naming the option, the path and the allowed suffixes.
    """
    suffix = path.suffix.lower()
    if suffix in RESULT_SUFFIXES:
        return
    allowed = ", ".join(RESULT_SUFFIXES)
    other = {".csv": ("CSV", "--csv"), ".mp4": ("MP4", "--animate"), ".gif": ("GIF", "--animate")}
    other[".html"] = ("HTML", "--animate")
    if suffix in other:
        what, use = other[suffix]
        hint = f" (for {what} use {use} {path})" if hints else ""
        raise ValueError(
            f"{option} writes NetCDF, not {what}: give a file ending in {allowed}{hint}"
        )
    ending = f"ends in '{path.suffix}'" if suffix else "has no suffix"
    raise ValueError(f"{option}: '{path}' {ending}; a result file (NetCDF) ends in {allowed}")


def file_destination(option: str, path: Path) -> None:
    """Refuse a file destination that writing would destroy or that cannot be written.

    A symbolic link is followed: its target receives the file (checked as
    below), and the link stays. A directory, a FIFO, a socket or a device node is
    refused (:func:`varbeam.results.files.special_kind`; the path is only looked
    up, never opened), and so is a directory that cannot take a new file
    (:func:`writable_directory`, also the link's own directory, where a run's
    partial file goes).

    Parameters
    ----------
    option : str
        The option the message names (``--csv``).
    path : Path
        The file, as the user gave it.

    Raises
    ------
    ValueError
        ``<option>: cannot write '<path>': it is a FIFO (named pipe), not a regular
        file`` and the like, in one line.
    """
    from varbeam.results.files import special_kind, write_target

    target = write_target(path)
    kind = special_kind(path)
    if kind is not None:
        via = f" (its link's target '{target}')" if target != path else ""
        raise ValueError(f"{option}: cannot write '{path}': it is {kind}{via}, not a regular file")
    writable_directory(option, target.parent, path)
    if target.parent != path.parent:
        writable_directory(option, path.parent, path)


def directory_destination(option: str, directory: Path) -> None:
    """Refuse an output directory that is a file or cannot be written (created if missing).

    A symbolic link to a directory is that directory.

    Parameters
    ----------
    option : str
        The option the message names (``--plot``).
    directory : Path
        The directory, as the user gave it.

    Raises
    ------
    ValueError
        One line naming the option, the path and what it is.
    """
    from varbeam.results.files import special_kind, write_target

    kind = special_kind(directory)
    if kind == "a directory":
        pass
    elif kind is not None:
        raise ValueError(f"{option}: '{directory}' is {kind}, not a directory")
    elif directory.exists():
        raise ValueError(f"{option}: '{directory}' exists and is not a directory")
    writable_directory(option, write_target(directory), directory)


def check_destinations(
    output: Path | None = None,
    csv: Path | None = None,
    plot: Path | None = None,
    output_option: str = "--output",
) -> None:
    """Refuse, before a run, destinations its results could not be written to.

    Missing parent directories are created (as ``--plot`` creates its directory),
    and every directory that will receive a file is checked for writability, so
    that a long run never ends with nowhere to put its results. A symbolic link is
    followed (its target receives the file); a directory, a FIFO, a socket or a
    device is refused (:func:`file_destination`), as is an ``output`` whose suffix
    is not a result file's (:func:`result_suffix`; not for ``resume``, whose file
    exists already).

    Parameters
    ----------
    output : Path, optional
        The NetCDF file.
    csv : Path, optional
        The CSV file.
    plot : Path, optional
        The directory of the figures.
    output_option : str
        How the messages name ``output`` (``--output``; ``resume`` for its argument).

    Raises
    ------
    ValueError
        One line naming the option and the path.
    """
    if output is not None:
        file_destination(output_option, output)
        if output_option != "resume":
            result_suffix(output_option, output)
    if csv is not None:
        file_destination("--csv", csv)
    if plot is not None:
        directory_destination("--plot", plot)


def output_directory(option: str, directory: Path) -> None:
    """Refuse an output directory that is a file or cannot be written (created if missing).

    Parameters
    ----------
    option : str
        The option the message names (``--output-dir``).
    directory : Path
        The directory.

    Raises
    ------
    ValueError
        One line naming the option and the path.
    """
    directory_destination(option, directory)


def animation_destination(option: str, path: Path) -> None:
    """Refuse an animation file whose format is unknown or that cannot be written.

    Parameters
    ----------
    option : str
        The option the message names (``--animate``, ``--output``).
    path : Path
        The animation file (``.mp4``, ``.gif`` or ``.html``).

    Raises
    ------
    ValueError
        One line naming the option and the path.
    """
    from varbeam.presentation.plotting.animation import animation_format

    animation_format(path, option)
    file_destination(option, path)


# -- scenarios --------------------------------------------------------------------------


def parse_range(text: str, option: str, positive: bool) -> np.ndarray:
    """``A:B:N`` (N values from A to B, evenly spaced) or a single value ``A``.

    Parameters
    ----------
    text : str
        What the user typed.
    option : str
        The option's name, for the message.
    positive : bool
        Whether the values must be > 0 (lengths) or may be any finite number (rates).

    Raises
    ------
    ValueError
        One line naming the option and the allowed form and range.
    """
    bound = "0 < A <= B" if positive else "A <= B"
    allowed = f"{option} takes A:B:N (N values from A to B, {bound}, N >= 1 an integer) or A"
    parts = text.split(":")
    try:
        if len(parts) == 1:
            values = [float(parts[0])]
            a = b = values[0]
            count = 1
        elif len(parts) == 3:
            a, b = float(parts[0]), float(parts[1])
            count = int(parts[2])
        else:
            raise ValueError
    except ValueError:
        raise ValueError(f"{allowed}, got '{text}'") from None
    if not (math.isfinite(a) and math.isfinite(b)) or (positive and a <= 0.0) or b < a:
        raise ValueError(f"{allowed}, got '{text}'")
    if count < 1 or (count == 1 and b != a):
        raise ValueError(f"{allowed} (N = 1 only when A = B), got '{text}'")
    if count > 1 and b == a:
        count = 1
    import numpy as np  # on use: the command line's import stays light

    return np.linspace(a, b, count) if count > 1 else np.array([a])


def parse_modes(text: str) -> tuple[int, int]:
    """Read the mode counts of ``--modes``.

    Parameters
    ----------
    text : str
        ``"B"`` or ``"B,A"``.

    Returns
    -------
    tuple of int
        (bending, axial) mode counts.

    Raises
    ------
    ValueError
        Unless both are non-negative integers.
    """
    parts = [p.strip() for p in text.split(",")]
    if not 1 <= len(parts) <= 2 or not all(p.isdigit() for p in parts):
        raise ValueError(f"--modes takes B or B,A with non-negative integers, got '{text}'")
    bending = int(parts[0])
    axial = int(parts[1]) if len(parts) == 2 else 0
    return bending, axial


def load(
    name_or_file: str, modes: str | None, strict: bool = False, strain: str | None = None
) -> Scenario:
    """Load a scenario with the command-line overrides applied.

    Parameters
    ----------
    name_or_file : str
        A built-in scenario name or a TOML file.
    modes : str, optional
        ``--modes B[,A]``: Craig-Bampton with these modes (0: the full model).
    strict : bool
        ``--strict``: refuse likely unit mistakes instead of warning.
    strain : str, optional
        ``--strain``: ``"linear"`` or ``"quadratic"`` (overrides ``beam.strain``).

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ScenarioError, ValueError
        One line naming the file or the option.
    """
    from varbeam.run.simulation import with_modes
    from varbeam.scenario import ScenarioError, load_scenario, modified, unit_warnings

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
