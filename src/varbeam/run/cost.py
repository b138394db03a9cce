"""What a run will cost, measured before it starts, and the refusal past ``solver.max_wall``.

:func:`estimate_run_cost` takes the run's own next steps, times them and undoes them;
:func:`check_run_cost` refuses a run estimated at more than ``solver.max_wall`` and
says the estimate when it is over a minute (docs/reliability.md, "Long runs and fine
meshes").
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np

from varbeam.integrate import GeneralizedAlpha, StepFailure, Stepper
from varbeam.scenario import Scenario, ScenarioError

__all__ = ["ESTIMATE_SHOWN", "RunCost", "check_run_cost", "estimate_run_cost"]


#: A run whose time loop is estimated at more than this says so before it starts (s).
ESTIMATE_SHOWN = 60.0
#: The cost probe takes at least one step, then stops after PROBE_WALL seconds or
#: PROBE_STEPS steps.
PROBE_STEPS = 32
PROBE_WALL = 0.05


@dataclass(frozen=True)
class RunCost:
    """The estimated wall time of a run's time loop.

    Attributes
    ----------
    seconds : float
        Wall time of the steps still to take (s).
    steps : float
        Nominal steps still to take (``solver.step`` each; with adaptive steps
        ``solver.max_step`` each, so the estimate is a lower bound).
    per_step : float
        Wall time of one nominal step (s), measured on the run's next steps, rejected
        attempts and halved steps included.
    lower_bound : bool
        True with adaptive steps.
    """

    seconds: float
    steps: float
    per_step: float
    lower_bound: bool = False

    def describe(self) -> str:
        """E.g. ``"about 3.2 min (18,000 steps at 10.7 ms a step)"``."""
        what = "at least" if self.lower_bound else "about"
        return (
            f"{what} {_duration(self.seconds)} ({self.steps:,.0f} steps at "
            f"{_duration(self.per_step)} a step, measured on its first steps)"
        )


def _duration(seconds: float) -> str:
    """A wall time for people: 850 us, 12.3 ms, 4.5 s, 3.2 min, 5.1 h, 2.5 days."""
    if seconds < 1e-3:
        return f"{seconds * 1e6:.3g} us"
    if seconds < 1.0:
        return f"{seconds * 1e3:.3g} ms"
    if seconds < 120.0:
        return f"{seconds:.3g} s"
    if seconds < 7200.0:
        return f"{seconds / 60.0:.3g} min"
    if seconds < 172800.0:
        return f"{seconds / 3600.0:.3g} h"
    return f"{seconds / 86400.0:.3g} days"


def estimate_run_cost(stepper: Stepper, scenario: Scenario, t_end: float) -> RunCost | None:
    """The wall time the time loop will take from the stepper's state to ``t_end`` (s).

    The wall time per simulated second is measured on the run's own next steps, which
    are then undone (the stepper's state is restored, so the run is the same bit for
    bit): at least one accepted step, then until PROBE_WALL seconds or PROBE_STEPS
    steps; rejected attempts and halved steps count. The first steps of a run take the
    most Newton iterations (the predictor has no history yet), so the estimate errs
    long. With adaptive steps the run is counted at ``solver.max_step`` a step, a lower
    bound. None for Radau (its step count is not known before) and when the probe's
    first step fails (the run then reports it).
    """
    if not isinstance(stepper, GeneralizedAlpha):
        return None
    s = scenario.solver
    remaining = t_end - stepper.t
    if not remaining > 0.0:
        return None
    saved = stepper.state_dict()
    t0 = stepper.t
    taken, spent = 0, 0.0
    try:
        stepper.advance(t0, t_end, np.zeros(0))  # loads the compiled loop (not timed)
        while taken < PROBE_STEPS and (taken == 0 or spent < PROBE_WALL):
            if stepper.t >= t_end - 1e-12 * max(1.0, abs(t_end)):
                break
            tic = time.perf_counter()
            stepper.step(t_end)  # one accepted step, with its rejected attempts
            spent += time.perf_counter() - tic
            taken += 1
    except StepFailure:
        pass
    advanced = stepper.t - t0
    stepper.load_state_dict(saved)
    stepper.status = "running"
    if taken == 0 or not advanced > 0.0:
        return None
    if s.adaptive:  # at least remaining / max_step steps of the cost measured
        per_step, steps = spent / taken, remaining / s.max_step
    else:  # the cost per simulated second: halved steps count
        per_step, steps = spent / advanced * s.step, remaining / s.step
    return RunCost(per_step * steps, steps, per_step, lower_bound=s.adaptive)


def check_run_cost(stepper: Stepper, scenario: Scenario, t_end: float) -> RunCost | None:
    """Refuse a run whose time loop is estimated at more than ``solver.max_wall``; say
    the estimate when it is over a minute (a warning).

    Raises
    ------
    ScenarioError
        One line: the estimate, the limit and how to raise it.
    """
    cost = estimate_run_cost(stepper, scenario, t_end)
    if cost is None:
        return None
    limit = scenario.solver.max_wall
    if cost.seconds > limit:
        raise ScenarioError(
            f"the run would take {cost.describe()}, more than solver.max_wall = {limit:g} s; "
            f"allow it with solver.max_wall = {_round_up(cost.seconds)} (or --max-wall "
            f"{_round_up(cost.seconds)}), or make it cheaper (fewer mesh.elements, a shorter "
            "solver.t_end, a reduced model with --modes)"
        )
    if cost.seconds > ESTIMATE_SHOWN:
        warnings.warn(f"the run will take {cost.describe()}", stacklevel=3)
    return cost


def _round_up(seconds: float) -> str:
    """A limit that covers ``seconds`` with some room (two significant digits, up)."""
    scale = 10.0 ** (np.floor(np.log10(1.5 * seconds)) - 1)
    return f"{np.ceil(1.5 * seconds / scale) * scale:.0f}"
