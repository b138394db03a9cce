"""Stop messages name the run's own model and the quantity that crossed its limit
(issue 23, item 10).

They once said "the linear model" of a beam with the quadratic strain, "a beam too
soft" of a pendulum whirling as its length fell, and "a hub spinning this beam too
fast (linear FFRF ...)" of a hub at rest. Each variant below is a real stop, or the
cause function on the state that selects it.
"""

import functools
import math

import numpy as np
import pytest

from tests.helpers import scenario
from varbeam.assembly.modes import system_frequencies
from varbeam.run.causes import SPIN_SOFTENING, displacement_exceeded, likely_cause
from varbeam.run.simulation import build_system, simulate

#: A soft beam (E = 2e6 Pa, 100 times softer than the seed's) held level by a hub at
#: rest, quadratic strain: its weight bends it beyond 0.2 L within 0.2 s.
SOFT_HUB = {
    "beam": {"youngs_modulus": 2.0e6, "strain": "quadratic"},
    "length_profile": {"rate": 0.0},
    "support": {"kind": "hub", "angle": {"kind": "constant_rate", "initial": 0.0, "rate": 0.0}},
    "solver": {"t_end": 0.5},
    "output": {"snapshots": []},
}


def soft_hub_sag() -> float:
    """rho A g L^4 / (8 EI) of the soft beam (m): the cantilever's static tip deflection."""
    r, rho, E, L = 0.03, 2000.0, 2.0e6, 1.0
    area, inertia = math.pi * r**2, math.pi * r**4 / 4.0
    return rho * area * 9.81 * L**4 / (8.0 * E * inertia)


def test_the_displacement_limit_names_the_strain():
    linear = displacement_exceeded(0.25, 1.0, "linear")
    quadratic = displacement_exceeded(0.25, 1.0, "quadratic")
    for text in (linear, quadratic):
        assert text.startswith("elastic displacement 0.25 m, more than the limit 0.2 L = 0.2 m")
    assert "linear-strain beam (no geometric stiffening" in linear
    assert "quadratic strain" in quadratic and "linear" not in quadratic
    # a value just past its limit is shown with the digits that tell them apart
    close = displacement_exceeded(2.0004, 10.0, "linear")
    assert close.startswith("elastic displacement 2.0004 m, more than the limit 0.2 L = 2 m")


def test_a_soft_beam_on_a_hub_at_rest_is_too_soft_for_its_weight():
    """Before: "... of the linear model; likely cause: a hub spinning this beam too fast
    (the linear FFRF beam has no geometric stiffening)", for a quadratic strain and a
    hub that does not turn."""
    res = simulate(scenario("spaghetti", **SOFT_HUB))
    assert not res.complete
    message = res.message
    assert "left the model's range at t = 0.2 s: elastic displacement 0.211 m" in message
    assert "quadratic strain" in message and "linear" not in message
    assert "spinning" not in message and "hub turns" not in message
    assert "a beam too soft for its weight: held on a hub, gravity alone bends it" in message
    # the sag from the system's own first bending frequency, 1.5 g / omega_1^2, is the
    # cantilever's rho A g L^4 / (8 EI) = 5.45 m to the 3 digits shown (3.516^2 / 8
    # against the FE's omega_1, within 1e-4 at n = 5)
    assert f"1.5 g / omega_1^2 = {soft_hub_sag():.3g} m" in message
    assert "against the limit 0.2 L = 0.2 m" in message


@pytest.mark.filterwarnings("ignore:output.interval", "ignore:solver.step")
def test_a_pendulum_whirling_as_its_length_falls_outruns_its_step():
    """The seed pendulum reeled in at 0.5 m/s towards 5 mm: its rate grows as L^-3
    (its angular momentum is nearly kept) to 1e4 rad/s, several radians a step.
    Before: "likely cause: a beam too soft for the linear FFRF theory, ..."."""
    res = simulate(
        scenario(
            "spaghetti",
            beam={"strain": "quadratic"},
            length_profile={"rate": -0.5, "min_length": 0.005, "on_min_length": "stop"},
            solver={"t_end": 2.5},
            output={"snapshots": []},
        )
    )
    assert not res.complete
    message = res.message
    assert "quadratic strain" in message and "too soft" not in message
    assert "likely cause: a step too large for the motion: the frame turns at" in message
    assert "down from 1 m" in message and "more than 2 pi / 20 = 0.314 rad" in message
    # the rate the message reads is the stopping sample's, and it is past the limit
    rate = float(message.split("the frame turns at ")[1].split(" rad/s")[0])
    assert rate * 1e-3 > 2.0 * math.pi / 20.0
    assert np.max(np.abs(res["theta_rate"].values)) > 1e3  # the kept samples whirl too


def pin_system(strain: str):
    return build_system(scenario("spaghetti", beam={"strain": strain})).system


def test_a_free_frame_turning_faster_than_the_first_bending_mode_is_too_soft():
    system = pin_system("quadratic")
    first = system_frequencies(system, 1.0).first_elastic
    v = np.zeros(system.n_coordinates)
    v[system.coordinates.index("frame.theta")] = 2.0 * first
    cause = likely_cause(system, 0.0, v, step=None)  # adaptive: no step to blame
    assert cause.startswith("likely cause: a beam too soft for its motion: the frame turns at")
    assert f"above the first bending frequency {first:.4g} rad/s (L = 1 m)" in cause
    # with a fixed step the same rate is also too fast for it (0.14 rad a step at 1e-3
    # s is not, 2.9 at 2e-2 s is)
    assert "step too large" not in likely_cause(system, 0.0, v, step=1e-3)
    assert "a step too large for the motion" in likely_cause(system, 0.0, v, step=2e-2)


def test_without_a_matching_cause_the_message_describes_the_model():
    cause = likely_cause(pin_system("quadratic"), 0.0, None, step=1e-3)
    assert cause.startswith("likely cause: an unstable parameter set or a motion too fast")
    assert "beam.strain = 'quadratic', on a pin, first bending frequency" in cause
    assert "reduce solver.step" in cause
    hub = build_system(scenario("spaghetti", support=SOFT_HUB["support"])).system
    held = likely_cause(hub, 0.0, None, step=None)
    assert "beam.strain = 'linear', on a hub, hub at 0 rad/s" in held
    assert "hub turns" not in held and "spinning" not in held
    assert "tighten solver.rtol and solver.atol" in held


@pytest.mark.parametrize("fraction, named", [(0.6, False), (0.8, True)])
def test_a_linear_beam_on_a_spinning_hub_is_named_past_half_its_stiffness(fraction, named):
    """omega_1^2 - Omega^2: the spin has taken half the linear beam's chordwise stiffness
    at Omega = omega_1 / sqrt(2) = 0.707 omega_1."""
    fixed = {"rate": 0.0}
    base = scenario("spaghetti", support=SOFT_HUB["support"], length_profile=fixed)
    first = system_frequencies(build_system(base).system, 1.0).first_elastic
    rate = fraction * first
    spinning = {"kind": "hub", "angle": {"kind": "constant_rate", "initial": 0.0, "rate": rate}}
    system = build_system(scenario("spaghetti", support=spinning, length_profile=fixed)).system
    cause = likely_cause(system, 0.5, None, step=1e-3)
    assert (f"the hub turns at {rate:.4g} rad/s" in cause) is named
    if named:
        assert f"= {fraction**2:.0%} of the bending stiffness to the spin" in cause
        assert f"more than {SPIN_SOFTENING**2:.0%}" in cause
        assert "use beam.strain = 'quadratic'" in cause
    # the quadratic strain stiffens with the spin (Southwell): no such cause
    quadratic = scenario("spaghetti", beam={"strain": "quadratic"}, support=spinning)
    assert "hub turns" not in likely_cause(build_system(quadratic).system, 0.5, None, 1e-3)


def test_a_newton_failure_names_the_run_own_cause(monkeypatch):
    """Before: "; likely cause: the motion is too violent for the step ..., or an
    unstable model", whatever the model. Newton is given 1 iteration and 2 halvings,
    so that it fails at the first step of the soft beam on a hub at rest."""
    import varbeam.run.simulation as simulation
    from varbeam.integrate import GeneralizedAlphaOptions

    monkeypatch.setattr(
        simulation,
        "GeneralizedAlphaOptions",
        functools.partial(GeneralizedAlphaOptions, max_newton=1, max_halvings=2),
    )
    res = simulate(scenario("spaghetti", **SOFT_HUB))
    message = res.message
    assert message.startswith("Newton iterations did not converge at t = 0 s (step 0.00025 s ")
    assert "after 2 halvings); likely cause: a beam too soft for its weight" in message
    assert f"= {soft_hub_sag():.3g} m" in message and "linear" not in message
    assert res.dataset.attrs["step_halvings"] == 3  # the two halvings and the last failure
