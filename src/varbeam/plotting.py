"""Figures of the paper: neutral-axis shapes (Fig. 3) and tip X / body angle (Fig. 4).

Plotting reads results only; it never runs a simulation.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from .results.result import SimulationResult

__all__ = ["plot_shapes", "plot_tip_and_rotation", "write_figures"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_shapes(result: SimulationResult, path: str | Path, title: str | None = None) -> Path:
    """Figure 3: shape of the neutral axis at the snapshot times (inertial X-Y, m)."""
    plt = _pyplot()
    ds = result.dataset
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    times = ds["snapshot_time"].values
    cmap = plt.get_cmap("viridis")
    for k, t in enumerate(times):
        color = cmap(k / max(len(times) - 1, 1))
        ax.plot(
            ds["shape_x"].values[k],
            ds["shape_y"].values[k],
            color=color,
            lw=2,
            label=f"t = {t:g} s (L = {ds['snapshot_length'].values[k]:.3g} m)",
        )
    ax.plot([0.0], [0.0], "ko", ms=5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("X (m)")
    ax.set_ylabel("Y (m)")
    ax.grid(True, alpha=0.3)
    ax.set_title(
        title or f"Neutral axis: {ds.attrs.get('scenario_name', '')} ({ds.attrs.get('model', '')})"
    )
    if len(times):
        ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def plot_tip_and_rotation(
    results: Sequence[tuple[str, SimulationResult]], path: str | Path, title: str | None = None
) -> Path:
    """Figure 4: tip X (m) and body rotation theta (rad) against time, one line per result."""
    plt = _pyplot()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    styles = ["-", "--", "-.", ":"]
    for k, (label, res) in enumerate(results):
        ds = res.dataset
        ls = styles[k % len(styles)]
        ax1.plot(ds["time"].values, ds["tip_x"].values, ls, lw=1.6, label=label)
        ax2.plot(ds["time"].values, ds["theta"].values, ls, lw=1.6, label=label)
    ax1.set_ylabel("tip X (m)")
    ax2.set_ylabel("theta (rad)")
    ax2.set_xlabel("time (s)")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    if title:
        ax1.set_title(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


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
