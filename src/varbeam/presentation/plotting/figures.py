"""Static figures from results: the paper's Figures 3 and 4, and every figure of ``varbeam plot``.

Plotting reads results only; it never runs a simulation. Every function takes
results already in memory (:class:`~varbeam.results.result.SimulationResult`, e.g.
from :func:`varbeam.run.stored.open_result`) and writes PNG files. The ``rigid``
figure compares a run with its rigid counterpart, which is data too: the caller runs
it (:func:`varbeam.run.simulation.rigid_counterpart` of the run's scenario, simulated
with the series :data:`varbeam.run.simulation.RIGID_SERIES`, as ``varbeam run --plot``
and ``varbeam plot`` do) and passes it in (``rigid=``); without it the figure is left
out.

:data:`FIGURES` lists the figures of ``varbeam plot`` in their default order: first
the large motion (tip path, tip X/Y, theta and L, the snapshot shapes), then the
elastic deflection that a rigid model lacks, the loads, the energies and the power
balance, and the frequencies.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from varbeam.results.files import atomic_write
from varbeam.results.result import SimulationResult

__all__ = [
    "FIGURES",
    "Run",
    "figure_names",
    "is_hub_run",
    "plot_deflection",
    "plot_energy",
    "plot_frequencies",
    "plot_hub",
    "plot_loads",
    "plot_rigid_difference",
    "plot_shapes",
    "plot_theta",
    "plot_tip",
    "plot_tip_and_rotation",
    "plot_tip_path",
    "run_labels",
    "write_figures",
    "write_plots",
]

_STYLES = ("-", "--", "-.", ":")


def _figure(width: float, height: float, rows: int = 1, sharex: bool = False):
    """A figure and its axes without pyplot (no GUI backend, half the import time)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height))
    return fig, fig.subplots(rows, 1, sharex=sharex, squeeze=False)[:, 0]


def _save(fig, path: str | Path, **margins: float) -> Path:
    # fixed margins instead of tight_layout: a third of the drawing time, same look
    fig.subplots_adjust(**margins)
    return atomic_write(Path(path), lambda tmp: fig.savefig(tmp, dpi=110, format="png"))


@dataclass
class Run:
    """A result with the label it has in legends.

    Attributes
    ----------
    label : str
        Legend text (scenario name, model; where the run stopped if it stopped early).
    result : SimulationResult
        The result.
    rigid : SimulationResult, optional
        Its rigid counterpart (the rigid variable-length pendulum of the same
        scenario, up to the time the result reached), computed by the caller for the
        ``rigid`` figure; None: not given.
    """

    label: str
    result: SimulationResult
    rigid: SimulationResult | None = None

    @property
    def ds(self):
        """The result's Dataset."""
        return self.result.dataset

    @property
    def time(self) -> np.ndarray:
        """Sample times (s)."""
        return self.ds["time"].values


def run_labels(
    results: Sequence[SimulationResult],
    rigid: Sequence[SimulationResult | None] | None = None,
) -> list[Run]:
    """Label each result by its scenario's name for the legends.

    The model (``full``, ``cms-1-0``) is added when two results share a name, the
    file's name when that is not enough either, and ``stopped at t = ... s`` to a run
    that did not reach its end time.

    Parameters
    ----------
    results : sequence of SimulationResult
        The results.
    rigid : sequence of SimulationResult or None, optional
        Each result's rigid counterpart (None where there is none), in the same order
        (:attr:`Run.rigid`).

    Raises
    ------
    ValueError
        If ``rigid`` does not have one entry per result.
    """
    from pathlib import PurePath

    if rigid is None:
        rigid = [None] * len(results)
    elif len(rigid) != len(results):
        raise ValueError(
            f"rigid: one rigid counterpart (or None) per result: {len(rigid)} for "
            f"{len(results)} results"
        )

    def name(res: SimulationResult) -> str:
        attrs = res.dataset.attrs
        return str(attrs.get("scenario_name") or "run")

    labels = [name(r) for r in results]
    if len(set(labels)) < len(labels):
        labels = [
            f"{n} ({r.dataset.attrs.get('model', 'full')})"
            for n, r in zip(labels, results, strict=True)
        ]
    if len(set(labels)) < len(labels):
        labels = [
            f"{n} [{PurePath(str(r.dataset.attrs.get('source_file', k))).name}]"
            for k, (n, r) in enumerate(zip(labels, results, strict=True))
        ]
    runs = []
    for label, res, rig in zip(labels, results, rigid, strict=True):
        if not res.complete and res.dataset.sizes.get("time", 0):
            label = f"{label}, stopped at t = {float(res.dataset['time'].values[-1]):.4g} s"
        runs.append(Run(label, res, rig))
    return runs


def _title(runs: Sequence[Run], what: str) -> str:
    """``label: what`` for one run, ``what: N runs`` for several."""
    return f"{runs[0].label}: {what}" if len(runs) == 1 else f"{what}: {len(runs)} runs"


def _finish_axes(axes, legend: bool = True) -> None:
    for ax in axes:
        ax.grid(True, alpha=0.3)
        if legend and ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8, loc="best")


def _time_panels(
    runs: Sequence[Run],
    path: str | Path,
    title: str,
    panels: Sequence[tuple[str, Sequence[tuple[str, str, float]]]],
) -> Path:
    """One panel per (y label, [(variable, legend text, factor), ...]) against time.

    One colour per run, one line style per variable of a panel; variables a run
    lacks are left out for that run.
    """
    rows = len(panels)
    fig, axes = _figure(7.5, 2.4 * rows + 0.8, rows=rows, sharex=True)
    for ax, (ylabel, variables) in zip(axes, panels, strict=True):
        for k, run in enumerate(runs):
            for m, (name, text, factor) in enumerate(variables):
                if name not in run.ds:
                    continue
                if len(runs) == 1:
                    label = text if len(variables) > 1 else None
                else:
                    label = f"{run.label}: {text}" if len(variables) > 1 else run.label
                ax.plot(
                    run.time,
                    factor * run.ds[name].values,
                    _STYLES[m % len(_STYLES)],
                    color=f"C{k}" if len(runs) > 1 else f"C{m}",
                    lw=1.4,
                    label=label,
                )
        ax.set_ylabel(ylabel)
    axes[-1].set_xlabel("time (s)")
    _finish_axes(axes)
    fig.suptitle(title)
    top = 1.0 - 0.55 / (2.4 * rows + 0.8)
    return _save(
        fig, path, left=0.13, right=0.97, bottom=0.5 / (2.4 * rows + 0.8), top=top, hspace=0.12
    )


# -- the paper's figures ---------------------------------------------------------------


def _draw_shapes(ax, axw, runs: Sequence[Run]) -> None:
    """Neutral axis (inertial X-Y, m) and elastic deflection w (mm) at each snapshot."""
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    for r, run in enumerate(runs):
        ds = run.ds
        times = ds["snapshot_time"].values
        xi = ds["station"].values
        ls = _STYLES[r % len(_STYLES)]
        for k, t in enumerate(times):
            color = cmap(k / max(len(times) - 1, 1))
            length = ds["snapshot_length"].values[k]
            label = f"t = {t:g} s (L = {length:.3g} m)"
            if len(runs) > 1:
                label = f"{run.label}, {label}"
            x, y = ds["shape_x"].values[k], ds["shape_y"].values[k]
            ax.plot(x, y, ls, color=color, lw=2, label=label)
            axw.plot(
                xi * length, 1e3 * ds["shape_w"].values[k], ls, color=color, lw=1.8, label=label
            )
            # the support at the root (a trolley moves it)
            ax.plot(x[:1], y[:1], "ko", ms=5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("X (m)")
    ax.set_ylabel("Y (m)")
    axw.set_xlabel("material coordinate X along the beam (m)")
    axw.set_ylabel("elastic deflection w (mm)")
    for a in (ax, axw):
        a.grid(True, alpha=0.3)
    if any(run.ds.sizes.get("snapshot_time", 0) for run in runs):
        axw.legend(fontsize=8 if len(runs) == 1 else 6, loc="best")


def plot_shapes(result: SimulationResult, path: str | Path, title: str | None = None) -> Path:
    """Figure 3: the neutral axis at the snapshot times.

    Left: inertial X-Y (m), as in the paper. Right: the elastic transverse
    displacement w (mm) along the beam, which the left panel cannot show at scale.
    """
    from matplotlib.figure import Figure

    ds = result.dataset
    fig = Figure(figsize=(10.5, 5.0))
    ax, axw = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.0, 1.1]})
    _draw_shapes(ax, axw, [Run("", result)])
    name = f"{ds.attrs.get('scenario_name', '')} ({ds.attrs.get('model', '')})"
    fig.suptitle(title or f"Neutral axis: {name}")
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
    ref = results[0][1].dataset
    for k, (label, res) in enumerate(results):
        ds = res.dataset
        ls = _STYLES[k % len(_STYLES)]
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


def comparison_figure(
    results: Sequence[tuple[str, SimulationResult]], directory: str | Path, name: str
) -> Path:
    """``<name>_compare.png``: Fig. 4 overlay of the full model against reduced ones,
    each label saying where its run stopped (``varbeam compare``)."""
    from varbeam.studies.comparison import stopped_label

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    # looked up at call time, so that the figure function can be wrapped (tests)
    from varbeam.presentation import plotting

    return plotting.plot_tip_and_rotation(
        [(stopped_label(label, res), res) for label, res in results],
        directory / f"{name}_compare.png",
        title=f"{name}: full against reduced",
    )


def is_hub_run(result: SimulationResult) -> bool:
    """Whether a result's frame angle was prescribed (a driven hub, or a trolley with
    ``[support.angle]``): its theta is an input, not a motion to compare."""
    return "hub_torque" in result.dataset


def plot_hub(runs: Sequence[Run], path: str | Path) -> Path:
    """A driven hub: the elastic tip deflection w in the hub frame (mm), the hub's torque
    on the beam (N m) and the power of the drive, torque x rate (W), against time.

    The hub prescribes theta, so its ramp says nothing the scenario did not; what the run
    computes is how the beam lags and what the drive must give. With a trolley the power
    of all the support's reactions (the trolley's force too) is drawn dashed.
    """
    fig, axes = _figure(7.5, 8.0, rows=3, sharex=True)
    several = len(runs) > 1
    for k, run in enumerate(runs):
        ds, t = run.ds, run.time
        color = f"C{k}"
        prefix = f"{run.label}: " if several else ""
        axes[0].plot(t, 1e3 * ds["tip_w"].values, "-", color=color, lw=1.4, label=run.label)
        axes[1].plot(t, ds["hub_torque"].values, "-", color=color, lw=1.4, label=run.label)
        drive = ds["hub_torque"].values * ds["theta_rate"].values
        axes[2].plot(t, drive, "-", color=color, lw=1.4, label=f"{prefix}hub: torque x rate")
        if "trolley_x" in ds and "power_support" in ds:
            axes[2].plot(
                t,
                ds["power_support"].values,
                "--",
                color=color,
                lw=1.1,
                label=f"{prefix}all support reactions",
            )
    axes[0].set_ylabel("tip deflection w,\nhub frame (mm)")
    axes[1].set_ylabel("hub torque (N m)")
    axes[2].set_ylabel("drive power (W)")
    axes[2].set_xlabel("time (s)")
    _finish_axes(axes[:2], legend=several)
    _finish_axes(axes[2:])
    fig.suptitle(_title(runs, "driven hub: tip deflection, torque and power"))
    return _save(fig, path, left=0.14, right=0.97, bottom=0.07, top=0.93, hspace=0.12)


def write_figures(
    result: SimulationResult,
    directory: str | Path,
    stem: str | None = None,
    rigid: SimulationResult | None = None,
) -> list[Path]:
    """The figures of ``run --plot``, the large motion first, then what the beam's
    flexibility adds to it.

    Parameters
    ----------
    result : SimulationResult
        The run (complete or not).
    directory : str or Path
        Where to write the PNG files.
    stem : str, optional
        File name prefix (default: the scenario's name).
    rigid : SimulationResult, optional
        The run's rigid counterpart, computed by the caller (``run --plot`` runs it
        with :func:`varbeam.presentation.cli.output.rigid_counterpart_of`); without it there is no
        ``<stem>_rigid.png``.

    Returns
    -------
    list of Path
        A free frame angle (a pendulum): Figure 4 (``<stem>_tip_x_theta.png``: tip X
        and theta), the difference from the rigid variable-length pendulum
        (``<stem>_rigid.png``, with ``rigid``) and Figure 3 (``<stem>_shapes.png``: the
        neutral axis and its elastic deflection). A driven hub (:func:`is_hub_run`),
        whose theta is prescribed: ``<stem>_hub.png`` (:func:`plot_hub`: tip w, hub
        torque, drive power) and ``<stem>_shapes.png``; ``rigid`` is not used.
    """
    directory = Path(directory)
    stem = stem or result.dataset.attrs.get("scenario_name") or "run"
    label = str(result.dataset.attrs.get("model", "full"))
    if is_hub_run(result):
        run = Run(f"{stem} ({label})", result)
        return [
            plot_hub([run], directory / f"{stem}_hub.png"),
            plot_shapes(result, directory / f"{stem}_shapes.png"),
        ]
    paths = [
        plot_tip_and_rotation(
            [(label, result)],
            directory / f"{stem}_tip_x_theta.png",
            title=f"{stem}: tip X and body rotation",
        )
    ]
    if rigid is not None and result.dataset.sizes.get("time", 0) and "tip_x" in result.dataset:
        runs = run_labels([result], [rigid])
        paths.append(plot_rigid_difference(runs, directory / f"{stem}_rigid.png"))
    paths.append(plot_shapes(result, directory / f"{stem}_shapes.png"))
    return paths


# -- the figures of ``varbeam plot`` ------------------------------------------------------


def plot_tip_path(runs: Sequence[Run], path: str | Path) -> Path:
    """The tip's path in the inertial plane (m), with the support (and a trolley's path)."""
    fig, (ax,) = _figure(7.0, 6.0)
    for k, run in enumerate(runs):
        ds = run.ds
        color = f"C{k}"
        x, y = ds["tip_x"].values, ds["tip_y"].values
        ax.plot(x, y, "-", color=color, lw=1.3, label=f"{run.label}: tip")
        ax.plot(x[:1], y[:1], "o", color=color, ms=6, mfc="white")
        ax.plot(x[-1:], y[-1:], "s", color=color, ms=5)
        if "tip_body_x" in ds:
            ax.plot(
                ds["tip_body_x"].values,
                ds["tip_body_y"].values,
                ":",
                color=color,
                lw=1.0,
                label=f"{run.label}: tip body's centre",
            )
        if "trolley_x" in ds:
            ax.plot(
                ds["trolley_x"].values,
                ds["trolley_y"].values,
                "-",
                color="0.4",
                lw=3,
                alpha=0.6,
                label=f"{run.label}: trolley pin",
            )
        elif "hub_torque" in ds:  # a driven hub at the origin
            ax.plot([0.0], [0.0], "o", color="0.3", mfc="0.8", ms=12)
        else:  # the pin at the origin
            ax.plot([0.0], [0.0], "k^", ms=9)
    ax.plot([], [], "ko", mfc="white", ms=6, label="start (o), end (square)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("X (m)")
    ax.set_ylabel("Y (m)")
    _finish_axes([ax])
    ax.set_title(_title(runs, "tip path in the plane"))
    return _save(fig, path, left=0.12, right=0.97, bottom=0.09, top=0.93)


def plot_tip(runs: Sequence[Run], path: str | Path) -> Path:
    """Tip X and tip Y (m, inertial) against time."""
    return _time_panels(
        runs,
        path,
        _title(runs, "tip position"),
        [("tip X (m)", [("tip_x", "tip X", 1.0)]), ("tip Y (m)", [("tip_y", "tip Y", 1.0)])],
    )


def plot_theta(runs: Sequence[Run], path: str | Path) -> Path:
    """Body angle theta (rad), its rate (rad/s) and the length L (m) against time."""
    return _time_panels(
        runs,
        path,
        _title(runs, "body angle and length"),
        [
            ("theta (rad)", [("theta", "theta", 1.0)]),
            ("theta rate (rad/s)", [("theta_rate", "theta rate", 1.0)]),
            ("length L (m)", [("length", "L", 1.0)]),
        ],
    )


def plot_rigid_difference(runs: Sequence[Run], path: str | Path) -> Path:
    """The elastic beam against the rigid variable-length pendulum of the same scenario:
    tip X with the rigid one dashed (m), the distance between the two tips (mm) and the
    difference in theta (mrad) against time: what the beam's flexibility changes.

    The rigid runs are each run's :attr:`Run.rigid`, given by the caller; a run
    without one is left out."""
    fig, axes = _figure(7.5, 8.0, rows=3, sharex=True)
    for k, run in enumerate(runs):
        rig = run.rigid
        if rig is None:
            continue
        color = f"C{k}"
        n = min(run.time.size, rig.dataset.sizes["time"])
        t = run.time[:n]
        ds, rs = run.ds, rig.dataset
        prefix = f"{run.label}: " if len(runs) > 1 else ""
        axes[0].plot(t, ds["tip_x"].values[:n], "-", color=color, lw=1.4, label=f"{prefix}beam")
        axes[0].plot(t, rs["tip_x"].values[:n], "--", color=color, lw=1.1, label=f"{prefix}rigid")
        gap = np.hypot(
            ds["tip_x"].values[:n] - rs["tip_x"].values[:n],
            ds["tip_y"].values[:n] - rs["tip_y"].values[:n],
        )
        axes[1].plot(t, 1e3 * gap, "-", color=color, lw=1.3, label=run.label)
        axes[2].plot(
            t, 1e3 * (ds["theta"].values[:n] - rs["theta"].values[:n]), "-", color=color, lw=1.3
        )
    axes[0].set_ylabel("tip X (m)")
    axes[1].set_ylabel("tip distance from\nthe rigid tip (mm)")
    axes[2].set_ylabel("theta - theta rigid (mrad)")
    axes[2].set_xlabel("time (s)")
    _finish_axes(axes[:1])
    _finish_axes(axes[1:], legend=len(runs) > 1)
    fig.suptitle(_title(runs, "elastic beam against the rigid variable-length pendulum"))
    return _save(fig, path, left=0.14, right=0.97, bottom=0.07, top=0.93, hspace=0.12)


def plot_deflection(runs: Sequence[Run], path: str | Path) -> Path:
    """Elastic displacement of the tip in the body frame (mm): transverse w and axial u."""
    return _time_panels(
        runs,
        path,
        _title(runs, "elastic tip deflection (body frame)"),
        [
            ("transverse tip w (mm)", [("tip_w", "w", 1e3)]),
            ("axial tip u (mm)", [("tip_u", "u", 1e3)]),
        ],
    )


def plot_loads(runs: Sequence[Run], path: str | Path) -> Path:
    """Support force on the beam (N, inertial X and Y), root moment (N m), hub torque."""
    panels = [
        ("pin force X (N)", [("pin_force_x", "force X", 1.0)]),
        ("pin force Y (N)", [("pin_force_y", "force Y", 1.0)]),
        ("root moment (N m)", [("root_moment", "EI w_XX(0)", 1.0)]),
    ]
    if any("hub_torque" in run.ds for run in runs):
        panels.append(("hub torque (N m)", [("hub_torque", "hub torque", 1.0)]))
    return _time_panels(runs, path, _title(runs, "support force and root moment"), panels)


def _power_in(ds) -> np.ndarray:
    """Power of everything that feeds or takes energy (W): feed, support, tip load."""
    total = ds["power_feed"].values + ds["power_support"].values
    if "power_load" in ds:
        total = total + ds["power_load"].values
    return total


def plot_energy(runs: Sequence[Run], path: str | Path) -> Path:
    """Energies (J) and the power balance (W): dE/dt against the power that enters.

    Panels: kinetic, gravitational and total energy; strain energy; dE/dt (central
    differences of the total over the samples) with power_feed + power_support
    (+ power_load); their difference, which is the damping's dissipation plus the
    difference error (small for an undamped beam).
    """
    fig, axes = _figure(7.5, 10.0, rows=4, sharex=True)
    several = len(runs) > 1
    for k, run in enumerate(runs):
        ds, t = run.ds, run.time
        kin = ds["energy_kinetic"].values
        grav = ds["energy_gravity"].values
        strain = ds["energy_strain"].values
        total = kin + grav + strain
        prefix = f"{run.label}: " if several else ""

        def line(ax, values, style, text, m, _k=k, _t=t, _prefix=prefix):
            ax.plot(
                _t,
                values,
                style,
                lw=1.3,
                color=f"C{_k}" if several else f"C{m}",
                label=_prefix + text,
            )

        line(axes[0], kin, "-", "kinetic", 0)
        line(axes[0], grav, "--", "gravitational", 1)
        line(axes[0], total, ":", "total", 2)
        line(axes[1], strain, "-", "strain", 0)
        power = _power_in(ds)
        if t.size > 2:
            rate = np.gradient(total, t)
            line(axes[2], rate, "-", "dE/dt (differences)", 0)
            line(axes[3], rate - power, "-", "dE/dt - power in", 0)
        line(axes[2], power, "--", "power in: feed + support + load", 1)
    axes[0].set_ylabel("energy (J)")
    axes[1].set_ylabel("strain energy (J)")
    axes[2].set_ylabel("power (W)")
    axes[3].set_ylabel("balance residual (W)")
    axes[-1].set_xlabel("time (s)")
    _finish_axes(axes)
    fig.suptitle(_title(runs, "energies and power balance"))
    return _save(fig, path, left=0.13, right=0.97, bottom=0.05, top=0.95, hspace=0.12)


def plot_frequencies(runs: Sequence[Run], path: str | Path) -> Path:
    """The system's own lowest elastic frequencies (Hz) against time (solid); for a
    reduced model also each retained fixed-interface mode's frequency (dashed)."""
    fig, (ax,) = _figure(7.5, 5.0)
    for k, run in enumerate(runs):
        ds, t = run.ds, run.time
        for name, style, what in (
            ("system_frequency", "-", "system mode"),
            ("fixed_interface_frequency", "--", "fixed-interface mode"),
        ):
            if name not in ds:
                continue
            values = ds[name].values / (2.0 * np.pi)
            for m in range(values.shape[1]):
                label = f"{what} {m + 1}"
                if len(runs) > 1:
                    label = f"{run.label}: {label}"
                color = f"C{k}" if len(runs) > 1 else f"C{m}"
                ax.plot(t, values[:, m], style, color=color, lw=1.3, label=label)
    ax.set_yscale("log")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("frequency (Hz)")
    _finish_axes([ax])
    ax.set_title(_title(runs, "elastic frequencies at the current length"))
    return _save(fig, path, left=0.12, right=0.97, bottom=0.1, top=0.93)


def _plot_shapes_runs(runs: Sequence[Run], path: str | Path) -> Path:
    if len(runs) == 1:
        title = _title(runs, "neutral axis at the snapshots")
        return plot_shapes(runs[0].result, path, title=title)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11.5, 5.5))
    ax, axw = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.0, 1.1]})
    _draw_shapes(ax, axw, runs)
    fig.suptitle(_title(runs, "neutral axis at the snapshots"))
    return _save(fig, path, left=0.07, right=0.98, bottom=0.1, top=0.9, wspace=0.25)


def _needs(*names: str) -> Callable[[Run], str | None]:
    """A ``missing`` test: the run must hold every one of these variables."""

    def missing(run: Run) -> str | None:
        absent = [name for name in names if name not in run.ds]
        return f"no {', '.join(absent)} in the file" if absent else None

    return missing


def _no_snapshots(run: Run) -> str | None:
    if run.ds.sizes.get("snapshot_time", 0):
        return None
    return "no snapshot time reached"


def _no_rigid(run: Run) -> str | None:
    if is_hub_run(run.result):
        return "theta is prescribed by the hub (the rigid pendulum's would be the same)"
    why = _needs("tip_x", "tip_y", "theta")(run)
    if why is not None:
        return why
    if run.rigid is None:
        return "no rigid counterpart given"
    return None


def _no_frequencies(run: Run) -> str | None:
    if "system_frequency" in run.ds or "fixed_interface_frequency" in run.ds:
        return None
    return "no frequencies stored (a result of varbeam before 0.2)"


@dataclass(frozen=True)
class FigureKind:
    """One figure of ``varbeam plot``.

    Attributes
    ----------
    description : str
        What it shows (``varbeam plot --help``).
    draw : callable
        (runs, path) -> path of the PNG written.
    missing : callable, optional
        run -> why the run has nothing for this figure (None: it has).
    """

    description: str
    draw: Callable[[Sequence[Run], Path], Path]
    missing: Callable[[Run], str | None] | None = None


#: The figures of ``varbeam plot`` in their default order: the large motion first,
#: then the elastic deflection, loads, energies, frequencies.
FIGURES: dict[str, FigureKind] = {
    "path": FigureKind(
        "tip path in the plane (m), support, trolley path", plot_tip_path, _needs("tip_x", "tip_y")
    ),
    "tip": FigureKind("tip X and Y (m) against time", plot_tip, _needs("tip_x", "tip_y")),
    "theta": FigureKind("theta (rad), its rate (rad/s) and L (m) against time", plot_theta),
    "rigid": FigureKind(
        "the beam against the rigid variable-length pendulum of its scenario: tip X (m), "
        "tip distance (mm), theta difference (mrad)",
        plot_rigid_difference,
        _no_rigid,
    ),
    "shapes": FigureKind(
        "neutral axis (m) and elastic deflection (mm) at the snapshot times",
        _plot_shapes_runs,
        _no_snapshots,
    ),
    "deflection": FigureKind(
        "elastic tip deflection w, u (mm) against time", plot_deflection, _needs("tip_w", "tip_u")
    ),
    "loads": FigureKind("pin force (N), root moment and hub torque (N m)", plot_loads),
    "energy": FigureKind(
        "energies (J) and the power balance (W)",
        plot_energy,
        _needs("energy_kinetic", "energy_strain", "energy_gravity", "power_feed", "power_support"),
    ),
    "frequencies": FigureKind(
        "system and fixed-interface frequencies (Hz) against time",
        plot_frequencies,
        _no_frequencies,
    ),
}


def figure_names(what: Sequence[str] | None) -> list[str]:
    """The figure names asked for (comma-separated items allowed), in the order given.

    Raises
    ------
    ValueError
        For an unknown name, naming it and the allowed ones.
    """
    if not what:
        return list(FIGURES)
    names: list[str] = []
    for item in what:
        for name in (part.strip() for part in item.split(",")):
            if not name:
                continue
            if name == "all":
                names.extend(n for n in FIGURES if n not in names)
                continue
            if name not in FIGURES:
                raise ValueError(
                    f"--what: unknown figure '{name}' (allowed: {', '.join(FIGURES)}, all)"
                )
            if name not in names:
                names.append(name)
    if not names:
        raise ValueError(f"--what: no figure named (allowed: {', '.join(FIGURES)}, all)")
    return names


def _file_stem(result: SimulationResult) -> str:
    attrs = result.dataset.attrs
    source = attrs.get("source_file")
    if source:
        name = Path(str(source)).name.removesuffix(".partial")
        return Path(name).stem or name
    return str(attrs.get("scenario_name") or "run")


def write_plots(
    results: Sequence[SimulationResult],
    directory: str | Path,
    what: Sequence[str] | None = None,
    stem: str | None = None,
    rigid: Sequence[SimulationResult | None] | None = None,
) -> tuple[list[Path], list[str]]:
    """Write the figures of ``varbeam plot``: all runs on each figure.

    Parameters
    ----------
    results : sequence of SimulationResult
        One or more results (complete or not); legends name them by scenario.
    directory : str or Path
        Where to write ``<stem>_<figure>.png``.
    what : sequence of str, optional
        Figure names of :data:`FIGURES` (default: all, in that order).
    stem : str, optional
        File name prefix (default: for one result the name of the file it was read
        from, ``RUN`` for ``RUN.nc`` or ``RUN.nc.partial``, else its scenario's name;
        ``compare`` for several).
    rigid : sequence of SimulationResult or None, optional
        Each result's rigid counterpart for the ``rigid`` figure (None where there is
        none), in the order of ``results``, computed by the caller (``varbeam plot``
        runs them with :func:`varbeam.presentation.cli.output.rigid_counterparts`). A result
        without one is left out of that figure with a note.

    Returns
    -------
    paths : list of Path
        The PNG files written.
    notes : list of str
        One line for each figure, or run on a figure, left out and why.
    """
    names = figure_names(what)
    runs = run_labels(results, rigid)
    if stem is None:
        stem = _file_stem(results[0]) if len(results) == 1 else "compare"
    directory = Path(directory)
    paths, notes = [], []
    for name in names:
        kind = FIGURES[name]
        chosen = list(runs)
        if kind.missing is not None:
            chosen = []
            for run in runs:
                why = kind.missing(run)
                if why is None:
                    chosen.append(run)
                else:
                    notes.append(f"{name}: {run.label}: {why}; left out")
        if not chosen:
            continue
        paths.append(kind.draw(chosen, directory / f"{stem}_{name}.png"))
    return paths, notes
