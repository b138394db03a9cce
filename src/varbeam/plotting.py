"""Figures of the paper: neutral-axis shapes (Fig. 3) and tip X / body angle (Fig. 4).

Plotting reads results only; it never runs a simulation.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .results.result import SimulationResult

__all__ = ["plot_shapes", "plot_tip_and_rotation", "write_figures"]


def _figure(width: float, height: float, rows: int = 1, sharex: bool = False):
    """A figure and its axes without pyplot (no GUI backend, half the import time)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height))
    return fig, fig.subplots(rows, 1, sharex=sharex)


def _save(fig, path: str | Path, **margins: float) -> Path:
    # fixed margins instead of tight_layout: a third of the drawing time, same look
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.subplots_adjust(**margins)
    fig.savefig(path, dpi=110)
    return path


def plot_shapes(result: SimulationResult, path: str | Path, title: str | None = None) -> Path:
    """Figure 3: the neutral axis at the snapshot times.

    Left: inertial X-Y (m), as in the paper. Right: the elastic transverse
    displacement w (mm) along the beam, which the left panel cannot show at scale.
    """
    from matplotlib import colormaps
    from matplotlib.figure import Figure

    ds = result.dataset
    fig = Figure(figsize=(10.5, 5.0))
    ax, axw = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.0, 1.1]})
    times = ds["snapshot_time"].values
    cmap = colormaps["viridis"]
    xi = ds["station"].values
    for k, t in enumerate(times):
        color = cmap(k / max(len(times) - 1, 1))
        length = ds["snapshot_length"].values[k]
        label = f"t = {t:g} s (L = {length:.3g} m)"
        ax.plot(ds["shape_x"].values[k], ds["shape_y"].values[k], color=color, lw=2, label=label)
        axw.plot(xi * length, 1e3 * ds["shape_w"].values[k], color=color, lw=1.8, label=label)
        # the support at the root (a trolley moves it)
        ax.plot(ds["shape_x"].values[k, :1], ds["shape_y"].values[k, :1], "ko", ms=5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("X (m)")
    ax.set_ylabel("Y (m)")
    axw.set_xlabel("material coordinate X along the beam (m)")
    axw.set_ylabel("elastic deflection w (mm)")
    for a in (ax, axw):
        a.grid(True, alpha=0.3)
    name = f"{ds.attrs.get('scenario_name', '')} ({ds.attrs.get('model', '')})"
    fig.suptitle(title or f"Neutral axis: {name}")
    if len(times):
        axw.legend(fontsize=8, loc="best")
    return _save(fig, path, left=0.08, right=0.98, bottom=0.11, top=0.9, wspace=0.28)


def plot_tip_and_rotation(
    results: Sequence[tuple[str, SimulationResult]], path: str | Path, title: str | None = None
) -> Path:
    """Figure 4: tip X (m) and body rotation theta (rad) against time, one line per result.

    With several results a third panel shows each one's tip X minus the first's (mm),
    which the overlay cannot resolve.
    """
    rows = 3 if len(results) > 1 else 2
    fig, axes = _figure(7, 3.0 * rows, rows=rows, sharex=True)
    ax1, ax2 = axes[0], axes[1]
    styles = ["-", "--", "-.", ":"]
    ref = results[0][1].dataset
    for k, (label, res) in enumerate(results):
        ds = res.dataset
        ls = styles[k % len(styles)]
        ax1.plot(ds["time"].values, ds["tip_x"].values, ls, lw=1.6, label=label)
        ax2.plot(ds["time"].values, ds["theta"].values, ls, lw=1.6, label=label)
        if rows == 3 and k > 0 and ds.sizes["time"] and ref.sizes["time"]:
            # over the interval both runs cover (one may have stopped early)
            t = ds["time"].values
            t = t[t <= ref["time"].values[-1] * (1.0 + 1e-12)]
            ref_x = np.interp(t, ref["time"].values, ref["tip_x"].values)
            diff = 1e3 * (ds["tip_x"].values[: t.size] - ref_x)
            axes[2].plot(t, diff, ls, lw=1.2, color=f"C{k}", label=label)
    ax1.set_ylabel("tip X (m)")
    ax2.set_ylabel("theta (rad)")
    if rows == 3:
        axes[2].set_ylabel(f"tip X - {results[0][0]} (mm)")
    axes[-1].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    if title:
        ax1.set_title(title)
    return _save(fig, path, left=0.12, right=0.97, bottom=0.07, top=0.95, hspace=0.1)


def write_figures(
    result: SimulationResult, directory: str | Path, stem: str | None = None
) -> list[Path]:
    """Write Figure 3 (``<stem>_shapes.png``) and Figure 4 (``<stem>_tip_x_theta.png``)."""
    directory = Path(directory)
    stem = stem or result.dataset.attrs.get("scenario_name") or "run"
    label = str(result.dataset.attrs.get("model", "full"))
    return [
        plot_shapes(result, directory / f"{stem}_shapes.png"),
        plot_tip_and_rotation(
            [(label, result)],
            directory / f"{stem}_tip_x_theta.png",
            title=f"{stem}: tip X and body rotation",
        ),
    ]
