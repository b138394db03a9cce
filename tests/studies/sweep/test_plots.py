"""The study's figures: axes named with their quantity and unit, log ticks that do not
overlap (issue 23, item 9). A dataset of the store's layout, no runs."""

import itertools

import numpy as np
import pytest
import xarray as xr

from varbeam.studies.sweep.plots import axis_label, overview_figure, write_study_figures

RATE, MODULUS = "length_profile.rate", "beam.youngs_modulus"


def study(x: str, xs: np.ndarray, y: str, ys: np.ndarray) -> xr.Dataset:
    """A 2-D study as the store writes it: outputs with their series' units."""
    rng = np.random.default_rng(0)
    shape = (xs.size, ys.size)

    def output(units, variable, text):
        attrs = {"units": units, "variable": variable, "reduce": "max_abs", "long_name": text}
        return (x, y), rng.random(shape), attrs

    return xr.Dataset(
        {
            "swing_end": output("rad", "theta", "theta: max - min over t in [4, 5] s"),
            "tip_w_end": output("m", "tip_w", "tip_w: maximum of |.| over t in [4, 5] s"),
            "status": ((x, y), np.full(shape, "complete", dtype=object)),
        },
        coords={k: (k, v, {"long_name": f"scenario key {k}"}) for k, v in ((x, xs), (y, ys))},
        attrs={"study_name": "map", "outputs": ["swing_end", "tip_w_end"], "varied": [x, y]},
    )


def test_axes_are_labelled_with_the_quantity_and_its_unit():
    """The varied keys by the schema's description of them, the outputs with the unit
    of the series they reduce: one table, the same for every axis and colour bar."""
    ds = study(RATE, np.linspace(-0.16, 0.0, 5), MODULUS, np.geomspace(5e7, 8e8, 5))
    assert axis_label(ds, RATE) == "d(length)/dt (m/s)"
    assert axis_label(ds, MODULUS) == "Young's modulus (Pa)"
    assert axis_label(ds, "swing_end") == "swing_end (rad)"
    fig = overview_figure(ds)
    labels = {ax.get_xlabel() for ax in fig.axes} | {ax.get_ylabel() for ax in fig.axes}
    assert {"d(length)/dt (m/s)", "Young's modulus (Pa)", "swing_end (rad)"} <= labels
    assert not any("." in label.split(" (")[0] for label in labels if label)  # no key paths


@pytest.mark.parametrize(
    "values",
    [np.geomspace(5e7, 4e8, 9), np.geomspace(5e7, 8e8, 17), np.geomspace(1e-4, 1e2, 7)],
)
def test_log_tick_labels_do_not_overlap(values):
    """A geometric grid on the x axis of the maps and the line plots: matplotlib's own
    log formatter labels the minor ticks 2x10^8, 3x10^8, 4x10^8 of an axis spanning about
    a decade, and they overlapped. The labels drawn must not intersect."""
    ds = study(MODULUS, values, RATE, np.linspace(-0.16, 0.0, 5))
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = overview_figure(ds)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    for ax in fig.axes:
        if ax.get_xscale() != "log":
            continue
        lo, hi = sorted(ax.get_xlim())
        ticks = ax.xaxis.get_major_ticks() + ax.xaxis.get_minor_ticks()
        boxes = sorted(
            (
                tick.label1.get_window_extent(renderer)
                for tick in ticks
                if lo <= tick.get_loc() <= hi
                and tick.label1.get_visible()
                and tick.label1.get_text()
            ),
            key=lambda box: box.x0,
        )
        assert len(boxes) >= 2
        for left, right in itertools.pairwise(boxes):
            assert left.x1 < right.x0, (values[0], values[-1])


def test_the_figures_are_written(tmp_path):
    ds = study(RATE, np.linspace(-0.16, 0.0, 5), MODULUS, np.geomspace(5e7, 8e8, 5))
    (path,) = write_study_figures(ds, tmp_path, "map")
    assert path.name == "map.png" and path.stat().st_size > 10_000
