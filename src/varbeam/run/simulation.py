"""From a scenario to results: the one-way pipeline.

    Scenario -> BeamModel -> AssembledSystem (full or Craig-Bampton) -> Stepper
             -> RawSolution -> SimulationResult

Each arrow is one function here; each stage lives in its own subpackage.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable, Collection
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from varbeam._version import __version__
from varbeam.assembly.modes import frequency_table, system_frequencies, tip_axial_frequency
from varbeam.assembly.system import AssembledSystem, assemble, coordinate_count
from varbeam.discretisation.reduction import (
    CraigBamptonBasis,
    craig_bampton_basis,
    reduce,
    rigid_basis,
)
from varbeam.discretisation.shape_integrals import shape_integrals
from varbeam.integrate import (
    GeneralizedAlpha,
    GeneralizedAlphaOptions,
    RawSolution,
    StepFailure,
    Stepper,
    integrate,
)
from varbeam.integrate.interrupt import InterruptFlag
from varbeam.model import BeamModel
from varbeam.parts.membrane import with_stiffening_columns
from varbeam.parts.registry import part_of
from varbeam.results.checks import warn_about_results
from varbeam.results.files import refuse_special
from varbeam.results.recorder import RunRecorder, load_checkpoint
from varbeam.results.result import SimulationResult, build_result, selected_series
from varbeam.run.causes import (
    DISPLACEMENT_LIMIT,
    ENERGY_FACTOR,
    displacement_exceeded,
    energy_exceeded,
    likely_cause,
)
from varbeam.run.cost import check_run_cost
from varbeam.scenario import Scenario, ScenarioError, modified, scenario_warnings

__all__ = [
    "Discretisation",
    "DivergenceGuard",
    "build_system",
    "make_stepper",
    "output_times",
    "preflight",
    "resume",
    "simulate",
    "was_interrupted",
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


#: The series a rigid counterpart computes (the large motion).
RIGID_SERIES = ("tip_x", "tip_y", "theta")


def rigid_counterpart(scenario: Scenario) -> Scenario:
    """The scenario with the beam rigid (``reduction.method = "rigid"``): the rigid
    variable-length pendulum with the same length profile, support, payload, loads,
    initial state and output grid, with which an elastic run is compared."""
    return modified(
        scenario,
        {
            "reduction.method": "rigid",
            "reduction.cutoff_frequency": None,
            "output.snapshots": [],
            "output.loads": "samples",
        },
    )


def with_modes(scenario: Scenario, bending: int, axial: int = 0) -> Scenario:
    """A copy of ``scenario`` reduced with ``bending`` and ``axial`` modes (0, 0: full)."""
    if bending == 0 and axial == 0:
        changes = {"reduction.method": "none", "reduction.cutoff_frequency": None}
    else:
        changes = {
            "reduction.method": "craig-bampton",
            "reduction.bending_modes": bending,
            "reduction.axial_modes": axial,
            "reduction.cutoff_frequency": None,
        }
    return modified(scenario, changes)


def build_system(scenario: Scenario, model: BeamModel | None = None) -> Discretisation:
    """Assemble the scenario's model, full or reduced as its [reduction] says."""
    model = model or scenario.to_model()
    red = scenario.reduction
    if red.method == "none":
        return Discretisation(assemble(model))
    full = shape_integrals(model.elements)
    if red.method == "rigid":
        # no elastic coordinate, so no strain and no static correction columns
        basis = rigid_basis(full)
        return Discretisation(assemble(model, reduce(full, basis), label=basis.label), basis)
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
        raise ScenarioError(str(exc)) from None
    if model.beam.strain == "quadratic":
        tip_force = model.tip is not None or model.tip_load is not None
        basis = with_stiffening_columns(full, basis, tip_force=tip_force)
    return Discretisation(assemble(model, reduce(full, basis), label=basis.label), basis)


#: Steps a period the slowest pendulum mode needs: generalized-alpha lengthens a
#: period by about (omega h)^2 / 12, 0.8 % at 20 steps (measured on the seed pendulum:
#: theta within 0.006 rad of a 0.25 rad swing over 5 s at 1/33 of the period, off by
#: 0.024 rad at 1/16 and 0.16 rad at 1/5.5).
PENDULUM_STEPS = 20
#: Steps a period the first elastic mode needs not to be damped out numerically.
ELASTIC_STEPS = 4


def run_length_range(model: BeamModel, t_run: float) -> tuple[float, float]:
    """Shortest and longest L (m) of a run up to ``t_run`` (s) (at least min_length)."""
    times = np.linspace(0.0, t_run, 401)
    lengths = [model.length.value(float(t)) for t in times]
    return max(min(lengths), model.min_length), max(max(lengths), model.min_length)


def step_limits(system: AssembledSystem, shortest: float, longest: float):
    """The system's own frequencies at the extreme lengths of the run (rad/s, at L (m)).

    Returns ``(pendulum, L_p), (elastic, L_e)``: the fastest the slowest pendulum mode
    and the first elastic mode get (pendulum 0 when there is none: a hub, or no
    gravity), from :func:`varbeam.assembly.modes.system_frequencies`: the two ends
    of the run's frequency table, cached on the system (the preflight, the adaptive
    controller's holding time and the result's ``system_frequency`` share them).
    """
    found = [system_frequencies(system, L) for L in {shortest, longest}]
    pend = max(found, key=lambda f: f.pendulum)
    elas = max(found, key=lambda f: f.first_elastic)
    return (pend.pendulum, pend.length), (elas.first_elastic, elas.length)


def linear_strain_advice(system: AssembledSystem, shortest: float, longest: float) -> list[str]:
    """Why the linear strain cannot do this scenario, if it cannot (one line each).

    The paper's strain u_X has no geometric stiffening: a beam hanging under a heavy
    load, or its own weight, is statically unstable (negative stiffness about the
    hanging rest state), and a hub turning faster than the first bending frequency
    leaves the chordwise mode with omega^2 = omega_0^2 - Omega^2 < 0.
    """
    model = system.model
    if model.beam.strain != "linear":
        return []
    advice = []
    for length in sorted({shortest, longest}, reverse=True):
        found = system_frequencies(system, length)
        if found.unstable:
            advice.append(
                f"beam.strain = 'linear' has no geometric stiffening: the beam under its loads "
                f"is statically unstable at L = {length:.4g} m in that model and the run will "
                "diverge; use beam.strain = 'quadratic'"
            )
            break
    return advice


@dataclass(frozen=True)
class DropRinging:
    """The axial ringing of a payload dropped onto an unstretched beam, over a run.

    Started undeformed, the beam carries no force at t = 0 while the payload hangs on
    it: the payload falls through the static stretch and bounces on the beam's axial
    stiffness, so the axial force rings by the full initial load T0 about T0 (between
    0 and 2 T0). Undamped, a slowly changing oscillator keeps its action E / omega
    (adiabatic invariance), and its force amplitude sqrt(2 E k) then grows as
    omega^(3/2): hoisting a payload in on a wire (omega^2 = EA / (m L)) amplifies the
    ringing as L^(-3/4). Rayleigh damping D = a M + b K decays it by
    exp(-int (a + b omega^2) / 2 dt). Where the amplitude exceeds the tension, the
    beam is compressed once a period.

    Attributes
    ----------
    payload : float
        The payload's mass (kg).
    times, lengths : ndarray
        The run's time grid (s) and L(t) (m).
    frequency : ndarray
        The axial frequency of the payload on the beam (rad/s) at those times, the
        system's own (:func:`varbeam.assembly.modes.tip_axial_frequency`).
    tension : ndarray
        The mean axial force the payload pulls with (N): its initial load (gravity along
        the beam, the swing's centrifugal load) and the feed's inertia m (L''(0) - L'').
    amplitude : ndarray
        The ringing's force amplitude (N).
    buckling : ndarray
        The beam's Euler load pi^2 EI / L^2 (N).
    """

    payload: float
    times: np.ndarray
    lengths: np.ndarray
    frequency: np.ndarray
    tension: np.ndarray
    amplitude: np.ndarray
    buckling: np.ndarray

    @property
    def compression(self) -> np.ndarray:
        """The largest compression the ringing puts the beam under (N, > 0 compressive)."""
        return self.amplitude - self.tension

    def first_buckling(self) -> int | None:
        """Index of the first time the compression exceeds the Euler load, or None."""
        beyond = np.nonzero(self.compression > self.buckling)[0]
        return int(beyond[0]) if beyond.size else None


def drop_ringing(system: AssembledSystem, t_run: float) -> DropRinging | None:
    """The ringing of a payload started on the undeformed beam, up to ``t_run`` (s).

    None unless the model has a payload hanging on a beam with the quadratic strain
    (the linear strain carries no geometric stiffness for a compression to remove)
    started ``initial.state = "undeformed"``, and an elastic mode that moves the tip
    axially. See :class:`DropRinging` for the estimate.
    """
    model = system.model
    beam = model.beam
    mass = model.tip_mass
    if beam.strain != "quadratic" or model.initial.state != "undeformed" or mass <= 0.0:
        return None
    shortest, longest = run_length_range(model, t_run)
    omega_s = tip_axial_frequency(system, shortest)
    omega_l = tip_axial_frequency(system, longest)
    if not (np.isfinite(omega_s) and np.isfinite(omega_l)):
        return None
    times = np.linspace(0.0, t_run, 801)
    state = np.array([model.length.evaluate(float(t)) for t in times])
    lengths, accel = np.maximum(state[:, 0], model.min_length), state[:, 2]
    # the axial frequency between the ends as a power of L (exact for sqrt(EA / (m L)))
    power = np.log(omega_l / omega_s) / np.log(longest / shortest) if longest > shortest else 0.0
    frequency = omega_s * (lengths / shortest) ** power
    q0, v0 = system.initial_state()
    ith = system.coordinates.index("frame.theta")
    axis = np.array([np.cos(q0[ith]), np.sin(q0[ith])])
    load = mass * (float(np.dot(model.gravity, axis)) + v0[ith] ** 2 * lengths[0] - accel[0])
    if load <= 0.0:
        return None  # the payload does not hang on the beam at the start
    damping = beam.damping
    rate = 0.5 * (damping.mass_coefficient + damping.stiffness_coefficient * frequency**2)
    decay = np.exp(
        -np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(times))])
    )
    return DropRinging(
        payload=mass,
        times=times,
        lengths=lengths,
        frequency=frequency,
        tension=load + mass * (accel[0] - accel),
        amplitude=load * (frequency / frequency[0]) ** 1.5 * decay,
        buckling=np.array([beam.buckling_load(float(L)) for L in lengths]),
    )


def drop_advice(system: AssembledSystem, t_run: float) -> str | None:
    """Why the undeformed start cannot end well, if it cannot (one line), else None.

    The run is refused when the ringing of a dropped payload (:func:`drop_ringing`)
    would compress the beam beyond its Euler load: a rope would go slack, the
    floating-frame beam cannot, and buckles; driven through that once a period, the
    wire's stiff axial modes (omega h up to 170 at h = 1e-3 s for a 10 mm steel wire of
    1 m on 10 elements) make generalized-alpha diverge (docs: reliability, "A payload
    dropped on a taut wire").
    """
    ringing = drop_ringing(system, t_run)
    if ringing is None:
        return None
    k = ringing.first_buckling()
    if k is None:
        return None
    peak = int(np.argmax(ringing.amplitude))
    return (
        f"initial.state = 'undeformed' drops the {ringing.payload:g} kg payload onto the "
        f"unstretched beam: its axial force rings by ±{ringing.amplitude[0] / 1e3:.3g} kN "
        f"about {ringing.tension[0] / 1e3:.3g} kN (the payload's axial mode, "
        f"{ringing.frequency[0]:.4g} rad/s at L = {ringing.lengths[0]:.4g} m), undamped, "
        f"up to ±{ringing.amplitude[peak] / 1e3:.3g} kN at L = {ringing.lengths[peak]:.4g} m, "
        f"and from t = {ringing.times[k]:.3g} s (L = {ringing.lengths[k]:.4g} m) it would "
        f"compress the beam beyond its buckling load ({ringing.buckling[k]:.3g} N): a rope "
        "goes slack, this beam buckles and the run diverges or carries the buckling; start "
        "from initial.state = 'static' (the payload hanging at rest on the stretched beam) "
        "or damp the axial mode (beam.rayleigh_stiffness)"
    )


def preflight(
    scenario: Scenario, model: BeamModel, system: AssembledSystem | None = None
) -> tuple[float, str | None, list[str]]:
    """Checks before a run: end time, the reason if it stops early, and warnings.

    Generalized-alpha and Radau are stable for any step, so the highest natural
    frequency sets no step limit; what a step must do is resolve the motion. The
    frequencies are the assembled system's own (its support, payload, reduction and
    mesh; :mod:`varbeam.assembly.modes`) at the shortest and the longest length of
    the run: the two ends of the run's frequency table, whose eigensolutions are cached
    on ``system`` (the result's ``system_frequency`` reads the same). A fixed step
    above 1/20 of the period of the slowest pendulum mode is refused (without a
    pendulum, above a quarter of the first elastic period); one
    above a quarter of the first elastic period is run with a warning (that mode is
    then damped out numerically, as in a deliberately stiff, near-rigid model).
    A payload dropped onto the unstretched beam whose ringing would compress the beam
    beyond its buckling load (:func:`drop_advice`) is refused, for any step: that
    stability is the linear equations' only.

    Raises
    ------
    ScenarioError
        If L(t) reaches the minimum length within the run and the scenario does
        not ask to stop there, the fixed step cannot resolve the slowest motion, or an
        undeformed start drops a payload that would buckle the beam.
    """
    warnings_: list[str] = scenario_warnings(scenario)  # likely unit mistakes, tables
    if scenario.solver.backend == "reference":
        warnings_.append(
            "solver.backend = 'reference' no longer selects a second implementation: the "
            "equations have one (compiled) source; set NUMBA_DISABLE_JIT=1 to interpret it"
        )
    t_end = scenario.solver.t_end
    t_min = model.length_limit_time(t_end)
    t_run = t_end if t_min is None else t_min
    s = scenario.solver
    if system is None:
        system = build_system(scenario, model).system
    shortest, longest = run_length_range(model, t_run)
    (w_p, L_p), (w_e, L_e) = step_limits(system, shortest, longest)
    warnings_ += linear_strain_advice(system, shortest, longest)
    dropped = drop_advice(system, t_run)
    if dropped is not None:
        raise ScenarioError(dropped)
    angle = model.support.prescribed().get("frame.theta")
    if model.beam.strain == "linear" and angle is not None:
        times = np.linspace(0.0, t_run, 401)
        rate = max(abs(angle.rate_at(float(t))) for t in times)
        first = system_frequencies(system, longest).first_elastic
        if rate > first:
            warnings_.append(
                f"beam.strain = 'linear' has no geometric stiffening: the hub reaches "
                f"{rate:.4g} rad/s, above the first bending frequency {first:.4g} rad/s "
                f"(L = {longest:.4g} m), where that model diverges; use beam.strain = 'quadratic'"
            )
    nyquist = np.pi / scenario.output.interval
    if np.isfinite(w_e) and w_e > nyquist and scenario.output.loads == "samples":
        warnings_.append(
            f"output.interval = {scenario.output.interval:g} s samples frequencies up to "
            f"{nyquist:.4g} rad/s (Nyquist, pi / interval), below the system's first elastic "
            f"frequency {w_e:.4g} rad/s (at L = {L_e:.4g} m): pin_force, root_moment, "
            "root_axial_force, tip_u and tip_w will alias; use output.interval <= "
            f"{np.pi / w_e:.3g} s"
        )
    if s.method == "generalized-alpha" and not s.adaptive:
        # a zero elastic frequency (no stiffness to speak of) sets no step limit
        elastic = 2.0 * np.pi / w_e if w_e > 0.0 else np.inf
        if w_p > 0.0:
            period, at, steps, what = 2.0 * np.pi / w_p, L_p, PENDULUM_STEPS, "pendulum"
        else:
            period, at, steps, what = elastic, L_e, ELASTIC_STEPS, "first elastic"
        if period > 0.0 and s.step > period / steps:
            raise ScenarioError(
                f"solver.step = {s.step:g} s cannot resolve the slowest motion (the {what} "
                f"mode, period {period:.4g} s at L = {at:.4g} m, needs {steps} steps a "
                f"period); use solver.step <= {period / steps:.3g} s or solver.adaptive = true"
            )
        if elastic > 0.0 and s.step > elastic / ELASTIC_STEPS:
            warnings_.append(
                f"solver.step = {s.step:g} s does not resolve the first bending mode (period "
                f"{elastic:.4g} s at L = {L_e:.4g} m, the system's own first elastic mode; "
                f"use solver.step <= {elastic / ELASTIC_STEPS:.3g} s to resolve it); "
                "it will be damped numerically"
            )
    _check_run_size(scenario, model, t_run)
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


# Bounds on what one run may ask for: the samples are held in memory, and a run
# whose steps would take days is a typo in t_end or step, not a plan.
MAX_OUTPUT_BYTES = 4e9
MAX_FIXED_STEPS = 1e8


def _check_run_size(scenario: Scenario, model: BeamModel, t_run: float) -> None:
    """Refuse runs whose output would not fit in memory or whose step count is absurd."""
    s, o = scenario.solver, scenario.output
    if s.method == "generalized-alpha" and not s.adaptive and t_run / s.step > MAX_FIXED_STEPS:
        raise ScenarioError(
            f"solver.step = {s.step:g} s gives {t_run / s.step:.3g} steps up to "
            f"t = {t_run:g} s, more than {MAX_FIXED_STEPS:.0e}; raise solver.step, "
            "shorten solver.t_end or use solver.adaptive = true"
        )
    coordinates = coordinate_count(model)
    row_bytes = 8.0 * (3 * coordinates + 3)  # q, qdot, qddot and the multipliers
    samples = t_run / o.interval + len(o.snapshots) + 2
    if o.loads == "averaged":  # the fine samples of the averages are held too
        fixed = s.method == "generalized-alpha" and not s.adaptive
        samples *= min(64, max(2, int(np.ceil(o.interval / s.step)) if fixed else 16)) + 2
    if samples * row_bytes > MAX_OUTPUT_BYTES:
        raise ScenarioError(
            f"output.interval = {o.interval:g} s gives {samples:.3g} samples up to "
            f"t = {t_run:g} s, {samples * row_bytes / 1e9:.3g} GB of states, more than "
            f"{MAX_OUTPUT_BYTES / 1e9:g} GB; raise output.interval or shorten solver.t_end"
        )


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


def averaging_times(scenario: Scenario, t_end: float) -> np.ndarray:
    """The fine grid of an ``output.loads = "averaged"`` run: the output times, the ends
    of their averaging windows, and an even number of points per interval, about one
    per fixed step (16 per interval with adaptive steps or Radau, at most 64)."""
    s, interval = scenario.solver, scenario.output.interval
    fixed = s.method == "generalized-alpha" and not s.adaptive
    per = int(np.ceil(interval / s.step)) if fixed else 16
    per = min(64, max(2, per + per % 2))
    coarse = output_times(scenario, t_end)
    edges = np.concatenate([coarse - 0.5 * interval, coarse + 0.5 * interval])
    sub = (interval / per) * np.arange(int(np.floor(t_end * per / interval + 1e-9)) + 1)
    times = np.unique(np.concatenate([coarse, sub, edges[(edges > 0.0) & (edges < t_end)]]))
    keep = np.concatenate([[True], np.diff(times) > 1e-9])
    return times[keep]


def holding_time(system: AssembledSystem, t_end: float) -> float:
    """How long the adaptive controller holds a peak of its error ratio (s): one period
    of the slowest motion (the pendulum, or without one the first elastic mode) at its
    fastest in the run, at most the run.

    The local error of that motion passes through zero twice a period while its phase
    keeps drifting; holding the peaks over a period keeps the steps from lengthening
    at those zeros.
    """
    shortest, longest = run_length_range(system.model, t_end)
    (w_p, _), (w_e, _) = step_limits(system, shortest, longest)
    slowest = w_p if w_p > 0.0 else w_e
    if not (np.isfinite(slowest) and slowest > 0.0):
        return t_end
    return min(t_end, 2.0 * np.pi / slowest)


def make_stepper(system: AssembledSystem, scenario: Scenario, t_end: float) -> Stepper:
    """The time integrator the scenario's [solver] section asks for."""
    s = scenario.solver
    q0, v0 = system.initial_state()
    if s.method == "radau":
        from varbeam.integrate.radau_minimal import MinimalRadau, RadauOptions

        options = RadauOptions(rtol=s.rtol, atol=s.atol, max_step=s.max_step)
        return MinimalRadau(system, 0.0, q0, v0, t_end, options)
    options = GeneralizedAlphaOptions(
        step=s.step,
        rho_inf=s.rho_inf,
        adaptive=s.adaptive,
        rtol=s.rtol,
        atol=s.atol,
        max_step=s.max_step,
        newton_tol=s.newton_tol,
        span=t_end,
        holding_time=holding_time(system, t_end) if s.adaptive else None,
    )
    return GeneralizedAlpha(system, 0.0, q0, v0, options)


class DivergenceGuard:
    """Stops a run at the first sample that leaves the model's range.

    Every stored sample is checked (:meth:`check`, called by the driver for each batch
    of samples, also those taken before a step failed): a non-finite state, an
    elastic displacement beyond ``DISPLACEMENT_LIMIT`` times the current length (the
    small-deformation range of the linear theory), or a kinetic plus strain energy
    above ``ENERGY_FACTOR`` times the energy the problem can put in: the initial total
    energy, plus the work gravity can do over the longest beam, plus the kinetic
    energy that a hub (at its peak rate) or a trolley (at its peak speed) could give
    the beam and payload, plus 1 J. The run keeps the samples before the first one
    that fails and is marked incomplete with the reason, so where it stops depends
    on the scenario alone, not on the chunks the driver integrates in. The reason
    names the quantity, its value and its limit, and the likely cause from the run's
    own model and state (:mod:`varbeam.run.causes`); ``step`` is the fixed step (s)
    it compares the motion with (None for adaptive steps and Radau).
    """

    def __init__(
        self,
        system: AssembledSystem,
        t_end: float,
        factor: float = ENERGY_FACTOR,
        step: float | None = None,
    ):
        from varbeam.results.recovery import energies

        self.system = system
        model = system.model
        q0, v0 = system.initial_state()
        e0 = energies(system, np.array([0.0]), q0[None, :], v0[None, :])
        total0 = abs(sum(float(v[0]) for v in e0.values()))
        times = np.linspace(0.0, t_end, 201)
        longest = max(model.length.value(float(t)) for t in times)
        mass = model.beam.mass_per_length * longest + model.tip_mass
        g = float(np.hypot(*model.gravity))
        scale = total0 + mass * g * longest + 1.0
        prescribed = model.support.prescribed()
        if "frame.theta" in prescribed:
            rate = max(abs(prescribed["frame.theta"].rate_at(float(t))) for t in times)
            scale += 0.5 * mass * (rate * longest) ** 2
        # a moving support can give the beam its own speed
        for name in ("frame.R_x", "frame.R_y"):
            speed = max(abs(prescribed[name].rate_at(float(t))) for t in times)
            scale += 0.5 * mass * speed**2
        self.factor = factor
        self.step = step
        self.energy_scale = scale
        self.energy_limit = factor * scale

    def next_stop(self, t: float) -> float | None:
        return None

    def after_chunk(self, stepper: Stepper, times, samples) -> None:
        return None

    def check(self, times: np.ndarray, samples) -> tuple[int, str] | None:
        """(index of the first sample out of range, the reason), or None if all are good."""
        if not len(samples):
            return None
        from varbeam.results.recovery import energies

        system, model = self.system, self.system.model
        t = np.asarray(times, dtype=float)[: len(samples)]
        q, v, a, lam = (np.array([s[i] for s in samples]) for i in range(4))
        bad = ~(
            np.all(np.isfinite(q), axis=1)
            & np.all(np.isfinite(v), axis=1)
            & np.all(np.isfinite(a), axis=1)
            & np.all(np.isfinite(lam), axis=1)
        )
        lengths = np.array([model.length.value(float(x)) for x in t])
        beam = model.beam
        disp = part_of(beam).elastic_displacement(beam, system, np.where(bad[:, None], 0.0, q))
        too_far = disp > DISPLACEMENT_LIMIT * lengths
        good = ~(bad | too_far)
        energy = np.zeros(t.size)
        if np.any(good):
            en = energies(system, t[good], q[good], v[good])
            energy[good] = en["kinetic"] + en["strain"]
        too_much = energy > self.energy_limit
        failed = np.nonzero(bad | too_far | too_much)[0]
        if failed.size == 0:
            return None
        k = int(failed[0])
        if bad[k]:
            what = "the state became non-finite"
        elif too_far[k]:
            what = displacement_exceeded(float(disp[k]), float(lengths[k]), beam.strain)
        else:
            what = energy_exceeded(float(energy[k]), self.energy_scale, self.factor)
        # the rate at the last good sample (a non-finite one has none)
        velocity = v[k] if not bad[k] else (v[k - 1] if k > 0 else None)
        cause = likely_cause(system, float(t[k]), velocity, self.step)
        return k, f"the run left the model's range at t = {t[k]:.6g} s: {what}; {cause}"


def _fixed_step(scenario: Scenario) -> float | None:
    """The scenario's fixed step (s); None for adaptive steps and Radau."""
    s = scenario.solver
    return s.step if s.method == "generalized-alpha" and not s.adaptive else None


def newton_cause(system: AssembledSystem, stepper: Stepper, step: float | None) -> str:
    """``"; likely cause: ..."`` for a Newton failure, from the last accepted state.

    Parameters
    ----------
    system : AssembledSystem
        The system integrated.
    stepper : Stepper
        The stepper that failed (its state is the last accepted step's).
    step : float, optional
        The fixed step (s); None for adaptive steps.
    """
    return "; " + likely_cause(system, float(stepper.t), np.asarray(stepper.v), step)


def _provenance(scenario: Scenario, notes: list[str]) -> dict:
    return {
        "varbeam_version": __version__,
        "scenario_name": scenario.name,
        "scenario": scenario.to_toml(),
        "t_end_requested_s": float(scenario.solver.t_end),
        "warnings": "; ".join(notes),
    }


@dataclass
class _Prepared:
    """Everything a run needs before its time loop."""

    scenario: Scenario
    disc: Discretisation
    stepper: Stepper
    t_end: float
    stop_reason: str | None
    notes: list[str]


def _prepare(scenario: Scenario) -> _Prepared:
    """Model, checks, assembled system and stepper of a scenario."""
    model = scenario.to_model()
    disc = build_system(scenario, model)
    t_end, stop_reason, notes = preflight(scenario, model, disc.system)
    try:
        stepper = make_stepper(disc.system, scenario, t_end)
    except StepFailure as exc:
        # no consistent start: an input that cannot describe a physical beam
        raise ScenarioError(
            f"the initial state has no consistent accelerations ({exc}); check the beam's "
            "dimensions and material (beam.length, beam.radius, beam.density)"
        ) from None
    return _Prepared(scenario, disc, stepper, t_end, stop_reason, notes)


def _run(
    run: _Prepared,
    progress: Callable[[float], None] | None,
    output: str | Path | None,
    checkpoint_every: float | None,
    flush_every: float,
    previous: RawSolution | None = None,
    series: Collection[str] | None = None,
    checkpoint: dict[str, np.ndarray] | None = None,
) -> SimulationResult:
    """Integrate, record and post-process (shared by :func:`simulate` and :func:`resume`).

    From the time loop to the final file SIGINT and SIGTERM set a flag
    (:class:`~varbeam.integrate.interrupt.InterruptFlag`): during the loop the run
    ends at its last accepted step and is written, incomplete, with a checkpoint
    there; after the loop the results are written first and KeyboardInterrupt is
    raised then. A second signal acts at once (KeyboardInterrupt for Ctrl-C).
    """
    scenario, disc, stepper, t_end = run.scenario, run.disc, run.stepper, run.t_end
    stop_reason, notes = run.stop_reason, run.notes
    system = disc.system
    attrs = _provenance(scenario, notes)
    attrs["checkpoint_every_s"] = float(checkpoint_every or 0.0)
    snapshots = np.asarray(scenario.output.snapshots, dtype=float)

    # the system's own frequencies over the lengths of the whole run, once: the same
    # table for partial files, the final file and a resumed run (its two ends are the
    # eigensolutions the preflight made, cached on the system)
    table = (
        frequency_table(system, *run_length_range(system.model, t_end)) if series is None else None
    )

    averaging = scenario.output.loads == "averaged"
    average = (output_times(scenario, t_end), scenario.output.interval) if averaging else None
    sample_times = averaging_times(scenario, t_end) if averaging else output_times(scenario, t_end)

    guard = DivergenceGuard(system, t_end, step=_fixed_step(scenario))

    def make_result(raw: RawSolution, computed=None) -> SimulationResult:
        return build_result(
            system,
            raw,
            snapshots,
            stations=scenario.output.stations,
            attrs=attrs,
            mode_frequencies=disc.mode_frequencies(),
            series=computed,
            frequency_table=table,
            average=average,
            only=series,
        )

    observers: list = [guard]
    recorder = None
    if output is not None:
        if checkpoint_every is not None and not isinstance(stepper, GeneralizedAlpha):
            raise ScenarioError("checkpoints need solver.method = 'generalized-alpha'")
        recorder = RunRecorder(
            output,
            system,
            make_result,
            flush_every=flush_every,
            checkpoint_every=checkpoint_every,
            previous=previous,
            t_start=stepper.t,
            checkpoint=checkpoint,
        )
        observers.append(recorder)
    elif checkpoint_every is not None:
        raise ScenarioError("--checkpoint-every needs an output file (--output RUN.nc)")
    if series is not None and output is not None:
        raise ValueError("a run with selected series keeps no file (series=None for files)")
    if averaging and (checkpoint_every is not None or previous is not None):
        raise ScenarioError(
            'output.loads = "averaged" cannot be checkpointed yet (a resumed run would '
            'lack the fine samples of its first part); use output.loads = "samples"'
        )
    # SIGINT and SIGTERM set a flag (never an exception) from here to the final file
    with InterruptFlag() as interrupt:
        raw = integrate(
            stepper,
            t_end,
            sample_times,
            progress=progress,
            observers=observers,
            previous=previous,
            interrupt=interrupt,
        )
        if not raw.complete and raw.message.startswith("Newton"):
            raw.message += newton_cause(system, stepper, _fixed_step(scenario))
        if stop_reason is not None and raw.complete:
            raw.complete = False
            raw.message = stop_reason
        computed = recorder.series(raw) if recorder is not None else None
        result = make_result(raw, computed)
        if series is None:  # compression beyond buckling: once, into the file too
            warn_about_results(result, system, raw.time, raw.q)
        if recorder is not None:
            recorder.finish(result, raw, stepper)
    if interrupt.is_set and not was_interrupted(result):
        # it came after the time loop had ended: the results are written, now stop
        raise KeyboardInterrupt
    return result


def was_interrupted(result: SimulationResult) -> bool:
    """Whether SIGINT or SIGTERM (or Ctrl-C) ended the run (its ``stop_reason``)."""
    return result.message.startswith("interrupted")


def simulate(
    scenario: Scenario,
    progress: Callable[[float], None] | None = None,
    output: str | Path | None = None,
    checkpoint_every: float | None = None,
    flush_every: float = 5.0,
    series: Collection[str] | None = None,
) -> SimulationResult:
    """Run a scenario and return its results (one run: the run layer's).

    Parameters
    ----------
    scenario : Scenario
        A validated scenario (see :func:`varbeam.scenario.load_scenario`).
    progress : callable, optional
        Called with the simulated time (s) as the run advances.
    output : path, optional
        Write the results to this NetCDF file. While the run goes, ``output.partial``
        is rewritten every ``flush_every`` wall seconds and at every checkpoint; the
        final file is written atomically at the end.
    checkpoint_every : float, optional
        Store the integrator state every this many seconds of simulated time, so
        that :func:`resume` can continue a killed run (needs ``output``).
    flush_every : float
        Wall-clock seconds between rewrites of the partial file.
    series : collection of str, optional
        Compute only these time series (result variable names such as ``"tip_x"``,
        ``"theta"``; the length and its rate are always kept) and no
        ``system_frequency``: for many cheap runs of which only some outputs matter
        (error-estimate companions, parameter studies), where the energies and the
        power balance would be most of the cost. The kept series are computed exactly
        as in a full result. Not with ``output``.

    Returns
    -------
    SimulationResult
        Results up to the time reached. If the integration failed part-way the
        result holds everything computed before the failure and
        ``result.complete`` is False. Ctrl-C or SIGTERM during the time loop (in the
        main thread) ends the run at its last accepted step: the result holds every
        sample up to it, its ``stop_reason`` starts with "interrupted"
        (:func:`was_interrupted`), and ``output`` is written with a checkpoint there,
        from which :func:`resume` continues exactly as the uninterrupted run.

    Raises
    ------
    ScenarioError
        For a scenario with ``solver.tolerance``: that is a study of several runs
        (:func:`varbeam.simulate`, ``varbeam run``), not one run.
    KeyboardInterrupt
        For Ctrl-C or SIGTERM after the time loop (once ``output`` is written), and
        for a second one (at once; ``output.partial`` is then what is left).
    """
    if checkpoint_every is not None and not checkpoint_every > 0.0:
        raise ScenarioError(f"--checkpoint-every must be > 0 s, got {checkpoint_every}")
    if scenario.solver.tolerance is not None:
        raise ScenarioError(
            "solver.tolerance asks for a study of several runs: run the scenario with "
            "varbeam.simulate (varbeam.studies.accuracy.simulate) or varbeam run"
        )
    if output is not None:
        refuse_special(output)  # a FIFO or a device would be replaced at the end
    run = _prepare(scenario)
    if series is not None:
        selected_series(run.disc.system, series)  # unknown names refused before the run
    for note in run.notes:
        warnings.warn(note, stacklevel=2)
    check_run_cost(run.stepper, scenario, run.t_end)
    return _run(run, progress, output, checkpoint_every, flush_every, series=series)


def resume(
    path: str | Path,
    progress: Callable[[float], None] | None = None,
    flush_every: float = 5.0,
    max_wall: float | None = None,
) -> SimulationResult:
    """Continue a killed or interrupted run from the last checkpoint in ``path``.

    Reads ``path.partial`` (or ``path`` itself when the run ended incomplete), rebuilds
    the system and the integrator from the stored scenario and state, integrates to
    the end and writes the final ``path``. The result holds the whole run from t = 0,
    equal sample for sample (bit for bit) to the uninterrupted run's. Interrupts act
    as in :func:`simulate`. ``max_wall`` (s) replaces the stored scenario's
    ``solver.max_wall``.
    """
    from varbeam.scenario import parse_scenario

    ck = load_checkpoint(path)
    scenario = parse_scenario(ck.scenario_toml, f"{path} (stored scenario)")
    if max_wall is not None:
        scenario = modified(scenario, {"solver.max_wall": max_wall}, source="--max-wall")
    run = _prepare(scenario)
    # building the stepper made the same evaluations as in the original run; the
    # checkpoint's counters are absolute, so their excess is the earlier part's work
    built = run.stepper.stats
    run.stepper.load_state_dict(ck.state)
    restored = run.stepper.stats
    previous = dataclasses.replace(
        ck.raw,
        residual_evaluations=restored.residual_evaluations - built.residual_evaluations,
        jacobian_evaluations=restored.jacobian_evaluations - built.jacobian_evaluations,
    )
    check_run_cost(run.stepper, run.scenario, run.t_end)
    every = ck.attrs.get("checkpoint_every_s")
    return _run(
        run,
        progress,
        path,
        float(every) if every else None,
        flush_every,
        previous,
        checkpoint=ck.state,
    )
