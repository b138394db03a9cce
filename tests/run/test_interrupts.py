"""An interrupted run keeps every sample up to its last step and resumes exactly.

The signal is sent to this very process from the progress callback (between two
chunks of the time loop); the real-process cases, with signals landing anywhere,
are in tests/presentation/test_cli_interrupts.py, and the compiled loop's own check
inside step halving in tests/integrate/test_interrupt.py.
"""

import os
import signal

import numpy as np
import pytest
import xarray as xr

from tests.helpers import scenario
from varbeam.results.recorder import load_checkpoint, partial_path
from varbeam.run.simulation import resume, simulate, was_interrupted


def open_nc(path):
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


def same_data(a: xr.Dataset, b: xr.Dataset) -> list[str]:
    """Names of the variables that are not bit-identical."""
    return [k for k in b.data_vars if not np.array_equal(a[k].values, b[k].values, equal_nan=True)]


def signal_at(t_signal: float, signum: int = signal.SIGINT):
    """A progress callback that sends ``signum`` to this process once t >= t_signal."""
    sent = []

    def progress(t: float) -> None:
        if t >= t_signal and not sent:
            sent.append(t)
            os.kill(os.getpid(), signum)

    return progress


HOIST = {"solver": {"t_end": 1.0}, "output": {"interval": 0.005}}


@pytest.fixture(scope="module")
def uninterrupted():
    return simulate(scenario("crane-hoist", **HOIST)).dataset


@pytest.mark.parametrize(("signum", "every"), [(signal.SIGINT, 0.5), (signal.SIGTERM, None)])
def test_an_interrupted_run_keeps_every_sample_and_resumes_bit_for_bit(
    tmp_path, uninterrupted, signum, every
):
    """The issue's hole: Ctrl-C at 2.32 s with checkpoints every 0.5 s once saved the
    samples to 2.00 s and resumed from 2.33 s. Now the file ends at the last step, with a
    checkpoint there, with or without --checkpoint-every."""
    out = tmp_path / "run.nc"
    sc = scenario("crane-hoist", **HOIST)
    handlers = [signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)]
    res = simulate(sc, signal_at(0.3, signum), output=out, checkpoint_every=every)
    assert was_interrupted(res) and not res.complete
    assert res.message.startswith(f"interrupted by {signal.Signals(signum).name} at t = ")
    assert [signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)] == handlers
    ds = open_nc(out)
    assert ds.attrs["complete"] == 0 and not partial_path(out).exists()
    t_ck, times = float(ds.attrs["checkpoint_time"]), ds["time"].values
    # every sample up to the checkpoint, which is the last step: no hole
    assert 0.3 <= times[-1] <= t_ck and t_ck - times[-1] < 0.005
    assert np.array_equal(times, uninterrupted["time"].values[: times.size])
    series = [k for k in uninterrupted.data_vars if uninterrupted[k].dims[:1] == ("time",)]
    head = uninterrupted[series].isel(time=slice(0, times.size))
    assert same_data(ds[series], head) == []
    resumed = resume(out)
    assert resumed.complete
    assert same_data(open_nc(out), uninterrupted) == []
    for key in ("steps", "newton_iterations", "rejected_steps", "residual_evaluations"):
        assert open_nc(out).attrs[key] == uninterrupted.attrs[key]


def test_a_resumed_run_stopped_again_resumes_again(tmp_path, uninterrupted):
    """Interrupted, resumed and interrupted again; then crashed during a third part
    before its first checkpoint: its partial file carries the checkpoint it started
    from (it once had none, and the run could not be resumed any more)."""
    out = tmp_path / "run.nc"
    sc = scenario("crane-hoist", **HOIST)
    simulate(sc, signal_at(0.2), output=out, checkpoint_every=0.5)
    second = resume(out, signal_at(0.45))
    assert was_interrupted(second)
    t_ck = float(open_nc(out).attrs["checkpoint_time"])

    def crash(t):
        raise RuntimeError("simulated crash")

    with pytest.raises(RuntimeError):
        resume(out, crash, flush_every=1e-6)
    assert partial_path(out).exists()
    assert float(load_checkpoint(out).state["time"][0]) == t_ck
    assert resume(out).complete
    assert same_data(open_nc(out), uninterrupted) == []


def test_an_interrupt_after_the_time_loop_lets_the_file_be_written(tmp_path, uninterrupted):
    """SIGTERM at the last chunk: the run is complete, written whole, then stopped."""
    out = tmp_path / "run.nc"
    sc = scenario("crane-hoist", **HOIST)
    with pytest.raises(KeyboardInterrupt):
        simulate(sc, signal_at(1.0, signal.SIGTERM), output=out, checkpoint_every=0.5)
    ds = open_nc(out)
    assert ds.attrs["complete"] == 1 and not partial_path(out).exists()
    assert same_data(ds, uninterrupted) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]  # no temporary file
