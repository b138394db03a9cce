"""CompiledGeneralizedAlpha reproduces the reference GeneralizedAlpha to round-off."""

from __future__ import annotations

import math

import numpy as np
import pytest

from varbeam.formulation.shape_integrals import project, shape_integrals
from varbeam.formulation.system import assemble
from varbeam.integrate import GeneralizedAlpha, GeneralizedAlphaOptions, StepFailure, integrate
from varbeam.integrate.compiled_alpha import CompiledGeneralizedAlpha, warm_up
from varbeam.model import (
    Beam,
    BeamModel,
    ConstantRate,
    HubSupport,
    InitialState,
    SpinUp,
    Tabulated,
    TipBody,
    UserFunction,
)

BEAM = Beam.circular(0.03, 2000.0, 2e8)
THETA0 = InitialState(theta=-5.0 * math.pi / 12.0)
T_END = 0.3
COUNTS = ("steps", "rejected_steps", "newton_iterations", "newton_failures", "factorizations")
# Accelerations carry the round-off of q times beta' ~ 1/(beta h^2) ~ 4e6, and the
# adaptive error estimate is built from them: step sizes (and times inside an
# adaptive run) agree to ~1e-9 relative, while q agrees to ~1e-14.
H_RTOL = 1e-6


@pytest.fixture(scope="module", autouse=True)
def _compiled() -> None:
    warm_up()  # compile (or load from the disk cache) outside the timed tests


def pendulum(speed: float = 0.1, **kwargs) -> BeamModel:
    """The paper's pendulum (Table 1) with n = 5 elements."""
    options = {"beam": BEAM, "length": ConstantRate(1.0, speed), "initial": THETA0, "elements": 5}
    options.update(kwargs)
    return BeamModel(**options)


def run_both(
    model: BeamModel,
    options: GeneralizedAlphaOptions,
    t_end: float = T_END,
    integrals=None,
    n_out: int = 31,
):
    """Integrate with both steppers; return (solution, stepper, system) for each."""
    out = []
    for cls in (GeneralizedAlpha, CompiledGeneralizedAlpha):
        system = assemble(model, integrals)
        q0, v0 = system.initial_state()
        stepper = cls(system, 0.0, q0, v0, options)
        solution = integrate(stepper, t_end, np.linspace(0.0, t_end, n_out))
        out.append((solution, stepper, system))
    return out


def assert_same_run(ref, com, q_tol: float = 1e-10) -> None:
    (rs, rst, rsys), (cs, cst, csys) = ref, com
    assert rs.complete and cs.complete, (rs.message, cs.message)
    assert rs.message == cs.message
    for name in COUNTS:
        assert getattr(cs.stats, name) == getattr(rs.stats, name), name
    assert cs.stats.smallest_step == pytest.approx(rs.stats.smallest_step, rel=H_RTOL)
    assert cs.stats.largest_step == pytest.approx(rs.stats.largest_step, rel=H_RTOL)
    assert (csys.counter.residuals, csys.counter.jacobians) == (
        rsys.counter.residuals,
        rsys.counter.jacobians,
    )
    assert cs.residual_evaluations == rs.residual_evaluations
    np.testing.assert_array_equal(cs.time, rs.time)
    np.testing.assert_allclose(cs.q, rs.q, rtol=0.0, atol=q_tol)
    np.testing.assert_allclose(cs.v, rs.v, rtol=0.0, atol=1e3 * q_tol)
    np.testing.assert_allclose(cs.lam, rs.lam, rtol=1e-8, atol=1e-8 * np.abs(rs.lam).max())
    # the Python-side state is the reference's (so step() and interpolate() still work)
    assert cst.t == pytest.approx(rst.t, rel=1e-12, abs=1e-14)
    assert cst.t_previous == pytest.approx(rst.t_previous, rel=H_RTOL)
    assert cst.h == pytest.approx(rst.h, rel=H_RTOL)
    assert (cst._last_h is None) == (rst._last_h is None)
    assert cst._last_h == pytest.approx(rst._last_h, rel=H_RTOL)
    np.testing.assert_allclose(cst.q, rst.q, atol=q_tol)
    np.testing.assert_allclose(cst._previous[1], rst._previous[1], atol=q_tol)
    assert cst._previous[0] == pytest.approx(rst._previous[0], rel=H_RTOL)
    scale = np.abs(rst.a).max()
    for name in ("a", "abar"):
        np.testing.assert_allclose(getattr(cst, name), getattr(rst, name), atol=1e-7 * scale)


@pytest.mark.parametrize("speed", [0.1, -0.1], ids=["spaghetti", "reverse"])
@pytest.mark.parametrize("adaptive", [False, True], ids=["fixed", "adaptive"])
def test_pendulum_matches_reference(speed: float, adaptive: bool) -> None:
    options = GeneralizedAlphaOptions(step=1e-3, adaptive=adaptive)
    ref, com = run_both(pendulum(speed), options)
    assert_same_run(ref, com)
    if adaptive:
        assert ref[0].stats.rejected_steps > 0  # the step control was exercised


def test_step_bounds_match_reference() -> None:
    """Loose tolerances: the adaptive step runs into max_step (and back)."""
    options = GeneralizedAlphaOptions(step=1e-4, adaptive=True, rtol=1e-2, atol=1e-3, max_step=4e-3)
    ref, com = run_both(pendulum(), options)
    assert ref[0].stats.largest_step == options.max_step
    assert_same_run(ref, com)


def test_tip_body_matches_reference() -> None:
    model = pendulum(tip=TipBody(mass=0.5, inertia=0.01, offset=0.1, angular_velocity=1.0))
    assert_same_run(*run_both(model, GeneralizedAlphaOptions(step=1e-3)))


def test_hub_spin_up_matches_reference() -> None:
    model = pendulum(support=HubSupport(SpinUp(0.0, 2.0, 0.2)))
    assert_same_run(*run_both(model, GeneralizedAlphaOptions(step=1e-3, adaptive=True)))


def test_tabulated_length_matches_reference() -> None:
    length = Tabulated((0.0, 0.1, 0.2, 0.35), (1.0, 1.01, 1.03, 1.02))
    model = pendulum(length=length)
    for adaptive in (False, True):
        options = GeneralizedAlphaOptions(step=1e-3, adaptive=adaptive)
        assert_same_run(*run_both(model, options))


def test_reduced_model_matches_reference() -> None:
    rng = np.random.default_rng(0)
    basis, _ = np.linalg.qr(rng.normal(size=(15, 2)))
    integrals = project(shape_integrals(5), basis)
    options = GeneralizedAlphaOptions(step=1e-3, adaptive=True)
    assert_same_run(*run_both(pendulum(), options, integrals=integrals))


def test_reference_step_continues_after_advance() -> None:
    """advance() leaves the state so that the inherited (Python) step() carries on."""
    options = GeneralizedAlphaOptions(step=1e-3, adaptive=True)
    steppers = []
    for cls in (GeneralizedAlpha, CompiledGeneralizedAlpha):
        system = assemble(pendulum())
        q0, v0 = system.initial_state()
        steppers.append(cls(system, 0.0, q0, v0, options))
    ref, com = steppers
    ref.advance(0.05, 1.0, np.array([]))
    com.advance(0.05, 1.0, np.array([]))
    for _ in range(5):
        ref.step(1.0)
        com.step(1.0)  # the reference implementation, from the compiled state
    np.testing.assert_allclose(com.q, ref.q, atol=1e-12)
    assert com.stats.steps == ref.stats.steps
    assert com.stats.newton_iterations == ref.stats.newton_iterations
    t_mid = 0.5 * (com.t_previous + com.t)
    for got, expected in zip(com.interpolate(t_mid)[:2], ref.interpolate(t_mid)[:2], strict=True):
        np.testing.assert_allclose(got, expected, atol=1e-9)
    # and back to the compiled loop from the Python state
    ref.advance(0.08, 1.0, np.array([]))
    com.advance(0.08, 1.0, np.array([]))
    np.testing.assert_allclose(com.q, ref.q, atol=1e-12)
    assert com.stats.newton_iterations == ref.stats.newton_iterations


def test_sampling_survives_a_small_buffer() -> None:
    """The sample buffer refills when more samples are due than it holds."""
    options = GeneralizedAlphaOptions(step=1e-3)
    times = np.linspace(0.0, 0.02, 81)  # 4 samples per step
    samples = []
    for capacity in (None, 1):
        system = assemble(pendulum())
        q0, v0 = system.initial_state()
        stepper = CompiledGeneralizedAlpha(system, 0.0, q0, v0, options)
        stepper._sample_capacity = capacity
        samples.append(integrate(stepper, 0.02, times))
    np.testing.assert_array_equal(samples[0].q, samples[1].q)
    np.testing.assert_array_equal(samples[0].lam, samples[1].lam)
    assert samples[1].q.shape == (81, 18)


def test_newton_failure_matches_reference() -> None:
    """One Newton iteration never converges: halvings, then StepFailure with samples."""
    options = GeneralizedAlphaOptions(step=1e-3, max_newton=1, max_halvings=2)
    results = []
    for cls in (GeneralizedAlpha, CompiledGeneralizedAlpha):
        system = assemble(pendulum())
        q0, v0 = system.initial_state()
        stepper = cls(system, 0.0, q0, v0, options)
        with pytest.raises(StepFailure) as info:
            stepper.advance(0.01, 0.01, np.array([0.0, 0.01]))
        results.append((str(info.value), info.value.samples, stepper, system))
    (rmsg, rsamp, rst, rsys), (cmsg, csamp, cst, csys) = results
    assert cmsg == rmsg
    assert "did not converge" in cmsg
    assert len(csamp) == len(rsamp)
    for name in COUNTS:
        assert getattr(cst.stats, name) == getattr(rst.stats, name), name
    assert csys.counter.residuals == rsys.counter.residuals
    assert cst.t == rst.t == 0.0
    np.testing.assert_array_equal(cst.q, rst.q)


def test_table_end_raises_like_reference() -> None:
    """Leaving a Tabulated length profile raises the reference's ValueError."""
    model = pendulum(length=Tabulated((0.0, 0.01, 0.02), (1.0, 1.001, 1.003)))
    errors = []
    for cls in (GeneralizedAlpha, CompiledGeneralizedAlpha):
        system = assemble(model)
        q0, v0 = system.initial_state()
        stepper = cls(system, 0.0, q0, v0, GeneralizedAlphaOptions(step=1.5e-3))
        with pytest.raises(ValueError, match="outside the table") as info:
            stepper.advance(0.05, 0.05, np.array([]))
        errors.append((str(info.value), stepper.t, stepper.stats.steps, system.counter.residuals))
    assert errors[1] == errors[0]


def test_settings_and_unsupported_models() -> None:
    system = assemble(pendulum())
    q0, v0 = system.initial_state()
    options = GeneralizedAlphaOptions(step=2e-3, adaptive=True)
    ref = GeneralizedAlpha(system, 0.0, q0, v0, options).settings
    com = CompiledGeneralizedAlpha(system, 0.0, q0, v0, options).settings
    assert com.pop("backend") == "compiled"
    assert com == ref
    user = pendulum(length=UserFunction(lambda t: 1.0 + 0.1 * t))
    system = assemble(user)
    q0, v0 = system.initial_state()
    with pytest.raises(NotImplementedError, match="UserFunction"):
        CompiledGeneralizedAlpha(system, 0.0, q0, v0, options)
