"""Prescribed scalar motions of time: beam length L(t) and hub angle theta(t).

A profile returns its value and its first two time derivatives. The beam length
enters the equations of motion through L, dL/dt and d2L/dt2, and a prescribed hub
angle through theta, dtheta/dt and d2theta/dt2, so every profile must be at least
twice differentiable where it is used.

The classes here describe the motion only; they know nothing of beams. Their
formulas, and the one evaluator of a tabulated profile's piecewise polynomial, are
in :mod:`varbeam.model.profile_formulas`, which the compiled kernels compile too, so
that each is written once.
"""

from __future__ import annotations

import functools
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from varbeam.model.profile_formulas import (
    constant_rate_state,
    piecewise_state,
    smooth_ramp_state,
    spin_up_state,
)

__all__ = [
    "INTERPOLATIONS",
    "SMOOTHING_POINTS",
    "ConstantRate",
    "LengthProfile",
    "Profile",
    "SmoothRamp",
    "SpinUp",
    "Tabulated",
    "UserFunction",
    "first_time_below",
]


class Profile(ABC):
    """A scalar function of time f(t) with its first two derivatives.

    Subclasses implement :meth:`evaluate`. Units follow the quantity described:
    metres for a length profile, radians for an angle profile, time in seconds.
    """

    @abstractmethod
    def evaluate(self, t: float) -> tuple[float, float, float]:
        """Return ``(f, df/dt, d2f/dt2)`` at time ``t`` (s)."""

    def value(self, t: float) -> float:
        """Value f(t)."""
        return self.evaluate(t)[0]

    # Named ``*_at`` because ``rate`` is a parameter of ConstantRate: a method of
    # the same name would be shadowed by the dataclass field.
    def rate_at(self, t: float) -> float:
        """First derivative df/dt (unit per second)."""
        return self.evaluate(t)[1]

    def acceleration_at(self, t: float) -> float:
        """Second derivative d2f/dt2 (unit per second squared)."""
        return self.evaluate(t)[2]

    def extrema_candidates(self, t_start: float, t_end: float) -> np.ndarray:
        """Times at which the minimum over ``[t_start, t_end]`` may occur.

        The default samples the interval densely; profiles with a closed form
        override it with the exact candidates.
        """
        return np.linspace(t_start, t_end, 2001)


# The name used throughout the documentation for a profile of the beam length.
LengthProfile = Profile


@dataclass(frozen=True)
class ConstantRate(Profile):
    """f(t) = initial + rate * t: the paper's constant extrusion speed V.

    Parameters
    ----------
    initial : float
        Value at t = 0 (m for a length, rad for an angle).
    rate : float
        Constant rate (m/s or rad/s).
    """

    initial: float
    rate: float

    def evaluate(self, t: float) -> tuple[float, float, float]:
        return constant_rate_state(self.initial, self.rate, t)

    def extrema_candidates(self, t_start: float, t_end: float) -> np.ndarray:
        return np.array([t_start, t_end])


@dataclass(frozen=True)
class SmoothRamp(Profile):
    """A C2-continuous transition from ``initial`` to ``target`` over ``duration``.

    f(t) = initial + (target - initial) s((t - start) / duration), with the quintic
    smoothstep s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, so rate and acceleration are
    zero at both ends of the ramp.

    Parameters
    ----------
    initial, target : float
        Values before and after the ramp (m or rad).
    duration : float
        Ramp duration (s), > 0.
    start : float
        Time at which the ramp starts (s).
    """

    initial: float
    target: float
    duration: float
    start: float = 0.0

    def __post_init__(self) -> None:
        if not self.duration > 0.0:
            raise ValueError(f"duration must be > 0 s, got {self.duration}")

    def evaluate(self, t: float) -> tuple[float, float, float]:
        return smooth_ramp_state(self.initial, self.target, self.duration, self.start, t)

    def extrema_candidates(self, t_start: float, t_end: float) -> np.ndarray:
        return np.array([t_start, t_end, min(max(self.start + self.duration, t_start), t_end)])


@dataclass(frozen=True)
class SpinUp(Profile):
    """Hub angle of the classic spin-up manoeuvre (Kane, Ryan and Banerjee 1987).

    The angular rate rises smoothly from 0 to ``final_rate`` over ``duration``::

        theta(t) = initial + (W/T) (t^2/2 + (T/2pi)^2 (cos(2 pi t/T) - 1)),   t < T
        theta(t) = initial + W (t - T/2),                                      t >= T

    so the angular acceleration (W/T)(1 - cos(2 pi t/T)) is continuous.

    Parameters
    ----------
    initial : float
        Angle at t = 0 (rad).
    final_rate : float
        Angular rate reached at the end of the spin-up (rad/s).
    duration : float
        Spin-up time T (s), > 0.
    """

    initial: float
    final_rate: float
    duration: float

    def __post_init__(self) -> None:
        if not self.duration > 0.0:
            raise ValueError(f"duration must be > 0 s, got {self.duration}")

    def evaluate(self, t: float) -> tuple[float, float, float]:
        return spin_up_state(self.initial, self.final_rate, self.duration, t)


#: How a :class:`Tabulated` profile interpolates between its points.
INTERPOLATIONS = ("spline", "pchip", "smooth-step", "smoothing")

#: The fewest points SciPy's smoothing spline takes.
SMOOTHING_POINTS = 5


def smooth_step_coefficients(times: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Quintic blends between consecutive points: coefficients (6, n) of a piecewise polynomial.

    On [t_k, t_k+1]: f = v_k + (v_k+1 - v_k) s(tau), tau = (t - t_k) / h_k, with
    s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, so the rate and the acceleration are
    zero at every point (C2, monotone between points). Column k holds the
    coefficients of powers of (t - t_k), highest first (SciPy's ``PPoly`` layout).
    """
    h = np.diff(times)
    d = np.diff(values)
    c = np.zeros((6, h.size))
    c[0] = 6.0 * d / h**5
    c[1] = -15.0 * d / h**4
    c[2] = 10.0 * d / h**3
    c[5] = values[:-1]
    return c


def smoothing_coefficients(
    times: np.ndarray, values: np.ndarray, smoothing: float | None
) -> tuple[np.ndarray, np.ndarray]:
    """The smoothing spline of logged data: (breakpoints, coefficients (4, n)).

    SciPy's :func:`~scipy.interpolate.make_smoothing_spline` minimises
    sum_i (y_i - f(t_i))^2 + lam integral f''(t)^2 dt over cubic splines with knots at
    the table's times; ``smoothing`` is lam (s^3: the residuals are in the value's unit
    squared, the penalty in that unit squared per s^3), None: chosen by generalised
    cross-validation (GCV). The B-spline is converted to the piecewise polynomial on the
    table's intervals (SciPy's ``PPoly`` layout; the repeated end knots give empty
    pieces, dropped), so that it is evaluated by the same one evaluator as the other
    tables.

    SciPy's GCV search runs Python loops, about 6 ms a point (6 s for 1,000 points, a
    minute for 10,000; a given lam takes 0.1 ms a point), so the result is kept for
    the process: a scenario's table is smoothed once however often it is read.
    """
    t = np.ascontiguousarray(times, dtype=float)
    v = np.ascontiguousarray(values, dtype=float)
    lam = None if smoothing is None else float(smoothing)
    return _smoothing(t.tobytes(), v.tobytes(), lam)


@functools.lru_cache(maxsize=64)
def _smoothing(times: bytes, values: bytes, lam: float | None) -> tuple[np.ndarray, np.ndarray]:
    from scipy.interpolate import PPoly, make_smoothing_spline

    t, v = np.frombuffer(times), np.frombuffer(values)
    spline = make_smoothing_spline(t, v, lam=lam)
    pp = PPoly.from_spline(spline, extrapolate=False)
    keep = np.diff(pp.x) > 0.0
    x = np.concatenate([pp.x[:-1][keep], pp.x[-1:]])
    c = np.array(pp.c[:, keep], order="C")
    x.flags.writeable = c.flags.writeable = False  # shared by every table of this data
    return x, c


@dataclass(frozen=True)
class Tabulated(Profile):
    """A profile given by a table of (time, value) pairs and an interpolation.

    Parameters
    ----------
    times : sequence of float
        Strictly increasing sample times (s); at least 2.
    values : sequence of float
        Values at those times (m or rad, or the unit of the quantity).
    interpolation : {"spline", "pchip", "smooth-step", "smoothing"}
        ``"spline"`` (default): a C2 cubic spline (not-a-knot, natural below 4
        points); smooth, but it can overshoot between points (a hold can dip).
        ``"pchip"``: SciPy's monotone piecewise cubic Hermite interpolant (C1): it
        never leaves the range of neighbouring points; for logged data.
        ``"smooth-step"``: quintic blends with zero rate and acceleration at every
        point (C2); for hold / move / hold programmes.
        ``"smoothing"``: a C2 cubic smoothing spline (SciPy's
        ``make_smoothing_spline``) that does not pass through the points: for noisy
        logged data, whose differences a run would otherwise take as accelerations;
        at least 5 points.
    smoothing : float, optional
        With ``"smoothing"``: the penalty lam on integral f''(t)^2 dt (s^3, >= 0; 0
        interpolates, larger is smoother); None (default): chosen by generalised
        cross-validation. Not used otherwise.

    Notes
    -----
    The interpolant is a piecewise polynomial (:attr:`breakpoints`,
    :attr:`coefficients`); SciPy computes the coefficients once, here. Every value
    is then computed by :func:`~varbeam.model.profile_formulas.piecewise_state`, the
    function the compiled kernels evaluate the same arrays with. Outside the table
    the profile is not defined: :meth:`evaluate` raises, and the scenario check
    refuses a run that would leave the table.
    """

    times: tuple[float, ...]
    values: tuple[float, ...]
    interpolation: str = "spline"
    smoothing: float | None = None
    _x: np.ndarray = field(init=False, repr=False, compare=False)
    _c: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        from scipy.interpolate import CubicSpline, PchipInterpolator

        t = np.asarray(self.times, dtype=float)
        v = np.asarray(self.values, dtype=float)
        if t.ndim != 1 or t.size < 2 or t.shape != v.shape:
            raise ValueError("times and values must be 1-D sequences of equal length >= 2")
        if not np.all(np.diff(t) > 0.0):
            raise ValueError("times must be strictly increasing")
        if self.smoothing is not None and self.interpolation != "smoothing":
            raise ValueError("smoothing is only used with interpolation = 'smoothing'")
        if self.interpolation == "smoothing":
            if t.size < SMOOTHING_POINTS:
                raise ValueError(
                    f"interpolation = 'smoothing' needs at least {SMOOTHING_POINTS} points, "
                    f"got {t.size}"
                )
            if self.smoothing is not None and not self.smoothing >= 0.0:
                raise ValueError(f"smoothing must be >= 0, got {self.smoothing}")
            t, c = smoothing_coefficients(t, v, self.smoothing)
        elif self.interpolation == "spline":
            bc = "not-a-knot" if t.size >= 4 else "natural"
            c = CubicSpline(t, v, bc_type=bc).c
        elif self.interpolation == "pchip":
            c = PchipInterpolator(t, v).c
        elif self.interpolation == "smooth-step":
            c = smooth_step_coefficients(t, v)
        else:
            raise ValueError(
                f"interpolation must be one of {', '.join(INTERPOLATIONS)}, "
                f"got {self.interpolation!r}"
            )
        # read-only: the profile is immutable, and the kernels receive copies of these
        x, c = np.array(t, dtype=float), np.array(c, dtype=float, order="C")
        x.flags.writeable = c.flags.writeable = False
        object.__setattr__(self, "_x", x)
        object.__setattr__(self, "_c", c)

    @property
    def breakpoints(self) -> np.ndarray:
        """The pieces' ends (s): the table's times, shape (n + 1,)."""
        return self._x

    @property
    def coefficients(self) -> np.ndarray:
        """Coefficients of the n pieces, shape (rows, n): powers of (t - t_k), highest first.

        4 rows (cubic) for ``"spline"``, ``"pchip"`` and ``"smoothing"``, 6 (quintic) for
        ``"smooth-step"``; the layout of SciPy's ``PPoly.c``.
        """
        return self._c

    @property
    def t_first(self) -> float:
        return float(self.times[0])

    @property
    def t_last(self) -> float:
        return float(self.times[-1])

    def evaluate(self, t: float) -> tuple[float, float, float]:
        x, c = self._x, self._c
        f, df, ddf, defined = piecewise_state(x, c, 0, x.size, 0, c.shape[0], float(t))
        if not defined:
            raise ValueError(f"time {t} s is outside the table [{self.t_first}, {self.t_last}] s")
        return f, df, ddf

    def stationary_times(self) -> np.ndarray:
        """The table times and the interior zeros of df/dt: where f has its extrema."""
        from scipy.interpolate import PPoly

        # SciPy finds the roots of the derivative's pieces; it evaluates nothing here
        rate = PPoly(self._c, self._x, extrapolate=False).derivative()
        roots = np.asarray(rate.roots(extrapolate=False), dtype=float)
        inside = roots[np.isfinite(roots)]
        inside = inside[(inside >= self.t_first) & (inside <= self.t_last)]
        return np.union1d(self._x, inside)

    def acceleration_extreme(self) -> tuple[float, float]:
        """(t, f'') where ``|f''|`` is largest over the table (s, unit/s^2).

        Exact for the piecewise polynomial: the second derivative at both ends of every
        piece (its one-sided limits, where a C1 table jumps) and at the interior zeros of
        the third derivative (a quintic smooth-step's peaks).
        """
        from scipy.interpolate import PPoly

        x = self._x
        acc = PPoly(self._c, x, extrapolate=False).derivative(2)
        rows, h = acc.c.shape[0], np.diff(x)
        ends = sum(acc.c[m] * h ** (rows - 1 - m) for m in range(rows))
        times = np.concatenate([x[:-1], x[1:]])
        values = np.concatenate([acc.c[-1], ends])
        if rows > 2:  # f'' of a quintic piece has interior extrema
            roots = np.asarray(acc.derivative().roots(extrapolate=False), dtype=float)
            roots = roots[np.isfinite(roots) & (roots > x[0]) & (roots < x[-1])]
            times = np.concatenate([times, roots])
            values = np.concatenate([values, acc(roots)])
        k = int(np.argmax(np.abs(values)))
        return float(times[k]), float(values[k])

    def extremes(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """((t, f) at the minimum, (t, f) at the maximum) of the interpolant over the table."""
        t = self.stationary_times()
        f = np.array([self.value(float(s)) for s in t])
        lo, hi = int(np.argmin(f)), int(np.argmax(f))
        return (float(t[lo]), float(f[lo])), (float(t[hi]), float(f[hi]))

    def extrema_candidates(self, t_start: float, t_end: float) -> np.ndarray:
        t = self.stationary_times()
        inside = t[(t >= t_start) & (t <= t_end)]
        return np.union1d(
            np.linspace(t_start, t_end, 2001), np.concatenate([[t_start, t_end], inside])
        )


@dataclass(frozen=True)
class UserFunction(Profile):
    """A profile from Python callables.

    Parameters
    ----------
    function : callable
        f(t) (m or rad).
    derivative, second_derivative : callable, optional
        df/dt and d2f/dt2. When omitted they are computed by a five-point central
        difference with step ``fd_step`` (s); the truncation error is
        O(fd_step^4 f^(5)), about 1e-12 relative for a profile that varies on a
        time scale of a second with the default step.
    fd_step : float
        Finite-difference step (s).
    """

    function: Callable[[float], float]
    derivative: Callable[[float], float] | None = None
    second_derivative: Callable[[float], float] | None = None
    fd_step: float = 1e-3

    def evaluate(self, t: float) -> tuple[float, float, float]:
        f = float(self.function(t))
        h = self.fd_step
        if self.derivative is None or self.second_derivative is None:
            fm2, fm1 = self.function(t - 2 * h), self.function(t - h)
            fp1, fp2 = self.function(t + h), self.function(t + 2 * h)
        if self.derivative is not None:
            df = float(self.derivative(t))
        else:
            df = (fm2 - 8.0 * fm1 + 8.0 * fp1 - fp2) / (12.0 * h)
        if self.second_derivative is not None:
            ddf = float(self.second_derivative(t))
        else:
            ddf = (-fm2 + 16.0 * fm1 - 30.0 * f + 16.0 * fp1 - fp2) / (12.0 * h * h)
        return f, df, ddf


def first_time_below(
    profile: Profile, threshold: float, t_end: float, t_start: float = 0.0
) -> float | None:
    """First time in ``[t_start, t_end]`` at which ``profile`` drops below ``threshold``.

    Parameters
    ----------
    profile : Profile
        The profile to check (for a length profile: L(t) in m).
    threshold : float
        The lower bound (same unit as the profile).
    t_end, t_start : float
        The interval (s).

    Returns
    -------
    float or None
        The crossing time (s), located to 1e-12 s by bisection, or None when the
        profile stays at or above the threshold.
    """
    candidates = np.union1d(
        profile.extrema_candidates(t_start, t_end),
        np.linspace(t_start, t_end, 4001),
    )
    values = np.array([profile.value(float(t)) for t in candidates])
    below = np.nonzero(values < threshold)[0]
    if below.size == 0:
        return None
    k = int(below[0])
    if k == 0:
        return float(candidates[0])
    lo, hi = float(candidates[k - 1]), float(candidates[k])
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if profile.value(mid) < threshold:
            hi = mid
        else:
            lo = mid
        if hi - lo < 1e-12:
            break
    return hi
