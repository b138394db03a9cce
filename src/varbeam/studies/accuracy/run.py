"""A scenario run to the accuracy it asks for: the public ``varbeam.simulate``.

One run is the run layer's (:func:`varbeam.run.simulation.simulate`). A scenario with
``solver.tolerance`` is a study of several runs (its step and mesh, or modes, are
chosen from companion runs: :func:`.tolerance.simulate_to_tolerance`), and so is a
run with its error estimated (:func:`.estimate.simulate_with_error_estimate`); this
function joins the three, so that a user asks for a run, not for a layer.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from pathlib import Path

from varbeam.results.result import SimulationResult
from varbeam.run import simulation
from varbeam.scenario import Scenario, ScenarioError
from varbeam.studies.accuracy.estimate import companion_settings, simulate_with_error_estimate
from varbeam.studies.accuracy.tolerance import simulate_to_tolerance

__all__ = ["simulate"]


def simulate(
    scenario: Scenario,
    progress: Callable[[float], None] | None = None,
    output: str | Path | None = None,
    checkpoint_every: float | None = None,
    flush_every: float = 5.0,
    error_estimate: bool = False,
    series: Collection[str] | None = None,
) -> SimulationResult:
    """Run a scenario and return its results.

    Parameters
    ----------
    scenario, progress, output, checkpoint_every, flush_every, series
        As for one run, :func:`varbeam.run.simulation.simulate` (a scenario, a
        progress callback of the simulated time in s, the NetCDF file to write, the
        checkpoint interval in s of simulated time, the partial file's rewrite
        interval in wall s, the time series to compute).
    error_estimate : bool
        Also run the companion runs of :mod:`varbeam.studies.accuracy` and store the
        estimated discretisation error of the main outputs (variables
        ``error_<output>``, the summary in ``attrs["error_estimate"]``). Needs
        generalized-alpha steps, fixed or adaptive.

    Returns
    -------
    SimulationResult
        Results up to the time reached; ``result.complete`` is False if the run
        stopped early. With ``solver.tolerance`` the step and the mesh (or modes) are
        chosen by :func:`~.tolerance.simulate_to_tolerance` and the result carries
        the estimate and what was chosen.
    """
    if scenario.solver.tolerance is not None:
        if checkpoint_every is not None:
            raise ScenarioError("--checkpoint-every is not available with solver.tolerance")
        result = simulate_to_tolerance(scenario)[0]
        if output is not None:
            result.to_netcdf(output)
        return result
    if error_estimate:
        companion_settings(scenario)  # refuses what cannot be estimated, before the run
    result = simulation.simulate(
        scenario,
        progress=progress,
        output=output,
        checkpoint_every=checkpoint_every,
        flush_every=flush_every,
        series=series,
    )
    if error_estimate and not simulation.was_interrupted(result):
        # (an interrupted run is returned as it is: no companions after a Ctrl-C)
        simulate_with_error_estimate(scenario, main=result)
        if output is not None:
            result.to_netcdf(output)
    return result
