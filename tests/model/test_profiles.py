import math

import numpy as np
import pytest

from varbeam.model import (
    ConstantRate,
    SmoothRamp,
    SpinUp,
    Tabulated,
    UserFunction,
    first_time_below,
)


def fd_derivatives(profile, t, h=1e-5):
    f = profile.value
    d1 = (f(t + h) - f(t - h)) / (2 * h)
    d2 = (f(t + h) - 2 * f(t) + f(t - h)) / h**2
    return d1, d2


@pytest.mark.parametrize(
    "profile",
    [
        ConstantRate(1.0, -0.1),
        SmoothRamp(1.0, 2.5, 3.0, start=0.5),
        SpinUp(0.2, 6.0, 15.0),
        Tabulated((0.0, 1.0, 2.0, 3.0, 4.0), (1.0, 1.1, 1.3, 1.2, 1.0)),
        UserFunction(lambda t: 1.0 + 0.1 * math.sin(2.0 * t)),
    ],
    ids=["constant", "ramp", "spin-up", "table", "user"],
)
def test_derivatives_are_consistent(profile):
    """rate and acceleration are the derivatives of the value (central differences)."""
    for t in np.linspace(0.3, 2.9, 14):
        _, df, ddf = profile.evaluate(float(t))
        d1, d2 = fd_derivatives(profile, float(t))
        assert df == pytest.approx(d1, rel=1e-6, abs=1e-8)
        assert ddf == pytest.approx(d2, rel=1e-3, abs=1e-4)
        # the named accessors are the same numbers (and not shadowed by a field)
        assert (profile.rate_at(float(t)), profile.acceleration_at(float(t))) == (df, ddf)


def test_smooth_ramp_is_c2_and_reaches_target():
    ramp = SmoothRamp(1.0, 0.4, 2.0, start=1.0)
    assert ramp.evaluate(0.5) == (1.0, 0.0, 0.0)
    assert ramp.evaluate(3.5) == (0.4, 0.0, 0.0)
    # continuity of value, rate and acceleration across both ends of the ramp
    for t in (1.0, 3.0):
        lo, hi = ramp.evaluate(t - 1e-9), ramp.evaluate(t + 1e-9)
        assert np.allclose(lo, hi, atol=1e-7)
    assert ramp.value(2.0) == pytest.approx(0.7)


def test_spin_up_reaches_final_rate_smoothly():
    spin = SpinUp(0.0, 6.0, 15.0)
    th, w, acc = spin.evaluate(15.0)
    assert w == pytest.approx(6.0)
    assert acc == pytest.approx(0.0, abs=1e-12)
    assert th == pytest.approx(6.0 * 7.5)
    assert spin.evaluate(20.0)[0] == pytest.approx(6.0 * (20.0 - 7.5))
    assert spin.evaluate(0.0) == (0.0, 0.0, 0.0)


def test_table_outside_range_is_refused():
    table = Tabulated((0.0, 1.0), (1.0, 2.0))
    with pytest.raises(ValueError, match="outside the table"):
        table.value(1.5)


def test_user_function_finite_difference_accuracy():
    prof = UserFunction(lambda t: math.exp(0.3 * t))
    f, df, ddf = prof.evaluate(1.0)
    assert df == pytest.approx(0.3 * f, rel=1e-11)
    assert ddf == pytest.approx(0.09 * f, rel=1e-8)


def test_first_time_below():
    prof = ConstantRate(1.0, -0.1)
    assert first_time_below(prof, 0.5, t_end=10.0) == pytest.approx(5.0, abs=1e-10)
    assert first_time_below(prof, 0.5, t_end=4.0) is None
    ramp = SmoothRamp(1.0, 0.2, 2.0)
    t = first_time_below(ramp, 0.6, t_end=3.0)
    assert ramp.value(t) == pytest.approx(0.6, abs=1e-9)
