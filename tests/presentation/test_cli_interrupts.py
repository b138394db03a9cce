"""Interrupting a real ``varbeam run``: SIGINT and SIGTERM at several moments, during
the time loop and during the final write, one signal or two; each run is then resumed
and compared sample by sample, bit for bit, with an uninterrupted run.

The signal is sent when a file appears, not after a fixed delay: when the partial
file first holds a given time (mid-run), or when the final file's temporary file
appears (the final write), then after a short extra delay, so that the cases land at
different points of the work whatever the machine's speed. The process is a child
(``python -m varbeam``, this checkout's sources on its PYTHONPATH) because only a
real process receives real signals at arbitrary points.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import varbeam
from varbeam.presentation.cli import EXIT_INTERRUPTED
from varbeam.results.recorder import partial_path
from varbeam.run.simulation import resume, simulate
from varbeam.scenario import parse_scenario

#: The hoisted crane hook on 20 elements, 2 s of it in 40,000 steps: a second of time
#: loop on a quiet machine (more on a busy one), so that a signal sent once the partial
#: file holds 0.25 s lands in the loop, in a partial file's write or in the final write.
SCENARIO = """
name = "hoist-short"
[beam]
length = 5.0
density = 7850.0
youngs_modulus = 2.1e11
radius = 0.005
strain = "quadratic"
rayleigh_stiffness = 1.0e-4
[length_profile]
kind = "smooth_ramp"
target_length = 1.0
duration = 8.0
[support]
kind = "pin"
[initial]
theta = -1.3962634015954636
[mesh]
elements = 20
[loads]
tip_mass = 200.0
[solver]
t_end = 2.0
step = 5.0e-5
[output]
interval = 0.005
snapshots = [0.0, 1.0, 2.0]
"""

SRC = str(Path(varbeam.__file__).resolve().parents[1])


@pytest.fixture(scope="module")
def uninterrupted() -> xr.Dataset:
    return simulate(parse_scenario(SCENARIO)).dataset


def open_nc(path: Path) -> xr.Dataset:
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


def last_time(path: Path) -> float:
    try:
        ds = open_nc(path)
    except (OSError, ValueError):  # renamed into place while we opened it
        return -1.0
    return float(ds["time"].values[-1]) if ds.sizes["time"] else 0.0


def final_temporaries(out: Path) -> list[Path]:
    """The final file's temporary files (``.run.nc.XXXX.tmp``), not the partial file's."""
    partial = f".{partial_path(out).name}."
    return [p for p in out.parent.glob(f".{out.name}.*.tmp") if not p.name.startswith(partial)]


def interrupt(
    tmp_path: Path, signals: tuple[int, ...], when: str, delay: float, checkpoints: bool
) -> tuple[subprocess.CompletedProcess, Path]:
    """Run the scenario in a child, send ``signals`` (5 ms apart) once ``when`` happens
    ("mid-run": the partial file holds t >= 0.25 s; "final write": the final file's
    temporary file exists), ``delay`` s later."""
    toml = tmp_path / "hoist.toml"
    toml.write_text(SCENARIO)
    out = tmp_path / "run.nc"
    cmd = [sys.executable, "-m", "varbeam", "run", str(toml), "-o", str(out)]
    cmd += ["--flush-every", "0.2"] + (["--checkpoint-every", "0.25"] if checkpoints else [])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([SRC, os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    partial = partial_path(out)
    deadline = time.monotonic() + 300
    try:
        while proc.poll() is None and time.monotonic() < deadline:
            if when == "mid-run":
                happened = partial.exists() and last_time(partial) >= 0.25
            else:
                happened = bool(final_temporaries(out))
            if happened:
                time.sleep(delay)
                for k, signum in enumerate(signals):
                    if k:
                        time.sleep(0.005)
                    proc.send_signal(signum)
                break
            time.sleep(0.002)
        assert proc.poll() is None or when == "final write", "the run ended before the signal"
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    return subprocess.CompletedProcess(cmd, proc.returncode, stdout, stderr), out


def assert_same_run(path: Path, reference: xr.Dataset) -> None:
    ds = open_nc(path)
    assert ds.attrs["complete"] == 1
    assert ds.sizes["time"] == reference.sizes["time"]
    different = [
        k
        for k in reference.data_vars
        if not np.array_equal(ds[k].values, reference[k].values, equal_nan=True)
    ]
    assert different == []
    for key in ("steps", "newton_iterations", "rejected_steps", "residual_evaluations"):
        assert ds.attrs[key] == reference.attrs[key], key


def check_and_resume(done, out: Path, reference: xr.Dataset, checkpoints: bool) -> str:
    """What the interrupted run left is sound; resumed, it is the uninterrupted run.
    Returns how it ended: "in the loop", "after the loop" or "at once"."""
    last = done.stderr.strip().splitlines()[-1] if done.stderr.strip() else ""
    assert "Traceback" not in done.stderr, done.stderr
    assert final_temporaries(out) == [], "a temporary file was left behind"
    partial = partial_path(out)
    ds = open_nc(out) if out.exists() else None  # never a broken file under the final name
    if ds is not None and (ds.attrs["complete"] == 1 or not partial.exists()):
        if ds.attrs["complete"] == 1:  # the signal came after the time loop
            assert done.returncode in (EXIT_INTERRUPTED, -signal.SIGTERM), done.stderr
            if done.returncode == EXIT_INTERRUPTED:
                assert last.startswith("interrupted:") and "nothing to resume" in last, last
            assert_same_run(out, reference)
            return "after the loop"
        # the signal came in the loop: every sample up to the last step and a checkpoint
        assert done.returncode == EXIT_INTERRUPTED, done.stderr
        assert last.startswith("interrupted: by SIG"), last
        assert f"continue with: varbeam resume {out}" in last, last
        t_ck = float(ds.attrs["checkpoint_time"])
        times = ds["time"].values
        assert times[-1] <= t_ck + 1e-12 and t_ck - times[-1] < 0.005 + 1e-9  # no hole
        assert np.array_equal(times, reference["time"].values[: times.size])
        ended = "in the loop"
    else:
        # a second signal stopped it at once: the partial file is what is left
        assert partial.exists()
        assert done.returncode == EXIT_INTERRUPTED, done.stderr
        assert last.startswith("interrupted:") and str(partial) in last, last
        ended = "at once"
    if not checkpoints and ended == "at once":
        return ended
    result = resume(out)
    assert result.complete and not partial.exists() and final_temporaries(out) == []
    assert_same_run(out, reference)
    return ended


def test_sigint_mid_run_keeps_every_sample_and_resumes_exactly(tmp_path, uninterrupted):
    done, out = interrupt(tmp_path, (signal.SIGINT,), "mid-run", 0.0, checkpoints=True)
    assert check_and_resume(done, out, uninterrupted, True) == "in the loop"


@pytest.mark.slow
@pytest.mark.parametrize(
    ("signum", "delay", "checkpoints"),
    [
        (signal.SIGINT, 0.03, True),
        (signal.SIGINT, 0.11, True),
        (signal.SIGTERM, 0.0, False),
        (signal.SIGTERM, 0.07, False),
        (signal.SIGTERM, 0.13, True),
    ],
)
def test_a_signal_mid_run_keeps_every_sample(tmp_path, uninterrupted, signum, delay, checkpoints):
    done, out = interrupt(tmp_path, (signum,), "mid-run", delay, checkpoints)
    assert check_and_resume(done, out, uninterrupted, checkpoints) == "in the loop"


@pytest.mark.slow
@pytest.mark.parametrize(
    ("signum", "delay"),
    [(signal.SIGINT, 0.0), (signal.SIGINT, 0.01), (signal.SIGTERM, 0.0), (signal.SIGTERM, 0.03)],
)
def test_a_signal_during_the_final_write_lets_it_finish(tmp_path, uninterrupted, signum, delay):
    done, out = interrupt(tmp_path, (signum,), "final write", delay, checkpoints=True)
    assert check_and_resume(done, out, uninterrupted, True) == "after the loop"


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_two_signals_during_the_final_write_leave_no_broken_file(tmp_path, uninterrupted, signum):
    """The second signal stops the write at once: no temporary file, no broken final
    file, and the partial file (or, had the write finished, the final file) resumes."""
    done, out = interrupt(tmp_path, (signum, signum), "final write", 0.0, checkpoints=True)
    check_and_resume(done, out, uninterrupted, True)


def test_the_line_says_what_the_files_keep(tmp_path):
    from tests.helpers import scenario
    from varbeam.presentation.cli.interrupted import kept_on_disk

    assert kept_on_disk(None).startswith("nothing was saved (no --output)")
    out = tmp_path / "run.nc"
    assert kept_on_disk(out) == f"nothing was saved in {out} yet"

    def crash(t):
        raise RuntimeError("simulated crash")

    with pytest.raises(RuntimeError):
        simulate(scenario(solver={"t_end": 0.2}), crash, output=out, flush_every=1e-6)
    assert kept_on_disk(out).startswith(f"{partial_path(out)} keeps ")
    assert kept_on_disk(out).endswith(
        "and no checkpoint; run it again with --checkpoint-every T to be able to resume"
    )
    partial_path(out).unlink()
    simulate(scenario(solver={"t_end": 0.2}), output=out)
    assert kept_on_disk(out) == (
        f"{out} holds the whole run (21 samples, t = 0 to 0.2 s); nothing to resume"
    )
