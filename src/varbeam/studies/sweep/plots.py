"""Figures of a study: heat maps over two varied parameters and line plots.

Plotting reads the study's dataset only; it never runs a case. Cases that did
not complete are drawn hatched in the maps (their outputs cover the part of the
run they reached) and as open markers in the line plots.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from varbeam.results.files import atomic_write

__all__ = [
    "axis_label",
    "overview_figure",
    "plot_overview",
    "plot_samples",
    "quantity",
    "write_study_figures",
]


def _scalar_outputs(ds: xr.Dataset) -> list[str]:
    """The scalar outputs, in the study file's order."""
    names = [n for n in ds.attrs.get("outputs", []) if n in ds] or list(ds.data_vars)
    return [n for n in names if ds[n].attrs.get("reduce", "series") != "series"]


def _numeric(values: np.ndarray) -> bool:
    return np.issubdtype(np.asarray(values).dtype, np.number)


def _geometric(values: np.ndarray) -> bool:
    v = np.asarray(values, dtype=float)
    if v.size < 3 or np.any(v <= 0):
        return False
    ratio = v[1:] / v[:-1]
    return bool(np.allclose(ratio, ratio[0], rtol=1e-6) and abs(ratio[0] - 1.0) > 1e-6)


def quantity(ds: xr.Dataset, name: str) -> tuple[str, str]:
    """(name, unit) of a coordinate or an output of a study: the one table of labels.

    A varied scenario key is named and given its unit by the scenario schema's own
    description of it (:func:`varbeam.scenario.schema.key_quantity`: "Young's modulus",
    "Pa"); an output keeps the name the study gave it, with the unit of the result
    series it reduces (its ``units``, from the results' table of series).
    """
    from varbeam.scenario.schema import key_quantity

    if name in ds.coords and name not in ds.data_vars:
        return key_quantity(name)
    return name, str(ds[name].attrs.get("units", ""))


def axis_label(ds: xr.Dataset, name: str) -> str:
    """``name (unit)`` of :func:`quantity` (the name alone for a dimensionless one)."""
    text, unit = quantity(ds, name)
    return f"{text} ({unit})" if unit else text


def _short(value: float) -> str:
    """A compact tick label: 5e+07 -> 5e7, 0.0001 -> 1e-4, 250 -> 250, 0.05 -> 0.05."""
    if value != 0.0 and not 1e-2 <= abs(value) < 1e4:
        mantissa, exponent = f"{value:.2e}".split("e")
        return f"{float(mantissa):g}e{int(exponent)}"
    return f"{value:.3g}"


def _log_ticks(axis, values: np.ndarray) -> None:
    """Major ticks of a log axis at 1-2-5 multiples of the decades (only the decades over
    two decades or more, finer steps within a factor 5), compactly labelled, and no
    minor labels: matplotlib's labels of the minor ticks (2x10^8, 3x10^8, ...) overlap
    on an axis that spans about a decade."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    v = np.asarray(values, dtype=float)
    decades = float(np.log10(v.max() / v.min())) if v.size and v.min() > 0 else 0.0
    if decades >= 2.0:
        subs: tuple[float, ...] = (1.0,)
    elif decades >= np.log10(5.0):
        subs = (1.0, 2.0, 5.0)
    else:
        subs = (1.0, 1.5, 2.0, 3.0, 5.0, 7.0)
    # at most about five labels: every other decade beyond four
    axis.set_major_locator(LogLocator(base=10.0, subs=subs, numticks=5 if decades > 4 else 8))
    axis.set_major_formatter(FuncFormatter(lambda x, _pos: _short(x)))
    axis.set_minor_formatter(NullFormatter())


def _scales(ax, ds: xr.Dataset, x: str, y: str | None, xlog: bool, ylog: bool) -> None:
    """Linear or log axes (log for a geometric grid), log ones ticked at the grid."""
    ax.set_xscale("log" if xlog else "linear")
    if xlog:
        _log_ticks(ax.xaxis, ds[x].values)
    if y is not None:
        ax.set_yscale("log" if ylog else "linear")
        if ylog:
            _log_ticks(ax.yaxis, ds[y].values)


def _edges(values: np.ndarray, log: bool) -> np.ndarray:
    v = np.log10(values) if log else np.asarray(values, dtype=float)
    if v.size == 1:
        edges = np.array([v[0] - 0.5, v[0] + 0.5])
    else:
        mid = 0.5 * (v[1:] + v[:-1])
        edges = np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])
    return 10.0**edges if log else edges


def _panels(ds: xr.Dataset, x: str, y: str) -> list[dict[str, int]]:
    """Index selections of the dimensions other than x and y (at most 4 panels)."""
    others = [d for d in ds["status"].dims if d not in (x, y)]
    if not others:
        return [{}]
    sizes = [ds.sizes[d] for d in others]
    picks = [dict(zip(others, idx, strict=True)) for idx in np.ndindex(*sizes)]
    return picks[:4]


def plot_overview(
    ds: xr.Dataset, path: str | Path, outputs: list[str] | None = None, title: str | None = None
) -> Path:
    """Heat maps (top) and line plots (bottom) of up to three scalar outputs
    (:func:`overview_figure`), written to ``path``."""
    fig = overview_figure(ds, outputs, title)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=100, format="png"))


def overview_figure(ds: xr.Dataset, outputs: list[str] | None = None, title: str | None = None):
    """The figure of :func:`plot_overview` (a matplotlib ``Figure``, not saved).

    The map's x axis is the first varied dimension and its y axis the second;
    further dimensions (such as ``beam.strain``) give one map each. The line
    plots show each output over the first dimension, one line per value of the
    second (and, dashed, of the third). Axes are labelled by :func:`axis_label`.
    """
    from matplotlib import colormaps
    from matplotlib.figure import Figure

    names = (outputs or _scalar_outputs(ds))[:3]
    dims = list(ds["status"].dims)
    if len(dims) < 2:
        raise ValueError("a heat map needs two varied dimensions")
    x, y = dims[0], dims[1]
    picks = _panels(ds, x, y)
    xlog, ylog = _geometric(ds[x].values), _geometric(ds[y].values)
    cols = len(names) * len(picks)
    fig = Figure(figsize=(max(4.2 * cols, 8.0), 7.6))
    axes = fig.subplots(2, cols, squeeze=False)
    cmap = colormaps["viridis"]
    lines = colormaps["plasma"]
    styles = ["-", "--", ":", "-."]
    for k, name in enumerate(names):
        for p, pick in enumerate(picks):
            col = k * len(picks) + p
            sub = ds.isel(pick) if pick else ds
            data = sub[name].transpose(y, x).values.astype(float)
            status = np.asarray(sub["status"].transpose(y, x).values, dtype=object)
            ax = axes[0, col]
            mesh = ax.pcolormesh(
                _edges(ds[x].values, xlog), _edges(ds[y].values, ylog), data, cmap=cmap
            )
            bad = (status != "complete") & (status != "")
            if np.any(bad):
                ax.pcolor(
                    _edges(ds[x].values, xlog),
                    _edges(ds[y].values, ylog),
                    np.ma.masked_where(~bad, np.ones_like(data)),
                    hatch="xx",
                    alpha=0.0,
                    shading="flat",
                )
            _scales(ax, ds, x, y, xlog, ylog)
            ax.set_xlabel(axis_label(ds, x))
            ax.set_ylabel(axis_label(ds, y))
            where = ", ".join(f"{d} = {ds[d].values[i]}" for d, i in pick.items())
            what = ds[name].attrs.get("long_name", "")  # "tip_w: maximum of |.| over ..."
            heading = [name] + ([what] if what else []) + ([where] if where else [])
            ax.set_title("\n".join(heading), fontsize=8)
            fig.colorbar(mesh, ax=ax, label=quantity(ds, name)[1])  # the title names it
        ax = axes[1, k * len(picks)]
        for p, pick in enumerate(picks):
            sub = ds.isel(pick) if pick else ds
            for j, yv in enumerate(ds[y].values):
                line = sub.isel({y: j})
                values = line[name].values.astype(float)
                done = np.asarray(line["status"].values, dtype=object) == "complete"
                color = lines(j / max(ds.sizes[y] - 1, 1) * 0.85)
                what, unit = quantity(ds, y)
                value = _short(yv) if _numeric(ds[y].values) else str(yv)
                label = f"{what} = {value}" + (f" {unit}" if unit else "")
                if pick:
                    label += ", " + ", ".join(f"{ds[d].values[i]}" for d, i in pick.items())
                ax.plot(ds[x].values, values, styles[p % 4], color=color, lw=1.5, label=label)
                ax.plot(ds[x].values[~done], values[~done], "o", mfc="none", color=color, ms=5)
        _scales(ax, ds, x, None, xlog, False)
        ax.set_xlabel(axis_label(ds, x))
        ax.set_ylabel(axis_label(ds, name))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        for p in range(1, len(picks)):
            axes[1, k * len(picks) + p].set_visible(False)
    fig.suptitle(title or str(ds.attrs.get("study_name", "study")))
    fig.subplots_adjust(left=0.07, right=0.97, top=0.9, bottom=0.08, hspace=0.38, wspace=0.35)
    return fig


def plot_samples(ds: xr.Dataset, path: str | Path, title: str | None = None) -> Path:
    """Scatter plots of each scalar output over each varied numeric parameter."""
    from matplotlib.figure import Figure

    names = _scalar_outputs(ds)
    keys = [k for k in ds.attrs.get("varied", []) if k in ds.coords and _numeric(ds[k].values)]
    rows, cols = max(len(names), 1), max(len(keys), 1)
    fig = Figure(figsize=(3.6 * cols + 1, 2.8 * rows + 1))
    axes = fig.subplots(rows, cols, squeeze=False)
    done = np.asarray(ds["status"].values, dtype=object) == "complete"
    for i, name in enumerate(names):
        for j, key in enumerate(keys):
            ax = axes[i, j]
            xv, yv = ds[key].values, ds[name].values
            ax.plot(xv[done], yv[done], ".", ms=4, label="complete")
            if np.any(~done):
                ax.plot(xv[~done], yv[~done], "x", ms=4, label="not complete")
            ax.set_xlabel(axis_label(ds, key))
            ax.set_ylabel(axis_label(ds, name))
            ax.grid(alpha=0.3)
    fig.suptitle(title or str(ds.attrs.get("study_name", "study")))
    fig.tight_layout()
    return atomic_write(Path(path), lambda tmp: fig.savefig(tmp, dpi=100, format="png"))


def write_study_figures(ds: xr.Dataset, directory: str | Path, name: str) -> list[Path]:
    """The study's figures in ``directory``: ``NAME.png`` (an overview of the first
    three outputs, or scatter plots for samples and one-parameter studies) and, with
    more outputs, ``NAME-OUTPUT.png`` for each further one."""
    directory = Path(directory)
    dims = list(ds["status"].dims)
    if dims == ["case"] or len(dims) < 2:
        if len(dims) == 1 and dims[0] != "case":
            ds = ds.assign_attrs(varied=[dims[0]])
        return [plot_samples(ds, directory / f"{name}.png")]
    outputs = _scalar_outputs(ds)
    paths = [plot_overview(ds, directory / f"{name}.png", outputs[:3])]
    for out in outputs[3:]:
        paths.append(plot_overview(ds, directory / f"{name}-{out}.png", [out]))
    return paths
