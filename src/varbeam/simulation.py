"""From a scenario to results: the one-way pipeline.

    Scenario -> BeamModel -> AssembledSystem (full or Craig-Bampton) -> Stepper
             -> RawSolution -> SimulationResult

Each arrow is one function here; each stage lives in its own subpackage.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from . import __version__
from .formulation.reduction import CraigBamptonBasis, craig_bampton_basis, reduce
from .formulation.shape_integrals import shape_integrals
from .formulation.system import AssembledSystem, assemble
from .integrate import (
    GeneralizedAlpha,
    GeneralizedAlphaOptions,
    MinimalRadau,
    RadauOptions,
    Stepper,
    integrate,
)
from .model import BeamModel, HubSupport
from .results.result import SimulationResult, build_result
from .scenario import Scenario, ScenarioError

__all__ = [
    "Discretisation",
    "build_system",
    "make_stepper",
    "output_times",
    "preflight",
    "simulate",
    "with_modes",
]


@dataclass
class Discretisation:
    """An assembled system with the reduction basis it was built with (if any)."""

    system: AssembledSystem
    basis: CraigBamptonBasis | None = None

    def mode_frequencies(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(frequencies at L0 in rad/s, length exponents) of the retained normal modes."""
        if self.basis is None:
            return None
        model = self.system.model
        return (
            self.basis.frequencies(model.beam, model.initial_length),
            self.basis.frequency_exponents(),
        )


def with_modes(scenario: Scenario, bending: int, axial: int = 0) -> Scenario:
    """A copy of ``scenario`` reduced with ``bending`` and ``axial`` modes (0, 0: full)."""
    if bending == 0 and axial == 0:
        reduction = scenario.reduction.model_copy(update={"method": "none"})
    else:
        reduction = scenario.reduction.model_copy(
            update={
                "method": "craig-bampton",
                "bending_modes": bending,
                "axial_modes": axial,
                "cutoff_frequency": None,
            }
        )
    return scenario.model_copy(update={"reduction": reduction})


def build_system(scenario: Scenario, model: BeamModel | None = None) -> Discretisation:
    """Assemble the scenario's model, full or reduced as its [reduction] says."""
    model = model or scenario.to_model()
    red = scenario.reduction
    if red.method == "none":
        return Discretisation(assemble(model))
    full = shape_integrals(model.elements)
    cutoff = (
        (model.beam, model.initial_length, red.cutoff_frequency)
        if red.cutoff_frequency is not None
        else None
    )
    try:
        basis = craig_bampton_basis(
            full,
            bending_modes=red.bending_modes,
            axial_modes=red.axial_modes,
            tip_boundary=model.tip is not None,
            cutoff=cutoff,
        )
    except ValueError as exc:
        raise ScenarioError(f"reduction: {exc}") from None
    label = f"cms-{basis.n_bending}-{basis.n_axial}"
    return Discretisation(assemble(model, reduce(full, basis), label=label), basis)


def slowest_period(model: BeamModel, length: float) -> float:
    """Period (s) of the slowest motion of the model at ``length`` (m).

    The rigid pendulum mode sqrt(3 g / 2L) for a pin with gravity, otherwise the
    first cantilever bending mode.
    """
    omega = model.beam.cantilever_bending_frequency(length)
    g = float(np.hypot(*model.gravity))
    if not isinstance(model.support, HubSupport) and g > 0.0:
        omega = min(omega, np.sqrt(1.5 * g / length))
    return 2.0 * np.pi / omega


def preflight(scenario: Scenario, model: BeamModel) -> tuple[float, str | None, list[str]]:
    """Checks before a run: end time, the reason if it stops early, and warnings.

    Generalized-alpha and Radau are stable for any step, so the highest natural
    frequency sets no step limit; what a step must do is resolve the motion. A fixed
    step above a quarter of the period of the slowest motion (pendulum or first
    bending mode, at the shortest length of the run) is refused; one above a quarter
    of the first bending period is run with a warning (that mode is then damped out
    numerically, as in a deliberately stiff, near-rigid model).

    Raises
    ------
    ScenarioError
        If L(t) reaches the minimum length within the run and the scenario does
        not ask to stop there, or the fixed step cannot resolve the slowest motion.
    """
    warnings_: list[str] = []
    t_end = scenario.solver.t_end
    t_min = model.length_limit_time(t_end)
    t_run = t_end if t_min is None else t_min
    s = scenario.solver
    if s.method == "generalized-alpha" and not s.adaptive:
        times = np.linspace(0.0, t_run, 401)
        shortest = max(min(model.length.value(float(t)) for t in times), model.min_length)
        slowest = slowest_period(model, shortest)
        if s.step > 0.25 * slowest:
            raise ScenarioError(
                f"solver.step = {s.step:g} s cannot resolve the slowest motion (period "
                f"{slowest:.4g} s at L = {shortest:.4g} m); use solver.step <= "
                f"{0.25 * slowest:.3g} s or solver.adaptive = true"
            )
        bending = 2.0 * np.pi / model.beam.cantilever_bending_frequency(shortest)
        if s.step > 0.25 * bending:
            warnings_.append(
                f"solver.step = {s.step:g} s does not resolve the first bending mode (period "
                f"{bending:.4g} s at L = {shortest:.4g} m); it will be damped numerically"
            )
    if t_min is None:
        return t_end, None, warnings_
    lp = scenario.length_profile
    if lp.on_min_length == "error":
        raise ScenarioError(
            f"length_profile: L(t) falls below min_length = {lp.min_length:g} m "
            f"at t = {t_min:.6g} s, "
            f'before solver.t_end = {t_end:g} s (set on_min_length = "stop" to stop there)'
        )
    if t_min <= 0.0:
        raise ScenarioError("length_profile: the initial length is below min_length")
    reason = f"stopped at t = {t_min:.6g} s where L reached min_length = {lp.min_length:g} m"
    return t_min, reason, warnings_


def output_times(scenario: Scenario, t_end: float) -> np.ndarray:
    """Sorted output grid 0, interval, 2 interval, ..., t_end, merged with the snapshot times."""
    interval = scenario.output.interval
    count = int(np.floor(t_end / interval + 1e-9))
    grid = interval * np.arange(count + 1)
    extra = [s for s in scenario.output.snapshots if s <= t_end]
    times = np.unique(np.concatenate([grid, [t_end], extra]))
    # merge times closer than a nanosecond (round-off of the grid)
    keep = np.concatenate([[True], np.diff(times) > 1e-9])
    return times[keep]


def make_stepper(system: AssembledSystem, scenario: Scenario, t_end: float) -> Stepper:
    """The time integrator the scenario's [solver] section asks for."""
    s = scenario.solver
    q0, v0 = system.initial_state()
    if s.method == "radau":
        options = RadauOptions(
            rtol=s.rtol, atol=s.atol, max_step=s.max_step, compiled=s.backend == "compiled"
        )
        return MinimalRadau(system, 0.0, q0, v0, t_end, options)
    options = GeneralizedAlphaOptions(
        step=s.step,
        rho_inf=s.rho_inf,
        adaptive=s.adaptive,
        rtol=s.rtol,
        atol=s.atol,
        max_step=s.max_step,
        newton_tol=s.newton_tol,
    )
    if s.backend == "compiled":
        from .integrate.compiled_alpha import CompiledGeneralizedAlpha

        try:
            return CompiledGeneralizedAlpha(system, 0.0, q0, v0, options)
        except NotImplementedError as exc:
            warnings.warn(f"{exc}; using the reference integrator", stacklevel=2)
    return GeneralizedAlpha(system, 0.0, q0, v0, options)


def simulate(
    scenario: Scenario,
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Run a scenario and return its results.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario (see :func:`varbeam.scenario.load_scenario`).
    progress : callable, optional
        Called with the simulated time (s) as the run advances.

    Returns
    -------
    SimulationResult
        Results up to the time reached. If the integration failed part-way the
        result holds everything computed before the failure and
        ``result.complete`` is False.
    """
    model = scenario.to_model()
    t_end, stop_reason, notes = preflight(scenario, model)
    for note in notes:
        warnings.warn(note, stacklevel=2)
    disc = build_system(scenario, model)
    system = disc.system
    stepper = make_stepper(system, scenario, t_end)
    raw = integrate(stepper, t_end, output_times(scenario, t_end), progress=progress)
    if stop_reason is not None and raw.complete:
        raw.complete = False
        raw.message = stop_reason
    attrs = {
        "varbeam_version": __version__,
        "scenario_name": scenario.name,
        "scenario": scenario.to_toml(),
        "t_end_requested_s": float(scenario.solver.t_end),
        "warnings": "; ".join(notes),
    }
    return build_result(
        system,
        raw,
        np.asarray(scenario.output.snapshots, dtype=float),
        stations=scenario.output.stations,
        attrs=attrs,
        mode_frequencies=disc.mode_frequencies(),
    )
