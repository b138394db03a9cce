"""``varbeam plot``: every figure from files of every scenario kind, comparisons, refusals."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

import varbeam.presentation.plotting.figures as figures
from varbeam.presentation.cli import app
from varbeam.presentation.cli.output import rigid_counterparts
from varbeam.presentation.plotting.figures import FIGURES, figure_names, write_figures, write_plots
from varbeam.run.stored import open_result

runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture
def drawn(monkeypatch):
    """The figures saved, checked for a unit on every axis label on the way."""
    saved = []
    real = figures._save

    def spy(fig, path, **margins):
        for ax in fig.axes:
            xlabel = ax.get_xlabel() or next(  # panels above share the bottom one's time axis
                (a.get_xlabel() for a in ax.get_shared_x_axes().get_siblings(ax) if a.get_xlabel()),
                "",
            )
            for label in (xlabel, ax.get_ylabel()):
                assert label.endswith(")") and "(" in label, (path, label)
        saved.append(fig)
        return real(fig, path, **margins)

    monkeypatch.setattr(figures, "_save", spy)
    return saved


def test_public_functions_stay_importable_from_the_package():
    from varbeam.presentation.plotting import plot_shapes, plot_tip_and_rotation, write_figures

    assert callable(plot_shapes) and callable(plot_tip_and_rotation) and callable(write_figures)


def test_default_order_shows_the_large_motion_first_then_the_elastic_deflection():
    names = figure_names(None)
    assert names == list(FIGURES)
    assert names[:3] == ["path", "tip", "theta"]
    assert names.index("shapes") < names.index("deflection") < names.index("energy")


# half of the kinds in the fast lane: the default, the hub's torque panel, the payload,
# a partial file's title
SLOW_KINDS = ("tip_mass", "trolley", "reduced", "stopped")


@pytest.mark.parametrize(
    "kind",
    [
        pytest.param(k, marks=pytest.mark.slow) if k in SLOW_KINDS else k
        for k in ("pin", "hub", "tip_mass", "tip_body", "trolley", "reduced", "stopped", "partial")
    ],
)
def test_every_figure_from_every_scenario_kind(result_files, kind, tmp_path, drawn):
    res = open_result(result_files[kind])
    paths, notes = write_plots([res], tmp_path, rigid=rigid_counterparts([res]))
    stem = "crashed" if kind == "partial" else kind  # RUN.nc.partial -> RUN_<figure>.png
    names = [name for name in FIGURES if not (kind == "hub" and name == "rigid")]
    if kind == "hub":  # its theta is prescribed: no rigid pendulum to compare with
        assert notes == [
            "rigid: spin-up: theta is prescribed by the hub (the rigid pendulum's would be "
            "the same); left out"
        ]
    else:
        assert notes == []
    assert [p.name for p in paths] == [f"{stem}_{name}.png" for name in names]
    assert all(p.stat().st_size > 10_000 for p in paths)
    if kind in ("hub",):
        assert any(ax.get_ylabel() == "hub torque (N m)" for fig in drawn for ax in fig.axes)
    if kind in ("stopped", "partial"):
        titles = [
            fig.texts[0].get_text() if fig.texts else fig.axes[0].get_title() for fig in drawn
        ]
        assert all("stopped at t = " in t for t in titles), titles


def test_several_files_share_each_figure_with_scenario_names_in_the_legends(
    result_files, tmp_path, drawn
):
    files = [result_files[k] for k in ("pin", "reduced", "tip_body", "stopped")]
    res = invoke("plot", *files, "-o", tmp_path / "cmp")
    assert res.exit_code == 0, res.output
    written = sorted(p.name for p in (tmp_path / "cmp").iterdir())
    assert written == sorted(f"compare_{name}.png" for name in FIGURES)
    tip = drawn[list(FIGURES).index("tip")]
    texts = [t.get_text() for t in tip.axes[0].get_legend().get_texts()]
    assert texts == ["spaghetti", "spaghetti-cms", "crane-payload", "stops, stopped at t = 0.2 s"]


def test_same_scenario_twice_is_told_apart_by_the_file(result_files, tmp_path, drawn):
    res = invoke(
        "plot", result_files["pin"], result_files["partial"], "--what", "tip", "-o", tmp_path
    )
    assert res.exit_code == 0, res.output
    texts = [t.get_text() for t in drawn[0].axes[0].get_legend().get_texts()]
    assert texts[0] == "spaghetti (full) [pin.nc]"
    assert texts[1].startswith("spaghetti (full) [crashed.nc.partial], stopped at t = 0.")


def test_what_chooses_the_figures(result_files, tmp_path):
    res = invoke(
        "plot", result_files["pin"], "--what", "energy,path", "--what", "loads", "-o", tmp_path
    )
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "pin_energy.png",
        "pin_loads.png",
        "pin_path.png",
    ]
    assert res.stderr.count("wrote") == 3


def test_a_file_without_frequencies_is_left_out_with_a_note(result_files, tmp_path):
    with xr.open_dataset(result_files["pin"], engine="h5netcdf") as ds:
        old = ds.load().drop_vars(["system_frequency"])
    old.to_netcdf(tmp_path / "old.nc", engine="h5netcdf")
    res = invoke("plot", tmp_path / "old.nc", "--what", "frequencies,tip", "-o", tmp_path)
    assert res.exit_code == 0, res.output
    assert "note: frequencies: spaghetti: no frequencies stored" in res.stderr
    assert sorted(p.name for p in tmp_path.glob("*.png")) == ["old_tip.png"]


@pytest.mark.parametrize(
    "args, message",
    [
        (("plot", "nothing.nc"), "nothing.nc: no such result file"),
        (("plot", "RUN", "nothing.nc"), "nothing.nc: no such result file"),
        (("plot", "afile"), "afile: not a NetCDF result file"),
        (("plot", "adir"), "adir: is a directory, not a result file"),
        (("plot", "other.nc"), "other.nc: not a varbeam result file"),
        (
            ("plot", "RUN", "--what", "tip,nosuch"),
            "--what: unknown figure 'nosuch' (allowed: "
            "path, tip, theta, rigid, shapes, deflection, loads, energy, frequencies, all)",
        ),
        (("plot", "RUN", "-o", "afile"), "--output-dir: 'afile' exists and is not a directory"),
        (("plot", "RUN", "-o", "/proc/figs"), "--output-dir: cannot write '/proc/figs'"),
    ],
)
def test_bad_arguments_are_one_line_with_status_2(
    args, message, result_files, tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("not a result")
    (tmp_path / "adir").mkdir()
    xr.Dataset({"x": ("t", [1.0, 2.0])}).to_netcdf(tmp_path / "other.nc", engine="h5netcdf")
    args = [str(result_files["pin"]) if a == "RUN" else a for a in args]
    res = invoke(*args)
    assert res.exit_code == 2, res.output
    err = res.stderr.strip()
    assert err.count("\n") == 0 and err.startswith("error:") and message in err, err
    assert "Traceback" not in res.output
    assert not list(tmp_path.glob("*.png"))


def test_plot_help_names_every_figure():
    res = invoke("plot", "--help")
    text = " ".join(res.stdout.replace("│", " ").split())
    assert all(name in text for name in FIGURES)


def test_plotting_runs_no_simulation():
    """The rigid counterpart is data given to the figures, never run by them."""
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(figures))
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            imported.add(node.module or "")
            imported.update(alias.name for alias in node.names)
        elif isinstance(node, ast.Import):
            imported.update(alias.name for alias in node.names)
    assert not {name for name in imported if "simulat" in name}, imported


@pytest.fixture
def no_simulation(monkeypatch):
    """Any simulation run from here on fails the test."""
    import varbeam.run.simulation

    def refuse(*args, **kwargs):
        raise AssertionError("plotting ran a simulation")

    monkeypatch.setattr(varbeam.run.simulation, "simulate", refuse)


def test_rigid_figure_draws_the_counterpart_it_is_given(result_files, tmp_path, drawn):
    res = open_result(result_files["pin"])
    (rigid,) = rigid_counterparts([res])
    assert rigid is not None and rigid.dataset.attrs["model"] == "rigid"
    paths, notes = write_plots([res], tmp_path, what=["rigid"], rigid=[rigid])
    assert notes == [] and [p.name for p in paths] == ["pin_rigid.png"]
    beam, dashed = drawn[0].axes[0].get_lines()[:2]
    assert [line.get_label() for line in (beam, dashed)] == ["beam", "rigid"]
    assert (dashed.get_ydata() == rigid.dataset["tip_x"].values[: dashed.get_ydata().size]).all()


def test_without_a_rigid_counterpart_the_rigid_figure_is_left_out(
    result_files, tmp_path, no_simulation
):
    res = open_result(result_files["pin"])
    paths, notes = write_plots([res], tmp_path)
    assert "pin_rigid.png" not in [p.name for p in paths]
    assert len(paths) == len(FIGURES) - 1
    assert notes == ["rigid: spaghetti: no rigid counterpart given; left out"]
    paths = write_figures(res, tmp_path / "run", "spaghetti")
    assert [p.name for p in paths] == ["spaghetti_tip_x_theta.png", "spaghetti_shapes.png"]


def test_one_rigid_counterpart_per_result(result_files, tmp_path):
    res = open_result(result_files["pin"])
    with pytest.raises(ValueError, match="one rigid counterpart"):
        write_plots([res, res], tmp_path, rigid=[None])


def test_plot_runs_the_rigid_counterparts_only_for_the_rigid_figure(
    result_files, tmp_path, monkeypatch
):
    import varbeam.presentation.cli.output as output

    asked = []
    real = output.rigid_counterpart_of

    def counted(result):
        asked.append(result)
        return real(result)

    monkeypatch.setattr(output, "rigid_counterpart_of", counted)
    res = invoke("plot", result_files["pin"], "--what", "tip,theta", "-o", tmp_path / "a")
    assert res.exit_code == 0, res.output
    assert asked == []
    files = [result_files["pin"], result_files["reduced"]]
    res = invoke("plot", *files, "--what", "rigid", "-o", tmp_path / "b")
    assert res.exit_code == 0, res.output
    assert len(asked) == 2 and "note:" not in res.stderr
    assert [p.name for p in (tmp_path / "b").iterdir()] == ["compare_rigid.png"]


def test_a_hub_run_gets_its_own_figures(result_files, tmp_path, drawn):
    """``run --plot`` of a driven hub: no theta ramp, no theta - theta_rigid flat at zero,
    no rigid pendulum in a title (and no rigid run for it), but the tip deflection w, the
    hub torque and the drive's power (torque x rate: the support's power, for a hub),
    and the shapes. A pendulum keeps its figures."""
    from varbeam.presentation.cli.output import rigid_counterpart_of

    res = open_result(result_files["hub"])
    assert rigid_counterpart_of(res) is None
    paths = write_figures(res, tmp_path)
    assert [p.name for p in paths] == ["spin-up_hub.png", "spin-up_shapes.png"]
    titles = [fig.texts[0].get_text() for fig in drawn]
    assert titles == [
        "spin-up (full): driven hub: tip deflection, torque and power",
        "Neutral axis: spin-up (full)",
    ]
    hub = drawn[0]
    assert [ax.get_ylabel() for ax in hub.axes] == [
        "tip deflection w,\nhub frame (mm)",
        "hub torque (N m)",
        "drive power (W)",
    ]
    ds = res.dataset
    w, torque, power = (ax.get_lines()[0].get_ydata() for ax in hub.axes)
    assert np.array_equal(w, 1e3 * ds["tip_w"].values)
    assert np.array_equal(torque, ds["hub_torque"].values)
    assert np.allclose(power, ds["power_support"].values, rtol=1e-9, atol=1e-9 * abs(power).max())
    assert abs(power).max() > 0.0
    pin = open_result(result_files["pin"])
    paths = write_figures(pin, tmp_path / "pin", rigid=rigid_counterpart_of(pin))
    assert [p.name for p in paths] == [
        "spaghetti_tip_x_theta.png",
        "spaghetti_rigid.png",
        "spaghetti_shapes.png",
    ]
