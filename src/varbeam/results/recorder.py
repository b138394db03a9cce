"""Writing results while the run goes, checkpoints, and resuming a killed run.

During a run with an output file ``RUN.nc`` the :class:`RunRecorder` keeps a
*partial* file ``RUN.nc.partial`` up to date: every ``flush_every`` seconds of wall
time and at every checkpoint it rewrites it atomically (temporary file, then
rename), so a crash or ``kill -9`` leaves a readable NetCDF file with everything
up to the last flush, marked ``complete = 0`` (Ctrl-C and SIGTERM do better: the
run writes its final file, with every sample up to its last step and a checkpoint
there, see :mod:`varbeam.integrate.interrupt`). A checkpoint adds the
full integrator state, from which :func:`load_checkpoint` and
:func:`varbeam.run.simulation.resume` continue the run; the resumed outputs hold the
whole run from t = 0 and equal an uninterrupted run's bit for bit (the state is
stored exactly and the step sequence does not depend on where the run stopped).

At the end the final file is written atomically under its own name and the
partial file removed: no half-written result ever has the final name.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from varbeam.assembly.system import AssembledSystem
from varbeam.integrate.base import reached
from varbeam.integrate.driver import RawSolution
from varbeam.results.result import SimulationResult, _atomic_write, compute_series

__all__ = ["Checkpoint", "RunRecorder", "load_checkpoint", "partial_path", "write_result"]

CHECKPOINT_PREFIX = "checkpoint_"


def partial_path(path: str | Path) -> Path:
    """Where the in-progress file of the output ``path`` lives."""
    path = Path(path)
    return path.with_name(path.name + ".partial")


def checkpoint_of(stepper, wall_time: float) -> dict[str, np.ndarray]:
    """The stepper's state with the time it holds (s) and the wall time so far (s)."""
    return {
        **stepper.state_dict(),
        "time": np.array([stepper.t]),
        "wall": np.array([wall_time]),
    }


def _checkpoint_variables(state: dict[str, np.ndarray]) -> dict[str, xr.Variable]:
    return {
        f"{CHECKPOINT_PREFIX}{k}": xr.Variable((f"{CHECKPOINT_PREFIX}{k}_index",), np.asarray(v))
        for k, v in state.items()
    }


def write_result(
    result: SimulationResult,
    path: str | Path,
    checkpoint: dict[str, np.ndarray] | None = None,
) -> Path:
    """Write a result (it holds the sampled states) atomically, with a checkpoint if given."""
    ds = result.dataset
    if checkpoint is not None:
        ds = ds.assign(_checkpoint_variables(checkpoint))
        ds.attrs["checkpoint_time"] = float(checkpoint["time"][0])
    return _atomic_write(Path(path), lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))


@dataclass
class Checkpoint:
    """What a result file holds for resuming (see :func:`load_checkpoint`)."""

    scenario_toml: str
    state: dict[str, np.ndarray]
    raw: RawSolution
    attrs: dict


class RunRecorder:
    """An :class:`~varbeam.integrate.Observer` that keeps the partial file up to date.

    Parameters
    ----------
    path : Path
        The final output file; the partial file is :func:`partial_path` of it.
    system : AssembledSystem
        The system being integrated.
    make_result : callable
        (raw, series) -> SimulationResult: post-processes samples into a result
        with the run's snapshots and provenance.
    flush_every : float
        Wall-clock seconds between rewrites of the partial file.
    checkpoint_every : float or None
        Simulated seconds between checkpoints of the integrator state.
    previous : RawSolution, optional
        Samples of an earlier part of the run (resume).
    t_start : float
        The time the stepper starts from (s).
    checkpoint : dict, optional
        The checkpoint a resumed run starts from: the partial file carries it until
        the next one, so that the run can be resumed again from its start whenever
        it stops.
    """

    def __init__(
        self,
        path: str | Path,
        system: AssembledSystem,
        make_result,
        flush_every: float = 5.0,
        checkpoint_every: float | None = None,
        previous: RawSolution | None = None,
        t_start: float = 0.0,
        checkpoint: dict[str, np.ndarray] | None = None,
    ):
        self.path = Path(path)
        self.partial = partial_path(path)
        self.system = system
        self.make_result = make_result
        self.flush_every = flush_every
        self.checkpoint_every = checkpoint_every
        nq, nc = system.n_coordinates, system.n_multipliers
        self._times: list[float] = []
        self._samples: list[tuple[np.ndarray, ...]] = []
        self._series: dict[str, list[np.ndarray]] = {}
        self._done = 0  # samples whose series are computed
        self._series_times = np.zeros(0)
        self._previous = previous
        if previous is not None:
            self._times = list(previous.time)
            self._samples = [
                (previous.q[i], previous.v[i], previous.a[i], previous.lam[i])
                for i in range(previous.time.size)
            ]
        self._empty = (np.zeros((0, nq)), np.zeros((0, nc)))
        self._last_flush = _time.perf_counter()
        self._wall_start = _time.perf_counter()
        self._wall_before = 0.0 if previous is None else previous.wall_time
        self.checkpoint: dict[str, np.ndarray] | None = checkpoint
        self._next_checkpoint = (
            None if checkpoint_every is None else self._checkpoint_after(t_start)
        )

    def _checkpoint_after(self, t: float) -> float:
        """The first multiple of the interval that time ``t`` (s) has not reached.

        Multiples, not an accumulated sum, and the steppers' own ``reached``
        criterion: a checkpoint the stepper counts as reached is never waited for.
        """
        index = np.floor(t / self.checkpoint_every)
        while reached(t, self.checkpoint_every * index):
            index += 1.0
        return float(self.checkpoint_every * index)

    # -- Observer ------------------------------------------------------------
    def next_stop(self, t: float) -> float | None:
        return self._next_checkpoint

    def after_chunk(self, stepper, times: np.ndarray, samples) -> None:
        self._times.extend(float(x) for x in times)
        self._samples.extend(samples)
        due = self._next_checkpoint is not None and reached(stepper.t, self._next_checkpoint)
        if due:
            elapsed = _time.perf_counter() - self._wall_start + self._wall_before
            self.checkpoint = checkpoint_of(stepper, elapsed)
            self._next_checkpoint = self._checkpoint_after(stepper.t)
        if due or _time.perf_counter() - self._last_flush >= self.flush_every:
            self.flush(stepper)

    # -- files -------------------------------------------------------------------
    def raw(self, stepper=None) -> RawSolution:
        """The samples recorded so far as a RawSolution (statistics from ``stepper``)."""
        nq, nc = self.system.n_coordinates, self.system.n_multipliers
        if self._samples:
            q, v, a, lam = (np.array([s[i] for s in self._samples]) for i in range(4))
        else:
            q = v = a = np.zeros((0, nq))
            lam = np.zeros((0, nc))
        from varbeam.integrate.base import IntegratorStats

        stats = stepper.stats if stepper is not None else IntegratorStats()
        return RawSolution(
            time=np.array(self._times),
            q=q,
            v=v,
            a=a,
            lam=lam,
            complete=False,
            message="running (partial file)",
            stats=stats,
            wall_time=0.0,
            settings=stepper.settings if stepper is not None else {},
        )

    def series(self, raw: RawSolution) -> dict[str, np.ndarray]:
        """Time series of all samples, computing only those not done yet."""
        n = raw.time.size
        if self._done and not np.array_equal(raw.time[: self._done], self._series_times):
            self._series, self._done = {}, 0  # not the samples cached: start again
        if n > self._done:
            new = compute_series(
                self.system,
                raw.time[self._done :],
                raw.q[self._done :],
                raw.v[self._done :],
                raw.a[self._done :],
                raw.lam[self._done :],
            )
            for k, val in new.items():
                self._series.setdefault(k, []).append(val)
            self._done = n
            self._series_times = raw.time[:n].copy()
        return {k: np.concatenate(v) if v else np.zeros(0) for k, v in self._series.items()}

    def flush(self, stepper) -> None:
        """Rewrite the partial file (atomically) with everything recorded so far."""
        raw = self.raw(stepper)
        result = self.make_result(raw, self.series(raw))
        write_result(result, self.partial, self.checkpoint)
        self._last_flush = _time.perf_counter()

    def finish(self, result: SimulationResult, raw: RawSolution, stepper) -> Path:
        """Write the final file; an incomplete run keeps a checkpoint of its last state
        (not one stopped for leaving the model's range: nothing to continue there)."""
        checkpoint = None
        if not result.complete and raw.resumable:
            try:
                checkpoint = checkpoint_of(stepper, raw.wall_time)
            except NotImplementedError:  # a method without a state to store (Radau)
                checkpoint = None
        path = write_result(result, self.path, checkpoint)
        if self.partial.exists():
            self.partial.unlink()
        return path


def read_result_dataset(source: Path) -> xr.Dataset:
    """The whole Dataset of a result file, loaded; one-line ValueError if it is not NetCDF."""
    try:
        with xr.open_dataset(source, engine="h5netcdf") as ds:
            return ds.load()
    except (OSError, ValueError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(f"{source}: not a NetCDF result file ({reason})") from None


def load_checkpoint(path: str | Path) -> Checkpoint:
    """Read the checkpoint of a partial or incomplete result file.

    Parameters
    ----------
    path : Path
        ``RUN.nc`` (its ``RUN.nc.partial`` is preferred when it exists) or the
        partial file itself.

    Raises
    ------
    FileNotFoundError, ValueError
        With a one-line message when there is nothing to resume.
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path}: is a directory, not a result file")
    candidates = [partial_path(path), path] if not path.name.endswith(".partial") else [path]
    source = next((p for p in candidates if p.is_file()), None)
    if source is None:
        raise FileNotFoundError(f"{path}: no such result file (nor {candidates[0].name})")
    ds = read_result_dataset(source)
    if "scenario" not in ds.attrs or "generalized_coordinates" not in ds:
        raise ValueError(f"{source}: not a varbeam result file (no stored scenario or states)")
    if int(ds.attrs.get("complete", 0)) == 1:
        raise ValueError(f"{source}: the run is complete, there is nothing to resume")
    if "checkpoint_time" not in ds.attrs:
        every = float(ds.attrs.get("checkpoint_every_s", 0.0))
        reached_t = float(ds["time"].values[-1]) if ds.sizes.get("time", 0) else 0.0
        if every > 0.0:
            raise ValueError(
                f"{source}: the run stopped at t = {reached_t:g} s, before its first "
                f"checkpoint (every {every:g} s): nothing to resume, run it again"
            )
        raise ValueError(
            f"{source}: no checkpoint in this file (run with --checkpoint-every to make them)"
        )
    state = {
        name.removeprefix(CHECKPOINT_PREFIX): ds[name].values
        for name in ds.data_vars
        if name.startswith(CHECKPOINT_PREFIX)
    }
    t_ck = float(ds.attrs["checkpoint_time"])
    from varbeam.integrate.base import IntegratorStats

    raw = RawSolution(
        time=ds["time"].values,
        q=ds["generalized_coordinates"].values,
        v=ds["generalized_velocities"].values,
        a=ds["generalized_accelerations"].values,
        lam=ds["multipliers"].values,
        complete=False,
        message="",
        stats=IntegratorStats(),
        wall_time=float(state["wall"][0]) if "wall" in state else 0.0,
    ).head(t_ck)
    return Checkpoint(str(ds.attrs["scenario"]), state, raw, dict(ds.attrs))
