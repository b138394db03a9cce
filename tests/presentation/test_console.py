"""What the console and the files say (issue 23, item 8): the step halvings and the
smallest step of "fixed-step" runs, log lines that never wrap off a terminal, units in
the CSV header, and a run without ``-o`` that says it keeps no result file.
"""

import csv
import functools

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from tests.presentation.test_cli import HUB
from varbeam.presentation.cli import app
from varbeam.presentation.cli.output import step_account
from varbeam.results.result import csv_column, csv_name

runner = CliRunner()

SHORT = """name = "short"
[beam]
length = 1.0
density = 2000.0
youngs_modulus = 2.0e8
radius = 0.03
strain = "linear"
[length_profile]
rate = 0.1
[initial]
theta = -1.3089969389957472
[mesh]
elements = 5
[solver]
t_end = 0.5
[output]
interval = 0.01
"""


def invoke(*args, **kw):
    return runner.invoke(app, [str(a) for a in args], **kw)


@pytest.mark.parametrize(
    "attrs, settings, expected",
    [
        (
            {"steps": 7909, "rejected_steps": 23090, "step_halvings": 23090}
            | {"smallest_step_s": 2.44140625e-7, "largest_step_s": 1e-3},
            {"method": "generalized-alpha", "step": 1e-3, "adaptive": False},
            " (h = 0.001 s; 23090 halvings after Newton failures, smallest step 2.44e-07 s)",
        ),
        (
            {"steps": 5000, "rejected_steps": 0, "step_halvings": 0}
            | {"smallest_step_s": 1e-3, "largest_step_s": 1e-3},
            {"method": "generalized-alpha", "step": 1e-3, "adaptive": False},
            " (h = 0.001 s; no halvings, smallest step 0.001 s)",
        ),
        (
            {"steps": 300, "rejected_steps": 12, "step_halvings": 2}
            | {"smallest_step_s": 1e-5, "largest_step_s": 4e-3},
            {"method": "generalized-alpha", "step": 1e-3, "adaptive": True},
            " (from 1e-05 to 0.004 s; 10 rejected by the error control, 2 halvings after "
            "Newton failures)",
        ),
        (
            {"steps": 80, "rejected_steps": 0, "step_halvings": 0}
            | {"smallest_step_s": 1e-4, "largest_step_s": 0.05},
            {"method": "radau"},
            " (from 0.0001 to 0.05 s)",
        ),
        # a file of an older version: only the rejected steps are known
        ({"steps": 10, "rejected_steps": 3}, {"method": "generalized-alpha"}, " (3 rejected)"),
        ({"steps": 0, "rejected_steps": 3}, {}, ""),
    ],
)
def test_the_step_account(attrs, settings, expected):
    assert step_account(attrs, settings) == expected


def test_a_fixed_step_run_states_its_halvings_and_smallest_step(tmp_path, monkeypatch):
    """Newton given 2 iterations and 3 halvings: the "fixed" 1 ms step is halved
    thousands of times; before, the summary said only "N steps"."""
    import varbeam.run.simulation as simulation
    from varbeam.integrate import GeneralizedAlphaOptions

    monkeypatch.setattr(
        simulation,
        "GeneralizedAlphaOptions",
        functools.partial(GeneralizedAlphaOptions, max_newton=2, max_halvings=3),
    )
    sc, out = tmp_path / "short.toml", tmp_path / "run.nc"
    sc.write_text(SHORT.replace("t_end = 0.5", "t_end = 0.2"))
    res = invoke("run", sc, "-o", out)
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        attrs = dict(ds.attrs)
    halvings, smallest = attrs["step_halvings"], attrs["smallest_step_s"]
    # fixed steps are rejected only by Newton failures; each halves the step
    assert halvings > 0 and halvings == attrs["rejected_steps"]
    assert attrs["steps"] > 200
    assert np.min(np.abs(smallest - 1e-3 / np.array([2.0, 4.0, 8.0]))) < 1e-15  # h / 2^k
    assert attrs["largest_step_s"] == pytest.approx(1e-3)
    line = next(ln for ln in res.stderr.splitlines() if ln.startswith("short ("))
    assert (
        f"{attrs['steps']} steps (h = 0.001 s; {halvings} halvings after Newton failures, " in line
    )
    assert f"smallest step {smallest:.3g} s)" in line


def test_log_lines_do_not_wrap_off_a_terminal(tmp_path):
    """Before: at 80 columns (here 40) "L = 1.0000" and "m" were on two lines."""
    sc = tmp_path / "hub.toml"
    sc.write_text(HUB)
    res = invoke("run", sc, env={"COLUMNS": "40"})
    assert res.exit_code == 0, res.output
    lines = res.stderr.splitlines()
    seconds = [ln for ln in lines if ln.startswith("  t = ")]
    assert seconds and all(ln.endswith(" m") and "L = " in ln for ln in seconds), lines
    assert max(len(ln) for ln in seconds) > 40
    summary = next(ln for ln in lines if ln.startswith("hub ("))
    assert summary.endswith(" s") and "Newton iterations" in summary
    # every line is one of the known kinds: none is a wrapped continuation
    assert all(ln.startswith(("hub (", "  t = ", "note: nothing was saved")) for ln in lines)


def test_the_csv_header_carries_units(tmp_path):
    sc, table = tmp_path / "short.toml", tmp_path / "run.csv"
    sc.write_text(SHORT.replace("t_end = 0.5", "t_end = 0.05"))
    res = invoke("run", sc, "--csv", table)
    assert res.exit_code == 0, res.output
    with table.open() as fh:
        header = next(csv.reader(fh))
    assert header[:3] == ["time [s]", "length [m]", "length_rate [m/s]"]
    assert "pin_force_x [N]" in header and "root_moment [N m]" in header
    # the names read back; the numbers below the header as before
    names = [csv_name(h) for h in header]
    assert names[:2] == ["time", "length"] and "tip_x" in names
    data = np.loadtxt(table, delimiter=",", skiprows=1)
    assert data.shape == (6, len(header)) and data[-1, 0] == pytest.approx(0.05)
    assert csv_column("ratio", "") == "ratio" and csv_name("ratio") == "ratio"


def test_a_run_without_output_says_it_keeps_no_result_file(tmp_path):
    sc = tmp_path / "short.toml"
    sc.write_text(SHORT.replace("t_end = 0.5", "t_end = 0.05"))
    res = invoke("run", sc)
    assert res.exit_code == 0, res.output
    # the last line, after the summary (an input error stays one line, with no note)
    assert res.stderr.splitlines()[-1] == (
        "note: nothing was saved: run with -o RUN.nc to keep the results (varbeam plot, "
        "animate and resume read it)"
    )
    res = invoke("run", sc, "--csv", tmp_path / "run.csv")
    assert (
        "note: no result file was written, only the CSV table: run with -o RUN.nc"
        in (res.stderr.splitlines()[-1])
    )
    res = invoke("run", sc, "-o", tmp_path / "run.nc")
    assert res.exit_code == 0 and "note:" not in res.stderr
