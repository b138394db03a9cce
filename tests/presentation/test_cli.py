"""The command line: runs, files, and one-line refusals (exit status 2, no traceback)."""

import csv
import os
import stat

import pytest
import xarray as xr
from typer.testing import CliRunner

from varbeam.presentation.cli import app
from varbeam.results.result import TIME_SERIES, csv_name

runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_run_writes_netcdf_csv_and_figures(tmp_path):
    sc = tmp_path / "short.toml"
    text = invoke("show", "spaghetti").stdout.replace("t_end = 5.0", "t_end = 1.0")
    sc.write_text(
        text.replace("snapshots = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]", "snapshots = [0.0, 1.0]")
    )
    out, table, plots = tmp_path / "run.nc", tmp_path / "run.csv", tmp_path / "figs"
    res = invoke("run", sc, "--output", out, "--csv", table, "--plot", plots)
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert ds["time"].attrs["units"] == "s" and ds["tip_x"].attrs["units"] == "m"
        for key in (
            "varbeam_version",
            "scenario",
            "integrator_settings",
            "integration_wall_time_s",
            "steps",
            "newton_iterations",
            "rejected_steps",
            "complete",
        ):
            assert key in ds.attrs
        assert ds.attrs["complete"] == 1 and "rate = 0.1" in ds.attrs["scenario"]
    with table.open() as f:
        header = next(csv.reader(f))
    # each column headed by its name and unit; csv_name reads the name back
    assert header[0] == "time [s]" and "tip_x [m]" in header and "theta [rad]" in header
    assert set(TIME_SERIES) <= {csv_name(h) for h in header}
    assert all(" [" in h for h in header)  # every series has a unit
    # figures are named after the scenario's own name (the file says "spaghetti")
    assert sorted(p.name for p in plots.iterdir()) == [
        "spaghetti_rigid.png",
        "spaghetti_shapes.png",
        "spaghetti_tip_x_theta.png",
    ]


def test_scenarios_show_and_validate():
    listing = invoke("scenarios").stdout
    assert "spaghetti" in listing and "reverse-spaghetti" in listing and "crane-payload" in listing
    assert "valid (full, 18 coordinates" in invoke("validate", "spaghetti").stdout
    assert "cms-1-0, 4 coordinates" in invoke("validate", "spaghetti-cms").stdout


@pytest.mark.parametrize(
    "args, message",
    [
        (("run", "nosuch"), "no built-in scenario 'nosuch'"),
        (("run", "missing.toml"), "missing.toml: no such scenario file"),
        (("run", "spaghetti", "--modes", "x"), "--modes takes B or B,A"),
        (("run", "spaghetti", "--modes", "11"), "reduction.bending_modes must be in 0..10"),
        (("run", "spaghetti", "--checkpoint-every", "0.1"), "needs an output file"),
        (("compare", "spaghetti", "--modes", "0"), "bending-mode counts >= 1"),
        (("compare", "spaghetti", "--modes", "x"), "bending-mode counts >= 1"),
        (("resume", "nothing.nc"), "no such result file"),
        (("resume", "afile"), "not a NetCDF result file"),
        (("resume", "adir"), "is a directory"),
        (("validate", "adir"), "is a directory, not a scenario file"),
        (("run", "spaghetti-cms", "--plot", "afile"), "exists and is not a directory"),
        (("run", "spaghetti-cms", "--output", "adir"), "'adir': it is a directory, not a regular"),
        (("run", "spaghetti-cms", "--output", "run.csv"), "writes NetCDF, not CSV"),
        (("run", "brackets.toml"), "use either loads.tip_mass or [tip_body], not both"),
    ],
)
def test_bad_input_is_one_line_with_status_2(args, message, tmp_path, monkeypatch):
    """Refused before any run (so no result is lost at the end), literal text kept."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("not a result")
    (tmp_path / "adir").mkdir()
    (tmp_path / "brackets.toml").write_text(
        "[beam]\nlength = 1.0\ndensity = 1.0\nyoungs_modulus = 1.0\nradius = 0.1\n"
        "[loads]\ntip_mass = 1.0\n[tip_body]\nmass = 1.0\ninertia = 0.1\noffset = 0.1\n"
    )
    res = invoke(*args)
    assert res.exit_code == 2
    err = res.stderr.strip()
    assert err.count("\n") == 0 and err.startswith("error:") and message in err
    assert "Traceback" not in res.output


def test_debug_shows_the_traceback():
    res = invoke("run", "nosuch", "--debug")
    assert res.exit_code != 0 and res.exception is not None


def test_compare_writes_table_and_overlay(tmp_path):
    sc = tmp_path / "c.toml"
    text = invoke("show", "reverse-spaghetti").stdout.replace("t_end = 5.0", "t_end = 0.5")
    sc.write_text(text.replace("snapshots = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]", "snapshots = []"))
    res = invoke("compare", sc, "--modes", "1,2", "--output-dir", tmp_path, "--repeats", "1")
    assert res.exit_code == 0, res.output
    assert "| cms-2-0 | 5 |" in res.stdout and "| full | 18 |" in res.stdout
    names = sorted(p.name for p in tmp_path.iterdir() if "_compare" in p.name)
    assert names == [f"reverse-spaghetti_compare.{x}" for x in ("csv", "md", "png")]


def _short(tmp_path, base="spaghetti", name="short.toml", **replace):
    """A built-in scenario as a file with some of its lines replaced."""
    text = invoke("show", base).stdout.replace("t_end = 5.0", "t_end = 1.0")
    text = text.replace("snapshots = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]", "snapshots = [0.0, 1.0]")
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / name
    path.write_text(text)
    return path


HUB = """name = "hub"
[beam]
length = 1.0
density = 2000.0
youngs_modulus = 2.0e8
radius = 0.03
[length_profile]
rate = 0.0
[support]
kind = "hub"
[support.angle]
kind = "spin_up"
final_rate = 3.0
duration = 1.0
[solver]
t_end = 1.0
"""


def test_help_shows_flags_as_flags():
    for args in (["--help"], ["run", "--help"], ["validate", "--help"], ["compare", "--help"]):
        res = invoke(*args)
        assert res.exit_code == 0 and "--help" in res.output
        assert "<bool>" not in res.output, args


def test_warnings_are_clean_lines_and_output_starts_at_once(tmp_path):
    """A step that does not resolve the first bending mode: one 'warning:' line, no source."""
    sc = _short(tmp_path, **{"step = 1.0e-3": "step = 0.05"})
    res = invoke("run", sc)
    assert res.exit_code == 0, res.output
    lines = res.stderr.splitlines()
    assert lines[0].strip(), "the output starts with a blank line"
    warned = [ln for ln in lines if ln.startswith("warning:")]
    assert len(warned) == 1 and "does not resolve the first bending mode" in warned[0]
    assert ".py" not in res.stderr and "warnings.warn" not in res.stderr


def test_hub_summary_shows_deflection_and_torque(tmp_path):
    sc = tmp_path / "hub.toml"
    sc.write_text(HUB)
    res = invoke("run", sc)
    assert res.exit_code == 0, res.output
    assert "tip w =" in res.stderr and "max |hub torque| =" in res.stderr
    assert "tip X" not in res.stderr and "theta =" not in res.stderr


def test_radau_summary_has_no_newton_count(tmp_path):
    """SciPy's Radau does not report Newton iterations: no '0 Newton iterations'."""
    sc = _short(
        tmp_path,
        **{"step = 1.0e-3": 'method = "radau"', "t_end = 1.0": "t_end = 0.05"},
        **{"snapshots = [0.0, 1.0]": "snapshots = []"},
    )
    res = invoke("run", sc)
    assert res.exit_code == 0, res.output
    assert "steps (from " in res.stderr and "), integration" in res.stderr
    assert "Newton" not in res.stderr


# /proc accepts no new files, even from root (for whom os.access says yes to everything);
# a path under a regular file cannot be created at all
@pytest.mark.parametrize(
    "args, path",
    [
        (("run", "spaghetti-cms", "--csv", "/proc/varbeam.csv"), "/proc/varbeam.csv"),
        (("run", "spaghetti-cms", "--plot", "/proc"), "/proc"),
        (("run", "spaghetti-cms", "--output", "/proc/varbeam.nc"), "/proc/varbeam.nc"),
        (("run", "spaghetti-cms", "--csv", "afile/run.csv"), "afile/run.csv"),
        (("run", "spaghetti-cms", "--plot", "afile/figs"), "afile/figs"),
        (("compare", "spaghetti", "--output-dir", "/proc/cmp"), "/proc/cmp"),
        (("compare", "spaghetti", "--output-dir", "afile/cmp"), "afile/cmp"),
    ],
)
def test_unwritable_destinations_are_refused_before_the_run(args, path, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("a regular file")
    res = invoke(*args)
    assert res.exit_code == 2, res.output
    err = res.stderr.strip()
    assert err.count("\n") == 0 and err.startswith("error:"), err
    option = args[2]
    assert f"{option}: cannot write '{path}'" in err and ".tmp" not in err
    assert "Traceback" not in res.output and "steps" not in res.output  # nothing ran


def test_resume_checks_its_destinations_before_the_run(tmp_path):
    from tests.helpers import scenario
    from varbeam.results.recorder import partial_path
    from varbeam.run.simulation import simulate

    def crash(t):
        if t > 0.3:
            raise RuntimeError("simulated crash")

    out = tmp_path / "run.nc"
    with pytest.raises(RuntimeError):
        sc = scenario("spaghetti-cms", solver={"t_end": 1.0})
        simulate(sc, crash, output=out, checkpoint_every=0.2, flush_every=1e-6)
    assert partial_path(out).exists()
    res = invoke("resume", out, "--csv", "/proc/varbeam.csv")
    assert res.exit_code == 2 and "--csv: cannot write '/proc/varbeam.csv'" in res.stderr
    assert partial_path(out).exists() and not out.exists()  # nothing was run
    # the file resume rewrites is a FIFO: refused, left a FIFO (issue 23, item 2)
    os.mkfifo(out)
    res = invoke("resume", out)
    assert res.exit_code == 2, res.output
    assert "resume: cannot write" in res.stderr and "it is a FIFO (named pipe)" in res.stderr
    assert stat.S_ISFIFO(os.lstat(out).st_mode) and partial_path(out).exists()


def test_writable_directory_uses_os_access(tmp_path, monkeypatch):
    """Without root, os.access answers for permissions; simulate a read-only directory."""
    import os

    from varbeam.presentation.cli import check_destinations, writable_directory

    real = os.access
    monkeypatch.setattr(
        os, "access", lambda p, mode, **kw: False if mode & os.W_OK else real(p, mode, **kw)
    )
    with pytest.raises(ValueError, match=r"--csv: cannot write '.*x\.csv': permission denied"):
        check_destinations(csv=tmp_path / "x.csv")
    with pytest.raises(ValueError, match=r"--plot: cannot write '.*figs': permission denied"):
        check_destinations(plot=tmp_path / "figs")
    with pytest.raises(ValueError, match=r"--output-dir: cannot write"):
        writable_directory("--output-dir", tmp_path)
    monkeypatch.setattr(os, "access", real)
    check_destinations(tmp_path / "a" / "run.nc", tmp_path / "b" / "run.csv", tmp_path / "c")
    assert {"a", "b", "c"} <= {p.name for p in tmp_path.iterdir()}
    assert not [p for p in tmp_path.rglob("*") if "probe" in p.name]  # no probe file left


def test_atomic_writer_names_the_users_path(tmp_path):
    from pathlib import Path

    from varbeam.results.result import _atomic_write

    with pytest.raises(OSError) as info:
        _atomic_write(Path("/proc/varbeam.csv"), lambda tmp: None)
    assert "'/proc/varbeam.csv'" in str(info.value) and ".tmp" not in str(info.value)

    def fails(tmp):
        raise OSError(f"Unable to create file (name = '{tmp}', errno = 13)")

    with pytest.raises(OSError) as info:
        _atomic_write(tmp_path / "run.nc", fails)
    assert str(tmp_path / "run.nc") in str(info.value) and ".tmp" not in str(info.value)
    assert list(tmp_path.iterdir()) == []


def test_compare_says_when_a_run_did_not_finish(tmp_path):
    from tests.studies.test_comparison import STOPS

    sc = tmp_path / "stops.toml"
    sc.write_text(STOPS)
    res = invoke("compare", sc, "--modes", "1", "--output-dir", tmp_path, "--repeats", "1")
    assert res.exit_code == 1, res.output
    assert "| **no** | 0.2 |" in res.stdout and "Incomplete (stopped early)" in res.stdout
    incomplete = [ln for ln in res.stderr.splitlines() if ln.startswith("incomplete:")]
    assert incomplete == [
        "incomplete: full reached t = 0.2 of 0.5 s: stopped at t = 0.2 s where L reached "
        "min_length = 0.3 m",
        "incomplete: cms-1-0 reached t = 0.2 of 0.5 s: stopped at t = 0.2 s where L reached "
        "min_length = 0.3 m",
    ]


def test_compare_refuses_repeated_mode_counts(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # were it to run, it would write here
    res = invoke("compare", "spaghetti", "--modes", "1,2,1")
    assert res.exit_code == 2
    err = res.stderr.strip()
    assert err.count("\n") == 0 and err.startswith("error: --modes lists 1 more than once")


def test_error_estimate_and_tolerance_print_one_line_each(tmp_path):
    res = invoke("run", _short(tmp_path), "--error-estimate")
    assert res.exit_code == 0, res.output
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("estimated error:")]
    assert len(lines) == 1 and "tip position" in lines[0] and " m (step " in lines[0]
    res = invoke("run", _short(tmp_path, name="tol.toml"), "--tolerance", "1e-3")
    assert res.exit_code == 0, res.output
    assert "tolerance 0.001 m met: chose step" in res.stderr
    res = invoke("run", _short(tmp_path, name="bad.toml"), "--tolerance", "1e-15")
    assert res.exit_code == 2 and "solver.tolerance" in res.stderr


def test_tolerance_leaves_the_step_and_the_mesh_to_the_search():
    from varbeam.presentation.cli.run import to_tolerance
    from varbeam.scenario import load_scenario, modified

    sc = modified(load_scenario("spaghetti"), {"solver.step": 5e-4, "mesh.elements": 8})
    tol = to_tolerance(sc, 1e-3)
    assert tol.solver.tolerance == 1e-3
    # removed, not replaced by stand-in values: simulate_to_tolerance chooses both
    assert "step" not in tol.solver.model_fields_set
    assert "elements" not in tol.mesh.model_fields_set
    assert tol.beam == sc.beam and tol.length_profile == sc.length_profile
    assert tol.output == sc.output and tol.solver.t_end == sc.solver.t_end


def test_tolerance_passes_the_scenario_without_step_and_mesh_to_the_run(tmp_path, monkeypatch):
    import varbeam.studies.accuracy

    given = []

    def stop(scenario, *args, **kwargs):
        given.append(scenario)
        raise ValueError("stopped by the test")

    # the command runs the study-level simulate (a tolerance is a study of several runs)
    monkeypatch.setattr(varbeam.studies.accuracy, "simulate", stop)
    sc = _short(tmp_path, **{"step = 1.0e-3": "step = 5.0e-4", "elements = 5": "elements = 8"})
    res = invoke("run", sc, "--tolerance", "1e-3", "--modes", "2")
    assert res.exit_code == 2 and "stopped by the test" in res.stderr
    (run,) = given
    assert run.solver.tolerance == 1e-3 and run.reduction.bending_modes == 2
    assert "step" not in run.solver.model_fields_set
    assert "elements" not in run.mesh.model_fields_set


def test_tolerance_is_refused_where_it_is_not_used(tmp_path):
    sc = _short(tmp_path, **{"step = 1.0e-3": 'method = "radau"'})
    res = invoke("run", sc, "--tolerance", "1e-3")
    assert res.exit_code == 2, res.output
    err = res.stderr.strip()
    assert err.count("\n") == 0 and err.startswith(f"error: {sc}: --tolerance: solver.tolerance")
    assert "solver.tolerance chooses fixed generalized-alpha steps" in err


def test_command_errors_turns_input_errors_into_one_line(capsys):
    import typer

    from varbeam.presentation.cli import command_errors
    from varbeam.scenario import ScenarioError

    def status(exc, **options):
        try:
            with command_errors(**options):
                raise exc
        except typer.Exit as stop:
            return stop.exit_code, capsys.readouterr().err.strip()

    assert status(ScenarioError("bad [key]")) == (2, "error: bad [key]")
    assert status(OSError("gone"), source="a.toml") == (2, "error: a.toml: gone")
    assert status(ValueError("a.toml: x"), source="a.toml") == (2, "error: a.toml: x")
    assert status(ValueError("--count: 0"), source="s", bare_options=True) == (
        2,
        "error: --count: 0",
    )
    assert status(KeyboardInterrupt(), interrupted=lambda: "kept") == (130, "interrupted: kept")
    assert status(RuntimeError("down"), unexpected=True) == (1, "error: RuntimeError: down")
    assert status(typer.Exit(1)) == (1, "")
    with pytest.raises(ValueError, match="shown"), command_errors(debug=True):
        raise ValueError("shown")
    with pytest.raises(RuntimeError), command_errors():
        raise RuntimeError("a bug keeps its traceback")
    with pytest.raises(KeyboardInterrupt), command_errors():
        raise KeyboardInterrupt


def test_every_command_is_a_module_without_its_own_error_handling():
    import inspect

    import varbeam.presentation.cli as cli

    names = [c.name or c.callback.__name__ for c in cli.app.registered_commands]
    assert names == [
        "run",
        "resume",
        "scenarios",
        "show",
        "validate",
        "compare",
        "modes",
        "sweep",
        "animate",
        "plot",
    ]
    for command in cli.COMMANDS:
        module = inspect.getmodule(command)
        assert module.__name__ == f"varbeam.presentation.cli.{command.__name__}"
        assert "except" not in inspect.getsource(module), module.__name__


def test_max_wall_refuses_a_run_estimated_longer(tmp_path):
    res = invoke("run", "spaghetti", "--max-wall", "1e-6", "-o", tmp_path / "run.nc")
    assert res.exit_code == 2 and "Traceback" not in res.output
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: spaghetti: the run would take about ")
    assert "more than solver.max_wall = 1e-06 s" in lines[0] and "--max-wall" in lines[0]
    assert not (tmp_path / "run.nc").exists()
    res = invoke("run", "spaghetti", "--max-wall", "-1")
    assert res.exit_code == 2
    assert "--max-wall: solver.max_wall: input should be greater" in res.stderr


def test_resume_takes_max_wall(tmp_path):
    from tests.helpers import scenario
    from varbeam.results.recorder import partial_path
    from varbeam.run.simulation import simulate

    def crash(t):
        if t > 0.3:
            raise RuntimeError("simulated crash")

    out = tmp_path / "run.nc"
    with pytest.raises(RuntimeError):
        sc = scenario("spaghetti-cms", solver={"t_end": 0.5})
        simulate(sc, crash, output=out, checkpoint_every=0.2, flush_every=60.0)
    res = invoke("resume", out, "--max-wall", "1e-7")
    assert res.exit_code == 2 and "more than solver.max_wall = 1e-07 s" in res.stderr
    assert partial_path(out).exists() and not out.exists()  # nothing was run
    res = invoke("resume", out, "--max-wall", "3600")
    assert res.exit_code == 0, res.output
    assert out.exists()


@pytest.mark.parametrize(
    "remaining, text",
    [
        (None, "ETA --:--"),
        (float("nan"), "ETA --:--"),
        (0.4, "ETA 0:00"),
        (65.2, "ETA 1:05"),
        (3725.0, "ETA 1:02:05"),
        (400 * 3600.0, "ETA > 99 h"),
    ],
)
def test_the_progress_bar_shows_an_eta(remaining, text):
    from varbeam.presentation.cli.common import eta_text

    assert eta_text(remaining) == text
