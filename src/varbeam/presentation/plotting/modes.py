"""Figures of a modal survey (``varbeam modes --plot``): frequencies against length, the
Campbell diagram, the mode shapes.

Each function draws a :class:`varbeam.studies.modal_analysis.ModalSurvey` that the study has
computed (matplotlib's object API, no pyplot); nothing here linearises or runs anything.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from varbeam.results.files import atomic_write

if TYPE_CHECKING:
    from varbeam.studies.modal_analysis import ModalSurvey

__all__ = ["plot_campbell", "plot_frequencies", "plot_mode_shapes", "write_modal_figures"]

_STYLES = ("-", "--", ":", "-.")


def _figure(width: float, height: float, cols: int = 1):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height))
    return fig, fig.subplots(1, cols)


def _save(fig, path: Path) -> Path:
    return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))


def _mode_colors(survey: ModalSurvey) -> dict[tuple[str, str, int], object]:
    """A colour per (model, kind, rank) at the first grid point: the same for a reduced
    mode and the full mode it approximates (same kind and rank), whatever their positions
    in the spectrum, and along the branch a mode is tracked on."""
    from matplotlib import colormaps

    cmap = colormaps["tab10"]
    keys: dict[tuple[str, int], object] = {}
    out = {}
    for label in survey.labels:
        kinds = survey.models[label][0].kinds
        for m, kind in enumerate(kinds):
            key = (kind, kinds[:m].count(kind))
            keys.setdefault(key, cmap(len(keys) % 10))
            out[(label, *key)] = keys[key]
    return out


def _color(colors, label: str, kinds: tuple[str, ...], m: int):
    return colors[(label, kinds[m], kinds[:m].count(kinds[m]))]


def _step_lines(ax, survey: ModalSurvey) -> None:
    """The step's resolution limit: omega = 2 pi / (4 h) (elastic modes above it are damped)."""
    if survey.step is None:
        return
    limit = survey.resolved_limit
    ax.axhline(limit, color="0.4", lw=1.0, ls=(0, (4, 3)))
    ax.annotate(
        f"{survey.elastic_steps} steps a period (h = {survey.step:g} s)",
        (0.01, limit),
        xycoords=("axes fraction", "data"),
        xytext=(0, 3),
        textcoords="offset points",
        fontsize=8,
        color="0.3",
    )


def _branch_label(label: str, number: int, kind: str) -> str:
    return f"{label}: mode {number} ({kind})"


def plot_frequencies(survey: ModalSurvey, path: str | Path, rate_index: int = 0) -> Path:
    """Frequencies (rad/s) against length (m), log-log, full and reduced, one hub rate.

    Each line is one mode followed by its shape (:meth:`ModalSurvey.branches`, MAC), not
    the n-th frequency at each length: where an axial and a bending mode cross, each
    keeps its line. A line is labelled by its number and kind at the first length.
    Bending frequencies fall as L^-2, axial ones as L^-1; the dashed line is the step's
    resolution limit (elastic modes above it are damped numerically).
    """
    from matplotlib.ticker import ScalarFormatter

    fig, ax = _figure(7.0, 4.6)
    colors = _mode_colors(survey)
    for s, label in enumerate(survey.labels):
        tracked = survey.branches(label, rate_index=rate_index)
        kinds = survey.at(label, 0, rate_index).kinds
        for b in tracked.shown:
            positive = tracked.omega[:, b] > 0.0
            ax.plot(
                survey.lengths[positive],
                tracked.omega[positive, b],
                _STYLES[s % len(_STYLES)],
                marker="o" if survey.lengths.size < 8 else None,
                ms=3,
                color=_color(colors, label, kinds, b),
                label=_branch_label(label, b + 1, tracked.kind(b)),
            )
    _step_lines(ax, survey)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(ScalarFormatter())
    ax.set_xlabel("length L (m)")
    ax.set_ylabel("natural frequency ω (rad/s)")
    rate = survey.hub_rates[rate_index]
    ax.set_title(
        f"{survey.name}: frequencies against length, modes followed by their shapes"
        + (f" (hub at {rate:g} rad/s)" if rate != 0.0 else ""),
        fontsize=10,
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.subplots_adjust(left=0.11, right=0.97, bottom=0.11, top=0.92)
    return _save(fig, Path(path))


def plot_campbell(survey: ModalSurvey, path: str | Path, length_index: int = 0) -> Path:
    """Campbell diagram: frequencies (rad/s) against hub rate (rad/s) at one length.

    Each line is one mode followed by its shape across the rates (MAC), labelled by its
    number and kind at the first rate. The lines omega = Omega and omega = 2 Omega are
    the once- and twice-per-revolution excitations; the first bending frequency of the
    quadratic strain rises (Southwell), the linear strain's falls.
    """
    fig, ax = _figure(7.0, 4.6)
    colors = _mode_colors(survey)
    rates = survey.hub_rates
    top = 0.0
    for s, label in enumerate(survey.labels):
        tracked = survey.branches(label, rate_index=None, length_index=length_index)
        kinds = survey.at(label, length_index, 0).kinds
        if s == 0:  # the scale of the first (full) model: a reduced model's far modes clip
            top = float(np.max(tracked.omega[:, tracked.shown], initial=0.0))
        for b in tracked.shown:
            ax.plot(
                rates,
                tracked.omega[:, b],
                _STYLES[s % len(_STYLES)],
                marker="o" if rates.size < 8 else None,
                ms=3,
                color=_color(colors, label, kinds, b),
                label=_branch_label(label, b + 1, tracked.kind(b)),
            )
    for order in (1, 2):
        ax.plot(rates, order * np.abs(rates), color="0.5", lw=0.8, ls=":")
        ax.annotate(
            f"{order}Ω",
            (rates[-1], order * abs(rates[-1])),
            fontsize=8,
            color="0.4",
            xytext=(2, 0),
            textcoords="offset points",
        )
    ax.set_ylim(0.0, 1.1 * top if top > 0.0 else 1.0)
    ax.set_xlabel("hub rate Ω (rad/s)")
    ax.set_ylabel("natural frequency ω (rad/s)")
    ax.set_title(f"{survey.name}: Campbell diagram at L = {survey.lengths[length_index]:.4g} m")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.subplots_adjust(left=0.11, right=0.95, bottom=0.11, top=0.92)
    return _save(fig, Path(path))


def plot_mode_shapes(
    survey: ModalSurvey, path: str | Path, length_index: int = 0, rate_index: int = 0
) -> Path:
    """The first mode shapes at one length and hub rate, full (solid) and reduced (dashed).

    Each panel is one mode of the first (full) model: the transverse displacement w (the
    axial u for an axial mode) in the frame against X (m), scaled to a unit peak, the
    rigid rotation of a pendulum mode included; over it the other models' mode of the same
    kind and rank (the second bending mode, ...), if they have one.
    """
    from matplotlib import colormaps

    first = survey.at(survey.labels[0], length_index, rate_index)
    count = min(survey.count, first.omega.size)
    fig, axes = _figure(2.6 * count + 0.6, 3.2, cols=count)
    axes = np.atleast_1d(axes)
    cmap = colormaps["tab10"]
    for s, label in enumerate(survey.labels):
        modes = survey.at(label, length_index, rate_index)
        X = modes.xi * modes.length
        for m in range(count):
            kind = first.kinds[m]
            rank = first.kinds[:m].count(kind)
            same = [j for j, k in enumerate(modes.kinds) if k == kind]
            if rank >= len(same):
                continue
            j = same[rank]
            axes[m].plot(
                X,
                modes.shapes[j, :, 0 if kind == "axial" else 1],
                _STYLES[s % len(_STYLES)],
                color=cmap(s),
                label=f"{label}: {modes.omega[j]:.4g} rad/s",
            )
    for m, ax in enumerate(axes):
        kind = first.kinds[m]
        ax.set_title(f"mode {m + 1} ({kind})", fontsize=9)
        ax.set_xlabel("X (m)")
        ax.axhline(0.0, color="0.7", lw=0.6)
        ax.legend(fontsize=7, loc="lower left")
        ax.set_ylim(-1.15, 1.15)
    axes[0].set_ylabel("w or u, scaled to a unit peak")
    rate = survey.hub_rates[rate_index]
    fig.suptitle(
        f"{survey.name}: mode shapes at L = {first.length:.4g} m"
        + (f", Ω = {rate:g} rad/s" if rate != 0.0 else ""),
        fontsize=10,
    )
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.16, top=0.82, wspace=0.3)
    return _save(fig, Path(path))


def write_modal_figures(survey: ModalSurvey, directory: str | Path) -> list[Path]:
    """Every figure of a survey into ``directory``; returns the paths written.

    ``NAME_modes_vs_length.png`` (with more than one length), ``NAME_campbell.png``
    (with more than one hub rate, at the first and the last length), and
    ``NAME_mode_shapes.png`` (at the first length and rate) and, with more than one length,
    ``NAME_mode_shapes_L<last>.png`` at the last one.
    """
    directory = Path(directory)
    name = survey.name
    written = []
    if survey.lengths.size > 1:
        written.append(plot_frequencies(survey, directory / f"{name}_modes_vs_length.png"))
    if survey.hub_rates.size > 1:
        written.append(plot_campbell(survey, directory / f"{name}_campbell.png"))
        if survey.lengths.size > 1:
            last = survey.lengths.size - 1
            path = directory / f"{name}_campbell_L{survey.lengths[-1]:g}.png"
            written.append(plot_campbell(survey, path, last))
    written.append(plot_mode_shapes(survey, directory / f"{name}_mode_shapes.png"))
    if survey.lengths.size > 1:
        last = survey.lengths.size - 1
        written.append(
            plot_mode_shapes(
                survey, directory / f"{name}_mode_shapes_L{survey.lengths[-1]:g}.png", last
            )
        )
    return written
