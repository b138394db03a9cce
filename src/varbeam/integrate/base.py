"""The stepper contract shared by every time integrator.

A :class:`Stepper` advances the state of an
:class:`~varbeam.formulation.system.AssembledSystem` one accepted step at a time:

* after construction, ``t, q, v, a, lam`` hold a consistent initial state
  (coordinates, velocities, accelerations, multipliers);
* :meth:`Stepper.step` takes one accepted step that ends at or before
  ``t_limit``; internal rejections (error test, Newton failure) are retried with a
  smaller step and counted; when no step can be taken it raises
  :class:`StepFailure` and leaves the last accepted state untouched;
* :meth:`Stepper.interpolate` evaluates the state anywhere within the last step;
* :meth:`Stepper.advance` takes steps until a time is passed and returns the
  samples at requested times on the way (compiled steppers override it to run
  many steps per call);
* :attr:`Stepper.stats` counts steps, rejections and Newton iterations, and the
  system's own counter records residual and Jacobian evaluations.

The design follows SciPy's ``integrate._ivp.OdeSolver``: one abstract stepper,
one method per module, and a driver (:mod:`.driver`) that owns output and
bookkeeping.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import asdict, dataclass

import numpy as np

from ..formulation.system import AssembledSystem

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
    smallest_step: float = float("inf")
    largest_step: float = 0.0

    def record_step(self, h: float) -> None:
        self.steps += 1
        self.smallest_step = min(self.smallest_step, h)
        self.largest_step = max(self.largest_step, h)

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


class Stepper(ABC):
    """One-step integrator of an index-3 constrained mechanical system.

    Parameters
    ----------
    system : AssembledSystem
        The equations to integrate.
    t0 : float
        Initial time (s).
    q0, v0 : ndarray
        Initial coordinates and velocities (consistent with the constraints).
    """

    name: str = "abstract"

    def __init__(self, system: AssembledSystem, t0: float, q0: np.ndarray, v0: np.ndarray):
        self.system = system
        self.t = float(t0)
        self.q = np.array(q0, dtype=float)
        self.v = np.array(v0, dtype=float)
        self.a, self.lam = self._consistent_acceleration()
        self.t_previous = self.t
        self.stats = IntegratorStats()

    def _consistent_acceleration(self) -> tuple[np.ndarray, np.ndarray]:
        """Initial accelerations and multipliers (a compiled stepper solves this itself)."""
        return self.system.consistent_acceleration(self.t, self.q, self.v)

    @abstractmethod
    def step(self, t_limit: float) -> None:
        """Take one accepted step ending at or before ``t_limit`` (s)."""

    @abstractmethod
    def interpolate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(q, qdot, qddot, lambda) at ``t`` in [t_previous, t]."""

    def advance(
        self, t_stop: float, t_end: float, sample_times: np.ndarray
    ) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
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

        Returns
        -------
        list of (q, qdot, qddot, lambda)
            One sample per passed sample time, in order. When a step fails the
            samples passed before the failure are attached to the raised
            :class:`StepFailure` as ``exc.samples``.
        """
        samples: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        k = 0
        while not reached(self.t, t_stop):
            try:
                self.step(t_end)
            except StepFailure as exc:
                exc.samples = samples  # type: ignore[attr-defined]
                raise
            while k < sample_times.size and sample_times[k] <= self.t + 1e-12:
                samples.append(self.interpolate(float(sample_times[k])))
                k += 1
            if not (np.all(np.isfinite(self.q)) and np.all(np.isfinite(self.v))):
                exc = StepFailure(f"the state became non-finite at t = {self.t:.6g} s")
                exc.samples = samples  # type: ignore[attr-defined]
                raise exc
        return samples

    @property
    def settings(self) -> dict[str, float | str | bool]:
        """The options that define the method (stored as provenance)."""
        return {"method": self.name}
