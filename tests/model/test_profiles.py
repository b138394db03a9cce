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
from varbeam.model.profile_formulas import piecewise_state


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
        Tabulated((0.0, 1.0, 2.0, 3.0, 4.0), (1.0, 1.1, 1.3, 1.2, 1.0), "pchip"),
        Tabulated((0.0, 1.0, 2.0, 3.0, 4.0), (1.0, 1.1, 1.3, 1.2, 1.0), "smooth-step"),
        UserFunction(lambda t: 1.0 + 0.1 * math.sin(2.0 * t)),
    ],
    ids=["constant", "ramp", "spin-up", "table", "pchip", "smooth-step", "user"],
)
def test_derivatives_are_consistent(profile):
    """rate and acceleration are the derivatives of the value (central differences)."""
    # (off the table times: a pchip's f'' jumps there)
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


# A winch log: hold 1 m, pay out to 1.5 m, hold. A cubic spline makes something else of it.
WINCH = ((0.0, 1.0, 2.0, 3.0, 5.0), (1.0, 1.0, 1.5, 1.5, 1.5))


def test_a_spline_through_holds_dips_and_moves_at_the_start():
    """The default (unchanged): a C2 cubic spline, which misreads a hold/move/hold log."""
    from scipy.interpolate import CubicSpline

    spline = Tabulated(*WINCH)
    assert spline.interpolation == "spline"
    ref = CubicSpline(WINCH[0], WINCH[1], bc_type="not-a-knot")
    assert np.array_equal(spline.coefficients, ref.c) and np.array_equal(spline.breakpoints, ref.x)
    (t_min, f_min), (_, f_max) = spline.extremes()
    assert f_min == pytest.approx(0.8535, abs=1e-4) and t_min == pytest.approx(0.4538, abs=1e-4)
    assert f_max > 1.5 and spline.rate_at(0.0) == pytest.approx(-0.6912, abs=1e-4)


def test_pchip_stays_within_the_points_and_holds_still():
    p = Tabulated(*WINCH, interpolation="pchip")
    tt = np.linspace(0.0, 5.0, 5001)
    f = np.array([p.value(t) for t in tt])
    assert f.min() == 1.0 and f.max() == 1.5 and np.all(np.diff(f) >= -1e-15)  # monotone
    for t in (0.0, 0.5, 1.0, 3.0, 4.0, 5.0):  # the holds
        assert p.value(t) == pytest.approx(1.0 if t <= 1.0 else 1.5)
        assert p.rate_at(t) == 0.0
    assert p.coefficients.shape == (4, 4)  # cubic pieces


def test_smooth_step_blends_with_zero_rate_and_acceleration_at_every_point():
    p = Tabulated(*WINCH, interpolation="smooth-step")
    assert p.coefficients.shape == (6, 4)  # quintic pieces
    for t, v in zip(*WINCH, strict=True):
        f, df, ddf = p.evaluate(t)
        assert f == pytest.approx(v, abs=1e-15) and abs(df) < 1e-12 and abs(ddf) < 1e-12
    # f = v_k + (v_k+1 - v_k) s(tau), s = 10 tau^3 - 15 tau^4 + 6 tau^5, on [1, 2]
    for tau in (0.1, 0.25, 0.5, 0.8):
        s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        assert p.value(1.0 + tau) == pytest.approx(1.0 + 0.5 * s, abs=1e-14)
    # C2 across the interior points (one-sided limits agree)
    for t in WINCH[0][1:-1]:
        left, right = p.evaluate(t - 1e-7), p.evaluate(t + 1e-7)
        assert np.allclose(left, right, atol=1e-5)
    (_, f_min), (_, f_max) = p.extremes()
    assert (f_min, f_max) == (1.0, 1.5)
    # unequal intervals and a falling segment
    q = Tabulated((0.0, 0.3, 2.0), (2.0, 1.0, 1.7), interpolation="smooth-step")
    assert q.value(0.15) == pytest.approx(1.5) and q.value(1.15) == pytest.approx(1.35)
    d1, d2 = fd_derivatives(q, 1.0)
    assert q.rate_at(1.0) == pytest.approx(d1, rel=1e-6)
    assert q.acceleration_at(1.0) == pytest.approx(d2, rel=1e-4)


def test_unknown_interpolation_is_refused():
    with pytest.raises(ValueError, match="interpolation must be one of spline, pchip"):
        Tabulated(*WINCH, interpolation="cubic")


def test_min_length_check_finds_a_dip_between_samples():
    """The extrema of a table are candidates of the min-length search."""
    p = Tabulated(*WINCH)
    t_min = p.extremes()[0][0]
    assert np.min(np.abs(p.extrema_candidates(0.0, 5.0) - t_min)) == 0.0
    assert first_time_below(p, 0.86, 5.0) == pytest.approx(0.3524, abs=1e-4)
    assert first_time_below(Tabulated(*WINCH, interpolation="pchip"), 0.86, 5.0) is None


# ---------------------------------------------------------------------------
# the one evaluator of a piecewise polynomial (model and kernels call it)
# ---------------------------------------------------------------------------
X = np.array([0.0, 0.5, 2.0, 3.25])


def pieces(rows, seed=1):
    return np.ascontiguousarray(np.random.default_rng(seed).uniform(-2.0, 2.0, (rows, X.size - 1)))


@pytest.mark.parametrize("rows", [1, 2, 4, 6])
def test_piecewise_state_is_the_polynomial_and_its_two_derivatives(rows):
    """Against NumPy's polynomial arithmetic, piece by piece, in powers of (t - x_i)."""
    c = pieces(rows)
    for i in range(X.size - 1):
        poly = np.poly1d(c[:, i])
        for t in np.linspace(X[i], X[i + 1], 7)[:-1]:
            f, df, ddf, defined = piecewise_state(X, c, 0, X.size, 0, rows, float(t))
            s = t - X[i]
            assert defined
            expected = (poly(s), poly.deriv(1)(s), poly.deriv(2)(s))
            assert (f, df, ddf) == pytest.approx(expected, rel=1e-13, abs=1e-13)


def test_piecewise_state_derivatives_are_those_of_its_values():
    """Central differences of the value inside each piece."""
    c, h = pieces(6, seed=2), 1e-5
    for t in (0.2, 1.1, 1.9, 2.6):

        def f(u):
            return piecewise_state(X, c, 0, X.size, 0, 6, u)[0]

        _, df, ddf, _ = piecewise_state(X, c, 0, X.size, 0, 6, t)
        assert df == pytest.approx((f(t + h) - f(t - h)) / (2 * h), rel=1e-8)
        assert ddf == pytest.approx((f(t + h) - 2 * f(t) + f(t - h)) / h**2, rel=1e-4)


def test_piecewise_state_reads_one_table_among_several():
    """Offsets into concatenated arrays (as the kernels pack them): the same numbers."""
    c = pieces(4, seed=3)
    big_x = np.concatenate([[-7.0, -6.0], X, [9.0, 10.0, 11.0]])
    big_c = np.zeros((6, 1 + c.shape[1] + 2))
    big_c[:, 0], big_c[:, -2:] = 99.0, -99.0
    big_c[:4, 1 : 1 + c.shape[1]] = c
    for t in np.linspace(0.0, 3.25, 27):
        alone = piecewise_state(X, c, 0, X.size, 0, 4, float(t))
        assert piecewise_state(big_x, big_c, 2, X.size, 1, 4, float(t)) == alone


def test_the_out_of_table_rule():
    """Defined on [x_first, x_last] widened by 1e-12 max(1, |x_last|) s, the end pieces
    continued there; undefined beyond (NaN, False), where Tabulated.evaluate raises."""
    from varbeam.model.profile_formulas import TABLE_SLACK

    x = np.array([1.0, 3.0])
    c = np.array([[2.0], [5.0]])  # f = 5 + 2 (t - 1)
    slack = TABLE_SLACK * 3.0
    assert piecewise_state(x, c, 0, 2, 0, 2, 1.0 - 0.5 * slack) == (5.0 - slack, 2.0, 0.0, True)
    assert piecewise_state(x, c, 0, 2, 0, 2, 3.0 + 0.5 * slack)[3]
    for t in (1.0 - 2.0 * slack, 3.0 + 2.0 * slack, -1.0, 1e9):
        f, df, ddf, defined = piecewise_state(x, c, 0, 2, 0, 2, t)
        assert not defined and math.isnan(f) and math.isnan(df) and math.isnan(ddf)
    # a NaN time is not outside the table: NaN values, left to the non-finite checks
    f, _, _, defined = piecewise_state(x, c, 0, 2, 0, 2, math.nan)
    assert defined and math.isnan(f)
    table = Tabulated((1.0, 3.0), (5.0, 9.0))
    assert table.evaluate(3.0 + 0.5 * slack)[0] == pytest.approx(9.0)
    with pytest.raises(ValueError, match=r"time 3.0001 s is outside the table \[1.0, 3.0\] s"):
        table.evaluate(3.0001)


@pytest.mark.parametrize(
    ("interpolation", "continuous"), [("spline", 3), ("pchip", 2), ("smooth-step", 3)]
)
def test_continuity_at_the_breakpoints(interpolation, continuous):
    """A breakpoint belongs to the piece on its right, which starts at the table's value;
    the piece on its left ends there too, with the same rate (and, C2, acceleration)."""
    times, values = (0.0, 0.4, 1.0, 2.5, 3.0), (1.0, 1.2, 1.2, 0.7, 0.9)
    p = Tabulated(times, values, interpolation)
    x, c = p.breakpoints, p.coefficients
    for k, (t, v) in enumerate(zip(times, values, strict=True)):
        right = p.evaluate(t)
        assert right[0] == v if k < len(times) - 1 else right[0] == pytest.approx(v, abs=1e-14)
        if k == 0:
            continue
        # the left piece alone (a table of that one piece), at its right end
        piece = np.ascontiguousarray(c[:, k - 1 : k])
        left = piecewise_state(x[k - 1 : k + 1].copy(), piece, 0, 2, 0, c.shape[0], t)[:3]
        scale = (1.0, 1.0, 10.0)  # the acceleration sums larger terms
        for order in range(continuous):
            assert left[order] == pytest.approx(right[order], abs=1e-12 * scale[order])
    if interpolation == "pchip":  # C1 only: its acceleration jumps at a breakpoint
        left = piecewise_state(x[:2].copy(), np.ascontiguousarray(c[:, :1]), 0, 2, 0, 4, 0.4)
        assert abs(left[2] - p.evaluate(0.4)[2]) > 1e-3


# ---------------------------------------------------------------------------
# smoothing logged data, and the acceleration a table implies
# ---------------------------------------------------------------------------

#: A winch log: L(t) = 5 - 4 s(t / 4) with the cubic smoothstep s = 3 tau^2 - 2 tau^3,
#: sampled every 0.02 s with 5 mm of noise (sigma).
LOG_TIMES = np.linspace(0.0, 4.0, 201)
SIGMA = 0.005


def _log_curve(t):
    tau = np.asarray(t) / 4.0
    return 5.0 - 4.0 * tau**2 * (3.0 - 2.0 * tau), -(6.0 - 12.0 * tau) / 4.0  # L, L''


def test_smoothing_recovers_a_noisy_known_curve():
    """SciPy's smoothing spline with GCV on 201 points with sigma = 5 mm of noise: the
    curve within 0.5 sigma RMS and 2.5 sigma at worst. Over 50 noise seeds the worst
    were 0.43 sigma RMS and 2.1 sigma (the largest errors at the ends, where the
    natural spline's f'' = 0 and the curve's is not); the noise itself is sigma RMS.
    Its acceleration stays within 1.5 of the curve's (|L''| <= 1.5 m/s^2) where a
    spline through the noise reaches 190 m/s^2 and PCHIP 290 m/s^2."""
    from scipy.interpolate import make_smoothing_spline

    rng = np.random.default_rng(7)
    true, _ = _log_curve(LOG_TIMES)
    noisy = true + rng.normal(0.0, SIGMA, LOG_TIMES.size)
    p = Tabulated(tuple(LOG_TIMES), tuple(noisy), interpolation="smoothing")
    assert p.coefficients.shape == (4, 200)  # cubic pieces on the table's intervals
    tt = np.linspace(0.0, 4.0, 4001)
    f = np.array([p.evaluate(t) for t in tt])
    error = f[:, 0] - _log_curve(tt)[0]
    assert np.sqrt(np.mean(error**2)) < 0.5 * SIGMA and np.max(np.abs(error)) < 2.5 * SIGMA
    # the one evaluator of the tables reproduces SciPy's B-spline
    spline = make_smoothing_spline(LOG_TIMES, noisy)
    for order in range(3):
        assert np.allclose(f[:, order], spline(tt, order), rtol=0.0, atol=1e-9 * 10**order)
    assert np.max(np.abs(f[:, 2] - _log_curve(tt)[1])) < 1.5 + 1.5
    assert abs(Tabulated(tuple(LOG_TIMES), tuple(noisy)).acceleration_extreme()[1]) > 100.0
    # smoothed once per process: SciPy's GCV search is slow (Python loops, ~6 ms a point)
    from varbeam.model.profiles import _smoothing

    hits = _smoothing.cache_info().hits
    again = Tabulated(tuple(LOG_TIMES), tuple(noisy), interpolation="smoothing")
    assert _smoothing.cache_info().hits == hits + 1
    assert np.array_equal(again.coefficients, p.coefficients)
    # a given lam: 0 interpolates, a large one tends to the least-squares line
    exact = Tabulated(tuple(LOG_TIMES), tuple(noisy), interpolation="smoothing", smoothing=0.0)
    assert np.allclose([exact.value(t) for t in LOG_TIMES], noisy, atol=1e-9)
    stiff = Tabulated(tuple(LOG_TIMES), tuple(noisy), interpolation="smoothing", smoothing=1e6)
    assert abs(stiff.acceleration_extreme()[1]) < 1e-3


def test_smoothing_needs_five_points_and_its_key_needs_it():
    with pytest.raises(ValueError, match="needs at least 5 points, got 4"):
        Tabulated((0.0, 1.0, 2.0, 3.0), (0.0, 1.0, 1.0, 0.0), interpolation="smoothing")
    with pytest.raises(ValueError, match="smoothing is only used with interpolation"):
        Tabulated(*WINCH, interpolation="pchip", smoothing=1.0)


def test_acceleration_extreme_is_exact():
    """The quintic smooth-step of a step d over h peaks at |f''| = (10 / sqrt(3)) d / h^2,
    at tau = (3 -+ sqrt(3)) / 6 (the zeros of s''' = 60 (1 - 6 tau + 6 tau^2)); a
    PCHIP table's largest |f''| is a one-sided limit at a breakpoint."""
    p = Tabulated(*WINCH, interpolation="smooth-step")
    t, acc = p.acceleration_extreme()
    assert abs(acc) == pytest.approx(10.0 / math.sqrt(3.0) * 0.5, rel=1e-12)
    tau = (3.0 - math.copysign(math.sqrt(3.0), acc)) / 6.0  # + first, then -
    assert t == pytest.approx(1.0 + tau, rel=1e-12)
    q = Tabulated(*WINCH, interpolation="pchip")
    t, acc = q.acceleration_extreme()
    dense = [abs(q.acceleration_at(s)) for s in np.linspace(0.0, 5.0, 50001)]
    assert abs(acc) >= max(dense) - 1e-9 and t in WINCH[0]
