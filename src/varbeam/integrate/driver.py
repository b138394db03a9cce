"""The integration driver: steps a :class:`~.base.Stepper` and samples its output.

The driver owns everything that is not the method: output times, progress
reporting, the wall-clock measurement of the time loop, and what happens when a
step fails or the user interrupts (the samples computed so far are kept and the
solution is marked incomplete, with the reason).
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .base import IntegratorStats, StepFailure, Stepper

__all__ = ["RawSolution", "integrate"]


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


def integrate(
    stepper: Stepper,
    t_end: float,
    output_times: np.ndarray,
    progress: Callable[[float], None] | None = None,
    chunk: float | None = None,
) -> RawSolution:
    """Advance ``stepper`` to ``t_end`` and sample the state at ``output_times``.

    Parameters
    ----------
    stepper : Stepper
        A freshly constructed stepper (its state is the initial state).
    t_end : float
        End time (s).
    output_times : ndarray
        Increasing sample times within [stepper.t, t_end] (s).
    progress : callable, optional
        Called with the current time (s) every ``chunk`` of simulated time.
    chunk : float, optional
        Simulated time (s) between returns to Python (default: 1/200 of the run).

    Returns
    -------
    RawSolution
        Samples up to the last time reached; ``complete`` is False if a step
        failed, the state became non-finite or the run was interrupted.
    """
    system = stepper.system
    counter0 = (system.counter.residuals, system.counter.jacobians)
    out_t = np.asarray(output_times, dtype=float)
    samples: list[tuple[np.ndarray, ...]] = []
    k = 0
    while k < out_t.size and out_t[k] <= stepper.t + 1e-12:
        samples.append((stepper.q.copy(), stepper.v.copy(), stepper.a.copy(), stepper.lam.copy()))
        k += 1
    complete, message = True, f"reached t_end = {t_end:g} s"
    # return to Python every `chunk` seconds of simulated time: progress, Ctrl-C
    chunk = chunk if chunk is not None else max((t_end - stepper.t) / 200.0, 1e-9)
    start = _time.perf_counter()
    try:
        while stepper.t < t_end - 1e-12 * max(1.0, abs(t_end)):
            t_stop = min(t_end, stepper.t + chunk)
            got = stepper.advance(t_stop, t_end, out_t[k:])
            samples.extend(got)
            k += len(got)
            if progress is not None:
                progress(stepper.t)
    except StepFailure as exc:
        got = getattr(exc, "samples", [])
        samples.extend(got)
        k += len(got)
        complete, message = False, str(exc)
    except KeyboardInterrupt:
        complete, message = False, f"interrupted by the user at t = {stepper.t:.6g} s"
    wall = _time.perf_counter() - start
    nq, nc = system.n_coordinates, system.n_multipliers
    times = out_t[: len(samples)]
    if samples:
        q, v, a, lam = (np.array([s[i] for s in samples]) for i in range(4))
    else:
        q = v = a = np.zeros((0, nq))
        lam = np.zeros((0, nc))
    return RawSolution(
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
        residual_evaluations=system.counter.residuals - counter0[0],
        jacobian_evaluations=system.counter.jacobians - counter0[1],
    )
