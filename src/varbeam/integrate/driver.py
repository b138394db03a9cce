"""The integration driver: steps a :class:`~.base.Stepper` and samples its output.

The driver owns everything that is not the method: output times, progress
reporting, the wall-clock measurement of the time loop, and what happens when a
step fails or the user interrupts (the samples computed so far are kept and the
solution is marked incomplete, with the reason).

An interrupt is a flag (:class:`~.interrupt.InterruptFlag`: SIGINT and SIGTERM set
it), checked between chunks; the stepper returns early when it is set or when its
wall budget (``wall_chunk``) is spent, so a chunk of slow steps still comes back to
the driver (progress, the partial file, the flag) after every accepted step, and a
compiled stepper returns within a Newton attempt of a signal. The run then ends at
the last accepted step, every output time up to it sampled: the state there is the
checkpoint a resumed run continues from.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np

from varbeam.integrate.base import IntegratorStats, StepFailure, Stepper, StopIntegration, reached
from varbeam.integrate.interrupt import InterruptFlag

__all__ = ["Observer", "RawSolution", "integrate"]


@dataclass
class RawSolution:
    """States sampled at the output times, before any post-processing.

    Attributes
    ----------
    time : ndarray, shape (k,)
        Output times reached (s).
    q, v, a : ndarray, shape (k, n_coordinates)
        Coordinates, velocities, accelerations.
    lam : ndarray, shape (k, n_multipliers)
        Lagrange multipliers (support reactions with the sign of C_q^T lambda).
    complete : bool
        Whether the requested end time was reached.
    message : str
        Why the integration stopped.
    stats : IntegratorStats
        Step statistics.
    wall_time : float
        Wall-clock time of the time loop only (s).
    settings : dict
        The stepper's settings.
    residual_evaluations, jacobian_evaluations : int
        System evaluations made by the time loop.
    resumable : bool
        False when a check refused a sample (the stepper's state is then past the last
        sample kept, outside the model's range: nothing to continue from).
    """

    time: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    lam: np.ndarray
    complete: bool
    message: str
    stats: IntegratorStats
    wall_time: float
    settings: dict = field(default_factory=dict)
    residual_evaluations: int = 0
    jacobian_evaluations: int = 0
    resumable: bool = True

    def head(self, t_max: float) -> RawSolution:
        """The samples at times <= t_max (the part before a checkpoint)."""
        keep = self.time <= t_max + 1e-12
        return replace(
            self,
            time=self.time[keep],
            q=self.q[keep],
            v=self.v[keep],
            a=self.a[keep],
            lam=self.lam[keep],
        )

    def extended(self, later: RawSolution) -> RawSolution:
        """This part followed by ``later`` (the continuation after a resume)."""
        return replace(
            later,
            time=np.concatenate([self.time, later.time]),
            q=np.concatenate([self.q, later.q]),
            v=np.concatenate([self.v, later.v]),
            a=np.concatenate([self.a, later.a]),
            lam=np.concatenate([self.lam, later.lam]),
            wall_time=self.wall_time + later.wall_time,
            residual_evaluations=self.residual_evaluations + later.residual_evaluations,
            jacobian_evaluations=self.jacobian_evaluations + later.jacobian_evaluations,
        )


class Observer(Protocol):
    """Something that watches the integration between chunks (recorder, guards).

    ``next_stop`` names a time at which the driver must return to Python (a
    checkpoint), ``after_chunk`` sees the stepper and the samples of the chunk
    just taken; it may raise :class:`~.base.StopIntegration` to end the run.

    An observer may also have ``check(times, samples) -> (index, reason) | None``:
    the driver calls it with every batch of new samples (also those a failed step
    left) before anything else sees them; an index ends the run there, keeping only
    the samples before it, so the stop depends on the samples, not on the chunks.
    """

    def next_stop(self, t: float) -> float | None: ...

    def after_chunk(
        self, stepper: Stepper, times: np.ndarray, samples: list[tuple[np.ndarray, ...]]
    ) -> None: ...


class _Rejected(Exception):
    """Samples an observer's check refused: keep ``keep`` of them, stop with ``reason``."""

    def __init__(self, keep: int, reason: str):
        super().__init__(reason)
        self.keep = keep


def _screen(observers: Sequence[Observer], times: np.ndarray, samples: list) -> None:
    """Raise :class:`_Rejected` at the first sample an observer's ``check`` refuses."""
    first: tuple[int, str] | None = None
    for obs in observers:
        check = getattr(obs, "check", None)
        found = check(times, samples) if check is not None else None
        if found is not None and (first is None or found[0] < first[0]):
            first = found
    if first is not None:
        raise _Rejected(*first)


def _kept(reason: str, times: np.ndarray, count: int) -> str:
    """``reason`` with the time of the last sample kept."""
    if count == 0:
        return f"{reason}; no sample kept"
    return f"{reason}; results kept up to t = {times[count - 1]:.6g} s"


def integrate(
    stepper: Stepper,
    t_end: float,
    output_times: np.ndarray,
    progress: Callable[[float], None] | None = None,
    chunk: float | None = None,
    observers: Sequence[Observer] = (),
    previous: RawSolution | None = None,
    wall_chunk: float = 0.1,
    interrupt: InterruptFlag | None = None,
) -> RawSolution:
    """Advance ``stepper`` to ``t_end`` and sample the state at ``output_times``.

    Parameters
    ----------
    stepper : Stepper
        The stepper, holding the state to start from.
    t_end : float
        End time (s).
    output_times : ndarray
        Increasing sample times (s); those not after the current time are sampled
        from the current state (only when ``previous`` is None).
    progress : callable, optional
        Called with the current time (s) after every chunk.
    chunk : float, optional
        Simulated time (s) between returns to Python. By default it adapts so that a
        chunk takes about ``wall_chunk`` seconds of wall time (progress, Ctrl-C and
        observers stay responsive, and fast runs pay almost no per-call overhead).
    observers : sequence of Observer
        Called after every chunk (see :class:`Observer`).
    previous : RawSolution, optional
        Samples already computed by an earlier, interrupted part of this run
        (resume): they are prepended, and their wall time added.
    wall_chunk : float
        Target wall time of a chunk (s) for the adaptive chunk, and the wall budget
        of one call of the stepper (it returns after the first step past it).
    interrupt : InterruptFlag, optional
        An active flag: once set (SIGINT, SIGTERM) the run ends at the last accepted
        step with ``message`` "interrupted by SIG... at t = ... s", and a
        KeyboardInterrupt (a second signal) propagates. Without one, a
        KeyboardInterrupt ends the run the same way, if it did not land where the
        samples of a chunk were lost (then the solution is not ``resumable``).

    Returns
    -------
    RawSolution
        Samples up to the last time reached; ``complete`` is False if a step
        failed, the state became non-finite, an observer stopped the run or the
        user interrupted it (``message`` then starts with "interrupted").
    """
    system = stepper.system
    stats0 = stepper.stats
    out_t = np.asarray(output_times, dtype=float)
    samples: list[tuple[np.ndarray, ...]] = []
    k = 0
    complete, message = True, f"reached t_end = {t_end:g} s"
    resumable = True  # False once a check refused a sample: the state is past the results
    if previous is None:
        first: list[tuple[np.ndarray, ...]] = []
        while k < out_t.size and out_t[k] <= stepper.t + 1e-12:
            first.append((stepper.q.copy(), stepper.v.copy(), stepper.a.copy(), stepper.lam.copy()))
            k += 1
        try:
            _screen(observers, out_t[:k], first)
        except _Rejected as exc:
            first, k = first[: exc.keep], exc.keep
            complete, message, resumable = False, _kept(str(exc), out_t, k), False
        samples.extend(first)
        for obs in observers:
            obs.after_chunk(stepper, out_t[:k], list(samples))
    else:
        out_t = out_t[out_t > stepper.t + 1e-12]
    adaptive_chunk = chunk is None
    span = max(t_end - stepper.t, 1e-9)
    chunk = span / 200.0 if chunk is None else chunk
    wall = 0.0
    # a call that takes no step: it loads or compiles the compiled loop outside the
    # timed region, so that wall_time is the time loop alone even on a first run
    stepper.advance(stepper.t, t_end, out_t[:0])
    try:
        while complete and not reached(stepper.t, t_end):
            if interrupt is not None and interrupt.is_set:
                complete = False
                message = f"interrupted by {interrupt.name} at t = {stepper.t:.6g} s"
                break
            t_stop = min(t_end, stepper.t + chunk)
            for obs in observers:
                stop = obs.next_stop(stepper.t)
                if stop is not None and not reached(stepper.t, stop):
                    t_stop = min(t_stop, stop)
            k0 = k
            tic = _time.perf_counter()
            try:
                got = stepper.advance(t_stop, t_end, out_t[k:], wall_chunk, interrupt)
            finally:
                elapsed = _time.perf_counter() - tic
                wall += elapsed  # the time loop only: observers and progress are not counted
            try:
                _screen(observers, out_t[k:], got)
            except _Rejected as exc:
                samples.extend(got[: exc.keep])
                k += exc.keep
                raise
            samples.extend(got)
            k += len(got)
            for obs in observers:
                obs.after_chunk(stepper, out_t[k0:k], got)
            if progress is not None:
                progress(stepper.t)
            if adaptive_chunk:
                if elapsed < 0.5 * wall_chunk:
                    chunk = min(2.0 * chunk, span)
                elif elapsed > 2.0 * wall_chunk:
                    chunk = max(0.5 * chunk, span * 1e-6)
    except _Rejected as exc:
        complete, message, resumable = False, _kept(str(exc), out_t, k), False
    except (StepFailure, StopIntegration) as exc:
        got = getattr(exc, "samples", [])
        complete, message = False, str(exc)
        try:
            # a sample before the failure may already be out of range: that is the stop
            _screen(observers, out_t[k:], got)
        except _Rejected as rejected:
            got = got[: rejected.keep]
            message, resumable = _kept(str(rejected), out_t, k + rejected.keep), False
        samples.extend(got)
        k += len(got)
    except KeyboardInterrupt:
        if interrupt is not None and interrupt.active:
            raise  # a second signal: abort at once (the partial file is what is left)
        complete, message = False, f"interrupted at t = {stepper.t:.6g} s"
        # it may land after a call of the stepper and before its samples were kept:
        # the state is then past the samples, and there is nothing to continue from
        resumable = not (k < out_t.size and out_t[k] <= stepper.t + 1e-12)
    nq, nc = system.n_coordinates, system.n_multipliers
    times = out_t[: len(samples)]
    if samples:
        q, v, a, lam = (np.array([s[i] for s in samples]) for i in range(4))
    else:
        q = v = a = np.zeros((0, nq))
        lam = np.zeros((0, nc))
    raw = RawSolution(
        time=np.array(times),
        q=q,
        v=v,
        a=a,
        lam=lam,
        complete=complete,
        message=message,
        stats=stepper.stats,
        wall_time=wall,
        settings=stepper.settings,
        residual_evaluations=stepper.stats.residual_evaluations - stats0.residual_evaluations,
        jacobian_evaluations=stepper.stats.jacobian_evaluations - stats0.jacobian_evaluations,
        resumable=resumable,
    )
    return raw if previous is None else previous.extended(raw)
