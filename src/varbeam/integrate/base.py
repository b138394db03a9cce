"""The stepper contract shared by every time integrator.

A :class:`Stepper` advances the state of an
:class:`~varbeam.assembly.system.AssembledSystem` one accepted step at a time:

* after construction, ``t, q, v, a, lam`` hold a consistent initial state
  (coordinates, velocities, accelerations, multipliers) and ``status`` is
  ``"running"``;
* :meth:`Stepper.step` (not to be overridden) takes one accepted step that ends at
  or before ``t_limit`` through the method's ``_step_impl``; internal rejections
  (error test, Newton failure) are retried with a smaller step and counted; when no
  step can be taken it sets ``status = "failed"``, raises :class:`StepFailure` and
  leaves the last accepted state untouched;
* :meth:`Stepper.interpolate` evaluates the state anywhere within the last step;
* :meth:`Stepper.advance` takes steps until a time is passed and returns the
  samples at requested times on the way (a compiled method overrides it to run many
  steps per call, with the same result); it also returns early, at an accepted
  step, once its wall budget is spent or an interrupt flag is set
  (:mod:`.interrupt`), which changes where a call ends, never the steps;
* :attr:`Stepper.stats` counts steps, rejections, Newton iterations and the
  residual and Jacobian evaluations: the counters belong to the stepper.

The design follows SciPy's ``integrate._ivp.OdeSolver``: one abstract stepper,
one method per module, and a driver (:mod:`.driver`) that owns output and
bookkeeping.
"""

from __future__ import annotations

import math
import time
from abc import ABC, abstractmethod
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np

from varbeam.assembly.system import AssembledSystem

if TYPE_CHECKING:
    from varbeam.integrate.interrupt import InterruptFlag

__all__ = ["IntegratorStats", "StepFailure", "Stepper", "StopIntegration", "reached"]

# Relative tolerance on times: a fixed step accumulates t += h, so after N steps t
# is off its nominal grid by about N * eps * t. Every "have we got there" test (the
# steppers, the driver, checkpoints) uses this one criterion; two different ones
# once left the driver waiting forever for a checkpoint the stepper had reached.
TIME_TOLERANCE = 1e-12


def reached(t: float, target: float) -> bool:
    """True when time ``t`` (s) is at or past ``target`` (s) up to step round-off."""
    return t >= target - TIME_TOLERANCE * max(1.0, abs(target))


class StepFailure(RuntimeError):
    """No step could be taken from the current state (message says why)."""


class StopIntegration(RuntimeError):
    """An observer ended the run (for instance a divergence guard); message says why."""


@dataclass
class IntegratorStats:
    """Cost statistics of one integration."""

    steps: int = 0
    rejected_steps: int = 0
    newton_iterations: int = 0
    newton_failures: int = 0
    factorizations: int = 0
    residual_evaluations: int = 0
    jacobian_evaluations: int = 0
    smallest_step: float = float("inf")
    largest_step: float = 0.0

    def record_step(self, h: float) -> None:
        self.steps += 1
        self.smallest_step = min(self.smallest_step, h)
        self.largest_step = max(self.largest_step, h)

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


Sample = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


class Stepper(ABC):
    """One-step integrator of an index-3 constrained mechanical system.

    Subclasses set up a consistent initial state in ``__init__`` and implement
    ``t, q, v, a, lam`` (the current state), ``stats``, :meth:`_step_impl` and
    :meth:`interpolate`.

    Parameters
    ----------
    system : AssembledSystem
        The equations to integrate.
    """

    name: str = "abstract"

    def __init__(self, system: AssembledSystem):
        self.system = system
        self.status = "running"

    # the current state (s, m or rad and their rates, multipliers)
    t: float
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    lam: np.ndarray
    t_previous: float

    @property
    @abstractmethod
    def stats(self) -> IntegratorStats:
        """Steps, rejections, iterations and evaluations so far."""

    @abstractmethod
    def _step_impl(self, t_limit: float) -> None:
        """Take one accepted step ending at or before ``t_limit``; raise StepFailure if none."""

    @abstractmethod
    def interpolate(self, t: float) -> Sample:
        """(q, qdot, qddot, lambda) at ``t`` in [t_previous, t]."""

    def step(self, t_limit: float) -> None:
        """Take one accepted step ending at or before ``t_limit`` (s)."""
        if self.status != "running":
            raise StepFailure(f"the stepper has {self.status} at t = {self.t:.6g} s")
        try:
            self._step_impl(t_limit)
        except StepFailure:
            self.status = "failed"
            raise

    def advance(
        self,
        t_stop: float,
        t_end: float,
        sample_times: np.ndarray,
        wall_budget: float = math.inf,
        interrupt: InterruptFlag | None = None,
    ) -> list[Sample]:
        """Take steps until ``self.t >= t_stop`` without passing ``t_end``.

        Parameters
        ----------
        t_stop : float
            Return after the first accepted step that reaches this time (s).
        t_end : float
            No step goes beyond this time (s).
        sample_times : ndarray
            Increasing times (s) > the current time; the state is sampled at every
            one of them that the steps pass.
        wall_budget : float
            Also return after the first accepted step that ends this many seconds of
            wall time after the call began (t may then be short of ``t_stop``).
        interrupt : InterruptFlag, optional
            Also return (at the last accepted step) once it is set; a compiled method
            also returns when any signal arrives, its step in progress abandoned.

        Returns
        -------
        list of (q, qdot, qddot, lambda)
            One sample per passed sample time, in order. When a step fails the
            samples passed before the failure are attached to the raised
            :class:`StepFailure` as ``exc.samples``.
        """
        samples: list[Sample] = []
        k = 0
        deadline = time.monotonic() + wall_budget
        while not reached(self.t, t_stop):
            if interrupt is not None and interrupt.is_set:
                break
            try:
                self.step(t_end)
            except StepFailure as exc:
                exc.samples = samples  # type: ignore[attr-defined]
                raise
            while k < sample_times.size and sample_times[k] <= self.t + 1e-12:
                samples.append(self.interpolate(float(sample_times[k])))
                k += 1
            if not (np.all(np.isfinite(self.q)) and np.all(np.isfinite(self.v))):
                self.status = "failed"
                exc = StepFailure(f"the state became non-finite at t = {self.t:.6g} s")
                exc.samples = samples  # type: ignore[attr-defined]
                raise exc
            if time.monotonic() > deadline:
                break
        return samples

    def state_dict(self) -> dict[str, np.ndarray]:
        """The complete integrator state (for checkpoints); not every method has one."""
        raise NotImplementedError(f"{self.name} keeps no checkpointable state")

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        raise NotImplementedError(f"{self.name} keeps no checkpointable state")

    @property
    def settings(self) -> dict[str, float | str | bool]:
        """The options that define the method (stored as provenance)."""
        return {"method": self.name}
