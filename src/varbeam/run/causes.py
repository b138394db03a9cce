"""Why a run stopped: each stop message built from the run's own model and state.

A run stops when a sample leaves the model's range (the
:class:`~varbeam.run.simulation.DivergenceGuard`) or when Newton's iterations fail
after every halving of the step.
The message names the quantity that crossed its limit, with its value and the limit
(:func:`displacement_exceeded`, :func:`energy_exceeded`), and then the likely cause
(:func:`likely_cause`), chosen from what the run's model is (its strain, its
support, its hub's rate) and what its state was at the stop (the length, the
frame's rate), never a fixed guess:

* the linear strain (no geometric stiffening) beyond its reach: a hub turning
  faster than 1 / sqrt(2) of the first bending frequency at the current length (the
  spin has taken half the chordwise stiffness, omega_1^2 - Omega^2), or a beam that
  is statically unstable under its loads at that length; the cure is
  ``beam.strain = 'quadratic'``;
* a motion too fast for the fixed step: the frame turning more than 2 pi / 20 rad
  a step (the 20 steps a period the step check asks of the pendulum), as a pendulum
  does that whirls while its length falls;
* a beam too soft for its loads: a free frame turning faster than the first bending
  frequency, or, with the angle held (a hub), gravity alone bending it by
  1.5 g / omega_1^2 (a uniform cantilever's static tip deflection,
  rho A g L^4 / (8 EI), in terms of omega_1^2 = 12.36 EI / (rho A L^4)) beyond half
  the displacement limit;
* otherwise an unstable parameter set, or a step too large, said with the numbers.

The frequencies are those of the step checks
(:func:`varbeam.assembly.modes.system_frequencies`, the straight beam held at the
stop's length, cached on the system); a length where they cannot be found leaves
their causes out.
"""

from __future__ import annotations

import math

import numpy as np

from varbeam.assembly.modes import system_frequencies
from varbeam.assembly.system import AssembledSystem

__all__ = [
    "DISPLACEMENT_LIMIT",
    "ENERGY_FACTOR",
    "SPIN_SOFTENING",
    "STEPS_PER_TURN",
    "displacement_exceeded",
    "energy_exceeded",
    "likely_cause",
    "model_range",
]

#: Largest elastic displacement (``|u|`` or ``|w|`` at a node) the floating-frame beam is
#: trusted with, as a fraction of the current length. Its elastic rotations must stay
#: small: the terms its strain and curvature drop are of relative size (w/L)^2, 1 % at
#: 0.1 L and 4 % at 0.2 L, and grow quadratically beyond (the linear strain drops the
#: geometric stiffening besides). 0.1 L would stop ordinary runs: the seed beam held
#: horizontal by a hub, started undeformed, overshoots its static sag (0.055 L) to
#: 0.11 L. A diverging run passes 0.2 L within a fraction of a second of 0.1 L (the
#: Kane-Ryan-Banerjee spin-up: 0.5 s).
DISPLACEMENT_LIMIT = 0.2
#: Largest kinetic plus strain energy, in units of the energy the problem can put in.
ENERGY_FACTOR = 100.0
#: Fixed steps a turn of the frame needs, as the step check asks of a pendulum period
#: (:data:`varbeam.run.simulation.PENDULUM_STEPS`).
STEPS_PER_TURN = 20
#: Hub rate, in units of the first bending frequency, past which the linear strain's
#: loss of stiffness to the spin is named: the chordwise stiffness omega_1^2 - Omega^2
#: has lost half at Omega = omega_1 / sqrt(2) (the Kane-Ryan-Banerjee spin-up leaves the
#: range at Omega = 0.88 omega_1).
SPIN_SOFTENING = 1.0 / math.sqrt(2.0)
#: The static deflection of a uniform cantilever under its weight, in units of
#: g / omega_1^2: rho A g L^4 / (8 EI) with omega_1^2 = 3.516^2 EI / (rho A L^4).
_GRAVITY_SAG = 3.516**2 / 8.0


def model_range(strain: str) -> str:
    """What the displacement limit bounds, for the beam's strain.

    Parameters
    ----------
    strain : str
        ``beam.strain``: ``"linear"`` or ``"quadratic"``.
    """
    if strain == "linear":
        return (
            "outside the small-deformation range of the linear-strain beam (no geometric "
            "stiffening; the terms it drops are of relative size (w/L)^2)"
        )
    return (
        "outside the range of the floating-frame beam with the quadratic strain (small "
        "elastic rotations: the terms it drops are of relative size (w/L)^2)"
    )


def displacement_exceeded(displacement: float, length: float, strain: str) -> str:
    """The elastic displacement that crossed the limit, with the limit and the model.

    Parameters
    ----------
    displacement : float
        The largest ``|u|``, ``|w|`` over the nodes (m).
    length : float
        L (m) at the sample.
    strain : str
        ``beam.strain``.
    """
    limit = DISPLACEMENT_LIMIT * length
    value, bound = _apart(displacement, limit)
    return (
        f"elastic displacement {value} m, more than the limit "
        f"{DISPLACEMENT_LIMIT:g} L = {bound} m (L = {length:.4g} m): {model_range(strain)}"
    )


def _apart(value: float, limit: float) -> tuple[str, str]:
    """``value`` and ``limit`` with 3 significant digits, or as many more (up to 9) as
    tell them apart (2.0004 m past a limit of 2 m is not "2 m, more than 2 m")."""
    for digits in range(3, 10):
        shown = f"{value:.{digits}g}", f"{limit:.{digits}g}"
        if shown[0] != shown[1]:
            return shown
    return shown


def energy_exceeded(energy: float, scale: float, factor: float = ENERGY_FACTOR) -> str:
    """The kinetic plus strain energy that crossed the limit, with the limit.

    Parameters
    ----------
    energy : float
        Kinetic plus strain energy of the sample (J).
    scale : float
        The energy the problem can put in (J).
    factor : float
        The limit in units of ``scale``.
    """
    return (
        f"kinetic plus strain energy {energy:.3g} J, more than the limit {factor * scale:.3g} J "
        f"({factor:g} times the {scale:.3g} J the problem can put in)"
    )


def _support(model) -> str:
    """How the root is held, in words, with the hub's kind of motion."""
    kind = model.support.kind
    if kind == "pin":
        return "on a pin"
    held = "frame.theta" in model.support.prescribed()
    return {"hub": "on a hub", "trolley": "on a trolley" + (" hub" if held else "")}[kind]


def _longest(model, t: float) -> float:
    """The longest L (m) over [0, t]."""
    return max(model.length.value(float(s)) for s in np.linspace(0.0, max(t, 0.0), 201))


def likely_cause(
    system: AssembledSystem,
    t: float,
    velocity: np.ndarray | None = None,
    step: float | None = None,
) -> str:
    """The likely cause of a stop at time ``t``, from the run's model and state.

    Parameters
    ----------
    system : AssembledSystem
        The system integrated.
    t : float
        The time of the stop (s).
    velocity : ndarray, optional
        The generalized velocities there (m/s, rad/s); without them (or non-finite)
        the frame's rate is that of a prescribed angle, if any.
    step : float, optional
        The fixed step (s); None for adaptive steps and Radau.

    Returns
    -------
    str
        ``"likely cause: ..."``, one or more causes with their numbers and the setting
        that changes them.
    """
    model = system.model
    strain = model.beam.strain
    length = max(model.length.value(float(t)), model.min_length)
    longest = _longest(model, t)
    angle = model.support.prescribed().get("frame.theta")
    hub_rate = abs(angle.rate_at(float(t))) if angle is not None else None
    rate = hub_rate
    if velocity is not None and np.all(np.isfinite(velocity)):
        rate = abs(float(velocity[system.coordinates.index("frame.theta")]))
    try:
        found = system_frequencies(system, length)
        first, unstable = found.first_elastic, found.unstable
    except (ValueError, ArithmeticError, np.linalg.LinAlgError):
        first, unstable = math.inf, 0
    at = f"L = {length:.4g} m"
    if length < 0.5 * longest:
        at += f", down from {longest:.4g} m"
    causes = []
    if (
        strain == "linear"
        and hub_rate
        and math.isfinite(first)
        and hub_rate > SPIN_SOFTENING * first
    ):
        lost = min((hub_rate / first) ** 2, 1.0)
        causes.append(
            f"the hub turns at {hub_rate:.4g} rad/s against the first bending frequency "
            f"{first:.4g} rad/s ({at}): the linear strain (no geometric stiffening) loses "
            f"(Omega / omega_1)^2 = {lost:.0%} of the bending stiffness to the spin (more than "
            f"{SPIN_SOFTENING**2:.0%}; all of it at Omega = omega_1); use beam.strain = 'quadratic'"
        )
    elif strain == "linear" and unstable:
        causes.append(
            f"with the linear strain (no geometric stiffening) the beam under its loads is "
            f"statically unstable at {at}; use beam.strain = 'quadratic'"
        )
    if step is not None and rate is not None:
        per_step = rate * step
        allowed = 2.0 * math.pi / STEPS_PER_TURN
        if per_step > allowed:
            causes.append(
                f"a step too large for the motion: the frame turns at {rate:.4g} rad/s "
                f"({at}), {per_step:.3g} rad a step of {step:g} s, more than "
                f"2 pi / {STEPS_PER_TURN} = {allowed:.3g} rad; use solver.step <= "
                f"{allowed / rate:.3g} s or solver.adaptive = true"
            )
    if not causes and math.isfinite(first):
        g = float(np.hypot(*model.gravity))
        sag = _GRAVITY_SAG * g / first**2
        if angle is None and rate is not None and rate > first:
            causes.append(
                f"a beam too soft for its motion: the frame turns at {rate:.4g} rad/s, above "
                f"the first bending frequency {first:.4g} rad/s ({at})"
            )
        elif angle is not None and sag > 0.5 * DISPLACEMENT_LIMIT * length:
            causes.append(
                f"a beam too soft for its weight: held {_support(model)}, gravity alone "
                f"bends it by about 1.5 g / omega_1^2 = {sag:.3g} m (first bending frequency "
                f"omega_1 = {first:.4g} rad/s, {at}), against the limit "
                f"{DISPLACEMENT_LIMIT:g} L = {DISPLACEMENT_LIMIT * length:.3g} m"
            )
    if not causes:
        described = [f"beam.strain = '{strain}'", _support(model)]
        if hub_rate is not None:
            described.append(f"hub at {hub_rate:.4g} rad/s")
        if math.isfinite(first):
            described.append(f"first bending frequency {first:.4g} rad/s at {at}")
        fix = (
            "reduce solver.step or use solver.adaptive = true"
            if step is not None
            else "tighten solver.rtol and solver.atol"
        )
        causes.append(
            f"an unstable parameter set or a motion too fast for the step ({fix}); the run's "
            f"model: {', '.join(described)}"
        )
    return "likely cause: " + "; or ".join(causes)
