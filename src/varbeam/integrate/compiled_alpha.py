"""Generalized-alpha with the whole step loop compiled (Numba).

:class:`CompiledGeneralizedAlpha` is :class:`~.generalized_alpha.GeneralizedAlpha`
with :meth:`~CompiledGeneralizedAlpha.advance` replaced by one compiled call that
runs the steps, the Newton iterations, the step halvings after Newton failures,
the adaptive step control with the abar shift, and the cubic-Hermite sampling at
the requested times. The algorithm is the reference's, operation by operation;
only the linear algebra differs (bordered banded LU for the full model, see
:mod:`varbeam.formulation.compiled`), so trajectories agree to round-off and the
step and iteration counts are identical.

After every :meth:`~CompiledGeneralizedAlpha.advance` the Python-side state
(``t, q, v, a, lam, abar, h, _last_h, _jerk, _previous, t_previous``, the stats
and the system's evaluation counter) is what the reference would hold, so the
inherited :meth:`step` and :meth:`interpolate` keep working and the driver needs
no change.

Numba compiles the kernels on first use and caches them on disk; call
:func:`warm_up` before timing.
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np

from ..formulation import compiled as _cf
from ..formulation.compiled import CompiledModel, Workspace, pack, workspace
from ..formulation.system import AssembledSystem
from .base import StepFailure
from .generalized_alpha import GeneralizedAlpha, GeneralizedAlphaOptions

__all__ = ["CompiledGeneralizedAlpha", "warm_up"]

# status codes of the compiled loop
_OK, _BUFFER_FULL, _NEWTON_FAILED, _NOTHING_LEFT, _NONFINITE = 0, 1, 2, 3, 4
_LENGTH_UNDEFINED, _HUB_UNDEFINED = 5, 6

# fstate slots (float state of the stepper)
_T, _H, _LAST_H, _T_PREVIOUS, _PREV_T, _SMALLEST, _LARGEST = range(7)
# istate slots (integer state and counters)
_HAS_LAST_H, _STEPS, _REJECTED, _NEWTON_IT, _NEWTON_FAIL, _FACTOR, _RESIDUALS, _JACOBIANS = range(8)
# fopts slots
_AM, _AF, _GAMMA, _BETA, _RTOL, _ATOL, _MIN_STEP, _MAX_STEP, _NEWTON_TOL = range(9)
# iopts slots
_ADAPTIVE, _MAX_NEWTON, _MAX_HALVINGS = range(3)
# Newton accepts an increment that stalls below _FLOOR * newton_tol (round-off floor)
_FLOOR = 100.0
# info slots (why the loop stopped)
_INFO_T, _INFO_H, _INFO_HALVINGS = range(3)

# the options of varbeam.formulation.compiled (numpy error model, no reference
# counting; copies written as loops)
_JIT = _cf.KERNEL_OPTIONS


@numba.njit(**_JIT)
def _built_against() -> int:
    """The fingerprint of the force kernels these kernels were compiled with."""
    return _cf.SOURCE_FINGERPRINT


# The loop's building blocks are inlined into _advance at Numba's IR level: as
# separate functions each would re-optimise everything below it in LLVM, which
# made the first (uncached) compilation 40 % slower.
@numba.njit(inline="always", **_JIT)
def _py_min(x: float, y: float) -> float:
    # Python's min(x, y): x unless y < x (matters only for NaN)
    return y if y < x else x


@numba.njit(inline="always", **_JIT)
def _py_max(x: float, y: float) -> float:
    return y if y > x else x


@numba.njit(inline="always", **_JIT)
def _shifted_abar(
    am: float,
    af: float,
    has_last: bool,
    last_h: float,
    h: float,
    abar: np.ndarray,
    jerk: np.ndarray,
    out: np.ndarray,
) -> None:
    """abar_n re-centred for a step h (the reference's ``_shifted_abar``)."""
    if not has_last or h == last_h:
        for i in range(abar.size):
            out[i] = abar[i]
        return
    shift = (am - af) * (h - last_h)
    for i in range(abar.size):
        out[i] = abar[i] + shift * jerk[i]


@numba.njit(inline="always", **_JIT)
def _attempt(
    cm: CompiledModel,
    w: Workspace,
    fo: np.ndarray,
    io: np.ndarray,
    istate: np.ndarray,
    t: float,
    h: float,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    lam: np.ndarray,
    abar_s: np.ndarray,
    q1: np.ndarray,
    v1: np.ndarray,
    a1: np.ndarray,
    lam1: np.ndarray,
    abar1: np.ndarray,
) -> tuple[bool, int, int]:
    """One step attempt of size h from the current state (abar_s already shifted).

    Returns
    -------
    converged : bool
    iterations : int
    status : int
        _OK, or _LENGTH_UNDEFINED / _HUB_UNDEFINED when a tabulated profile is
        evaluated outside its table (the reference raises ValueError there).
    """
    am, af, gam, bet = fo[_AM], fo[_AF], fo[_GAMMA], fo[_BETA]
    nq = cm.n_coordinates
    nc = cm.n_multipliers
    presc = cm.prescribed
    t1 = t + h
    for i in range(nq):
        a1[i] = a[i]  # predictor: qddot_{n+1} = qddot_n
    for i in range(nq):
        abar1[i] = ((1.0 - af) * a1[i] + af * a[i] - am * abar_s[i]) / (1.0 - am)
    hh = h * h
    for i in range(nq):
        q1[i] = q[i] + h * v[i] + hh * ((0.5 - bet) * abar_s[i] + bet * abar1[i])
        v1[i] = v[i] + h * ((1.0 - gam) * abar_s[i] + gam * abar1[i])
    for l in range(nc):
        lam1[l] = lam[l]
    beta_p = (1.0 - am) / (bet * h * h * (1.0 - af))
    gamma_p = gam / (bet * h)
    L, Ld, Ldd, ok = _cf.profile_eval(cm.length_kind, cm.length_par, cm.length_x, cm.length_c, t1)
    if not ok:
        # the reference counts the evaluation, then the profile raises
        istate[_RESIDUALS] += 1
        istate[_JACOBIANS] += 1
        return False, 0, _LENGTH_UNDEFINED
    b_hub = 0.0
    if cm.hub:
        b_hub, _bd, _bdd, ok = _cf.profile_eval(cm.hub_kind, cm.hub_par, cm.hub_x, cm.hub_c, t1)
        if not ok:
            istate[_RESIDUALS] += 1
            istate[_JACOBIANS] += 1
            return False, 0, _HUB_UNDEFINED
    tol = fo[_NEWTON_TOL]
    max_newton = io[_MAX_NEWTON]
    cq = 1.0 / beta_p
    cv = gamma_p / beta_p
    res, rhs, sol = w.res, w.rhs, w.sol
    previous_norm = math.inf
    for iteration in range(1, max_newton + 1):
        _cf.residual(cm, L, Ld, Ldd, q1, v1, a1, w)
        _cf.jacobian(cm, L, Ld, Ldd, q1, v1, a1, cq, cv, 1.0, w)
        istate[_RESIDUALS] += 1
        istate[_JACOBIANS] += 1
        for i in range(nq):
            rhs[i] = res[i]
        for l in range(nc):
            rhs[presc[l]] += lam1[l]  # C_q^T lambda
        for i in range(nq):
            rhs[i] = -(rhs[i] / beta_p)
        for l in range(nc):
            b = b_hub if (cm.hub and l == 2) else 0.0
            rhs[nq + l] = -(q1[presc[l]] - b)
        status = _cf.solve_iteration(cm, w)
        if status == _cf.SOLVE_SINGULAR:
            return False, iteration, _OK
        istate[_FACTOR] += 1
        finite = True
        for i in range(nq + nc):
            if not math.isfinite(sol[i]):
                finite = False
        if status != _cf.SOLVE_OK or not finite:
            return False, iteration, _OK
        norm = 0.0
        for i in range(nq):
            dq = sol[i]
            q1[i] = q1[i] + dq
            v1[i] = v1[i] + gamma_p * dq
            a1[i] = a1[i] + beta_p * dq
            r = abs(dq) / (1.0 + abs(q1[i]))
            if r > norm:
                norm = r
        for l in range(nc):
            lam1[l] = lam1[l] + beta_p * sol[nq + l]
        if norm <= tol:
            return True, iteration, _OK
        if iteration >= 2 and norm > 0.5 * previous_norm and norm <= _FLOOR * tol:
            return True, iteration, _OK  # stalled at the round-off floor (see reference)
        if iteration >= 3 and norm > 0.5 * previous_norm and norm > 1e3 * tol:
            return False, iteration, _OK  # not converging quadratically: give up early
        previous_norm = norm
    return False, max_newton, _OK


@numba.njit(inline="always", **_JIT)
def _error_norm(
    cm: CompiledModel, fo: np.ndarray, h: float, q: np.ndarray, a: np.ndarray, a1: np.ndarray
) -> float:
    """RMS of the scaled local error estimate over the free coordinates."""
    free = cm.free
    if free.size == 0:
        return 0.0
    k = (fo[_BETA] - 1.0 / 6.0) * h * h
    acc = 0.0
    for jj in range(free.size):
        i = free[jj]
        ratio = k * (a1[i] - a[i]) / (fo[_ATOL] + fo[_RTOL] * abs(q[i]))
        acc += ratio * ratio
    return math.sqrt(acc / free.size)


@numba.njit(inline="always", **_JIT)
def _interpolate(
    ts: float,
    t: float,
    t0: float,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    lam: np.ndarray,
    q0: np.ndarray,
    v0: np.ndarray,
    a0: np.ndarray,
    l0: np.ndarray,
    out: np.ndarray,
) -> None:
    """The reference's ``interpolate`` at ts, written into out = [q, v, a, lam]."""
    nq = q.size
    nc = lam.size
    h = t - t0
    if h <= 0.0 or ts >= t or ts <= t0:
        now = h <= 0.0 or ts >= t
        for i in range(nq):
            out[i] = q[i] if now else q0[i]
            out[nq + i] = v[i] if now else v0[i]
            out[2 * nq + i] = a[i] if now else a0[i]
        for l in range(nc):
            out[3 * nq + l] = lam[l] if now else l0[l]
        return
    s = (ts - t0) / h
    s2 = s**2.0
    s3 = s**3.0
    h00 = 2 * s3 - 3 * s2 + 1
    h10 = s3 - 2 * s2 + s
    h01 = -2 * s3 + 3 * s2
    h11 = s3 - s2
    h10h = h10 * h
    h11h = h11 * h
    for i in range(nq):
        out[i] = h00 * q0[i] + h10h * v0[i] + h01 * q[i] + h11h * v[i]
        out[nq + i] = h00 * v0[i] + h10h * a0[i] + h01 * v[i] + h11h * a[i]
        out[2 * nq + i] = (1 - s) * a0[i] + s * a[i]
    for l in range(nc):
        out[3 * nq + l] = (1 - s) * l0[l] + s * lam[l]


@numba.njit(inline="always", **_JIT)
def _step(
    cm: CompiledModel,
    w: Workspace,
    fo: np.ndarray,
    io: np.ndarray,
    fstate: np.ndarray,
    istate: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    lam: np.ndarray,
    abar: np.ndarray,
    jerk: np.ndarray,
    pq: np.ndarray,
    pv: np.ndarray,
    pa: np.ndarray,
    pl: np.ndarray,
    scratch: np.ndarray,
    t_limit: float,
    info: np.ndarray,
) -> int:
    """The reference's ``step(t_limit)``: one accepted step, or a failure status."""
    nq = cm.n_coordinates
    nc = cm.n_multipliers
    am, af = fo[_AM], fo[_AF]
    min_step, max_step = fo[_MIN_STEP], fo[_MAX_STEP]
    adaptive = io[_ADAPTIVE] != 0
    abar_s, q1, v1, a1, abar1 = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4]
    lam1 = scratch[5, :nc]
    t = fstate[_T]
    remaining = t_limit - t
    if remaining <= 0.0:
        info[_INFO_T] = t
        return _NOTHING_LEFT
    h = _py_min(fstate[_H], remaining)
    if remaining - h < 1e-12 * _py_max(1.0, abs(t_limit)):
        h = remaining
    halvings = 0
    while True:
        has_last = istate[_HAS_LAST_H] != 0
        _shifted_abar(am, af, has_last, fstate[_LAST_H], h, abar, jerk, abar_s)
        converged, iterations, status = _attempt(
            cm, w, fo, io, istate, t, h, q, v, a, lam, abar_s, q1, v1, a1, lam1, abar1
        )
        if status != _OK:
            info[_INFO_T] = t + h
            return status
        istate[_NEWTON_IT] += iterations
        if not converged:
            istate[_NEWTON_FAIL] += 1
            istate[_REJECTED] += 1
            halvings += 1
            if halvings > io[_MAX_HALVINGS] or h * 0.5 < min_step:
                info[_INFO_T] = t
                info[_INFO_H] = h
                info[_INFO_HALVINGS] = halvings - 1
                return _NEWTON_FAILED
            h *= 0.5
            continue
        if adaptive:
            err = _error_norm(cm, fo, h, q, a, a1)
            factor = 0.9 * err ** (-1.0 / 3.0) if err > 0.0 else 5.0
            factor = _py_min(5.0, _py_max(0.2, factor))
            if err > 1.0 and h > min_step:
                istate[_REJECTED] += 1
                h = _py_max(h * factor, min_step)
                continue
            fstate[_H] = _py_min(_py_max(h * factor, min_step), max_step)
        # accept (the reference's _accept; abar_s is the shifted abar for this h)
        for i in range(nq):
            abar1[i] = ((1.0 - af) * a1[i] + af * a[i] - am * abar_s[i]) / (1.0 - am)
        fstate[_PREV_T] = t
        fstate[_T_PREVIOUS] = t
        for i in range(nq):
            pq[i] = q[i]
            pv[i] = v[i]
            pa[i] = a[i]
            jerk[i] = (a1[i] - a[i]) / h
            q[i] = q1[i]
            v[i] = v1[i]
            a[i] = a1[i]
            abar[i] = abar1[i]
        for l in range(nc):
            pl[l] = lam[l]
            lam[l] = lam1[l]
        fstate[_T] = t + h
        fstate[_LAST_H] = h
        istate[_HAS_LAST_H] = 1
        istate[_STEPS] += 1
        fstate[_SMALLEST] = _py_min(fstate[_SMALLEST], h)
        fstate[_LARGEST] = _py_max(fstate[_LARGEST], h)
        return _OK


@numba.njit(inline="always", **_JIT)
def _sample(
    cm: CompiledModel,
    fstate: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    lam: np.ndarray,
    pq: np.ndarray,
    pv: np.ndarray,
    pa: np.ndarray,
    pl: np.ndarray,
    times: np.ndarray,
    samples: np.ndarray,
    k: int,
) -> tuple[int, int]:
    """Sample the last step at every pending time it passed; then the finiteness check."""
    t = fstate[_T]
    while k < times.size and times[k] <= t + 1e-12:
        if k >= samples.shape[0]:
            return k, _BUFFER_FULL
        _interpolate(times[k], t, fstate[_PREV_T], q, v, a, lam, pq, pv, pa, pl, samples[k])
        k += 1
    for i in range(q.size):
        if not (math.isfinite(q[i]) and math.isfinite(v[i])):
            return k, _NONFINITE
    return k, _OK


@numba.njit(**_JIT)
def _advance(
    cm: CompiledModel,
    w: Workspace,
    fo: np.ndarray,
    io: np.ndarray,
    fstate: np.ndarray,
    istate: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    lam: np.ndarray,
    abar: np.ndarray,
    jerk: np.ndarray,
    pq: np.ndarray,
    pv: np.ndarray,
    pa: np.ndarray,
    pl: np.ndarray,
    scratch: np.ndarray,
    t_stop: float,
    t_end: float,
    times: np.ndarray,
    samples: np.ndarray,
    resume: bool,
    info: np.ndarray,
) -> tuple[int, int]:
    """The reference's ``Stepper.advance`` loop; returns (samples taken, status).

    With ``resume`` the sampling of the last accepted step is completed first
    (after a _BUFFER_FULL return).
    """
    k = 0
    pending = resume  # the last accepted step still has to be sampled
    while True:
        # a single call site keeps k a plain int64 (no literal specialisation)
        if pending:
            k, status = _sample(cm, fstate, q, v, a, lam, pq, pv, pa, pl, times, samples, k)
            if status != _OK:
                return k, status
        # base.reached(t, t_stop), inlined: the same criterion as the driver's
        if not fstate[_T] < t_stop - 1e-12 * _py_max(1.0, abs(t_stop)):
            return k, _OK
        status = _step(
            cm,
            w,
            fo,
            io,
            fstate,
            istate,
            q,
            v,
            a,
            lam,
            abar,
            jerk,
            pq,
            pv,
            pa,
            pl,
            scratch,
            t_end,
            info,
        )
        if status != _OK:
            return k, status
        pending = True


_cache_checked = False


def _ensure_fresh_cache() -> None:
    """Recompile the loop kernels if their cached code embeds older force kernels.

    Numba's on-disk cache is keyed on the file of each cached function only, so
    an edit of :mod:`varbeam.formulation.compiled` would otherwise leave these
    kernels running the old equations.
    """
    global _cache_checked
    if _cache_checked:
        return
    if _built_against() != _cf.SOURCE_FINGERPRINT:
        for kernel in (
            _built_against,
            _py_min,
            _py_max,
            _shifted_abar,
            _attempt,
            _error_norm,
            _interpolate,
            _step,
            _sample,
            _advance,
        ):
            kernel.recompile()
    _cache_checked = True


class CompiledGeneralizedAlpha(GeneralizedAlpha):
    """:class:`GeneralizedAlpha` whose :meth:`advance` runs compiled (see module docstring).

    Parameters
    ----------
    system, t0, q0, v0, options
        As for :class:`GeneralizedAlpha`.

    Raises
    ------
    NotImplementedError
        If the model cannot be compiled (a UserFunction profile); use
        :class:`GeneralizedAlpha` instead.
    """

    #: Rows of the sample buffer per compiled call (None: enough for the call);
    #: a small value exercises the resumable sampling.
    _sample_capacity: int | None = None

    def __init__(
        self,
        system: AssembledSystem,
        t0: float,
        q0: np.ndarray,
        v0: np.ndarray,
        options: GeneralizedAlphaOptions | None = None,
    ):
        # pack first: an unsupported model fails before the (costly) initial solve
        self.compiled = pack(system)
        super().__init__(system, t0, q0, v0, options)
        o = self.options
        self._fopts = np.array(
            [
                self.alpha_m,
                self.alpha_f,
                self.gamma,
                self.beta,
                o.rtol,
                o.atol,
                o.min_step,
                o.max_step,
                o.newton_tol,
            ],
            dtype=float,
        )
        self._iopts = np.array([int(o.adaptive), o.max_newton, o.max_halvings], dtype=np.int64)
        self._workspace = workspace(self.compiled)

    @property
    def settings(self) -> dict[str, float | str | bool]:
        out = dict(super().settings)
        out["backend"] = "compiled"
        return out

    def _consistent_acceleration(self) -> tuple[np.ndarray, np.ndarray]:
        """[[M, C_q^T], [C_q, 0]] [qddot; lambda] = [-F(q, v, 0); b''] with the compiled
        kernels (banded for the full model: the dense reference solve is O(n^3))."""
        cm = self.compiled
        w = workspace(cm)
        L, Ld, Ldd, ok = _cf.profile_eval(
            cm.length_kind, cm.length_par, cm.length_x, cm.length_c, self.t
        )
        if not ok:
            raise StepFailure(f"the length profile is not defined at t = {self.t} s")
        nq = cm.n_coordinates
        bdd = np.ascontiguousarray(self.system.prescribed_motion(self.t)[2], dtype=float)
        zero = np.zeros(nq)
        status = _cf.solve_accelerations(cm, w, L, Ld, Ldd, self.q, self.v, zero, bdd)
        if status != _cf.SOLVE_OK:
            return self.system.consistent_acceleration(self.t, self.q, self.v)
        self.system.counter.residuals += 1
        self.system.counter.jacobians += 1
        return w.sol[:nq].copy(), w.sol[nq:].copy()

    def _capacity(self, times: np.ndarray, t_stop: float) -> int:
        """Sample rows enough for one call: steps end at most one step past t_stop."""
        if self._sample_capacity is not None:
            return min(times.size, max(1, self._sample_capacity))
        o = self.options
        h_max = max(self.h, o.min_step, o.max_step if o.adaptive else 0.0)
        bound = t_stop + 2.0 * h_max + 1e-9 * max(1.0, abs(t_stop))
        return min(times.size, int(np.searchsorted(times, bound, side="right")) + 1)

    def advance(
        self, t_stop: float, t_end: float, sample_times: np.ndarray
    ) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        """Take steps until ``self.t >= t_stop`` without passing ``t_end`` (compiled).

        Same contract as :meth:`Stepper.advance`: returns one (q, qdot, qddot,
        lambda) sample per passed sample time; on failure raises
        :class:`StepFailure` with ``exc.samples``.
        """
        _ensure_fresh_cache()
        cm = self.compiled
        nq, nc = cm.n_coordinates, cm.n_multipliers
        stats = self.stats
        t0_prev, q0_prev, v0_prev, a0_prev, l0_prev = self._previous
        fstate = np.array(
            [
                self.t,
                self.h,
                self._last_h if self._last_h is not None else 0.0,
                self.t_previous,
                t0_prev,
                stats.smallest_step,
                stats.largest_step,
            ],
            dtype=float,
        )
        istate = np.array(
            [
                self._last_h is not None,
                stats.steps,
                stats.rejected_steps,
                stats.newton_iterations,
                stats.newton_failures,
                stats.factorizations,
                0,
                0,
            ],
            dtype=np.int64,
        )
        q, v, a = (np.array(x, dtype=float) for x in (self.q, self.v, self.a))
        lam = np.array(self.lam, dtype=float)
        abar = np.array(self.abar, dtype=float)
        jerk = np.array(self._jerk, dtype=float)
        pq, pv, pa = (np.array(x, dtype=float) for x in (q0_prev, v0_prev, a0_prev))
        pl = np.array(l0_prev, dtype=float)
        scratch = np.zeros((6, max(nq, nc)))
        info = np.zeros(3)
        times = np.ascontiguousarray(sample_times, dtype=float)
        width = 3 * nq + nc
        samples: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        resume = False
        while True:
            buffer = np.empty((self._capacity(times, t_stop), width))
            k, status = _advance(
                cm,
                self._workspace,
                self._fopts,
                self._iopts,
                fstate,
                istate,
                q,
                v,
                a,
                lam,
                abar,
                jerk,
                pq,
                pv,
                pa,
                pl,
                scratch,
                float(t_stop),
                float(t_end),
                times,
                buffer,
                resume,
                info,
            )
            for row in buffer[:k]:
                samples.append((row[:nq], row[nq : 2 * nq], row[2 * nq : 3 * nq], row[3 * nq :]))
            times = times[k:]
            if status != _BUFFER_FULL:
                break
            resume = True

        # hand the state back exactly as the reference keeps it
        self.t = float(fstate[_T])
        self.h = float(fstate[_H])
        self._last_h = float(fstate[_LAST_H]) if istate[_HAS_LAST_H] else None
        self.t_previous = float(fstate[_T_PREVIOUS])
        self.q, self.v, self.a, self.lam = q, v, a, lam
        self.abar, self._jerk = abar, jerk
        self._previous = (float(fstate[_PREV_T]), pq, pv, pa, pl)
        stats.steps = int(istate[_STEPS])
        stats.rejected_steps = int(istate[_REJECTED])
        stats.newton_iterations = int(istate[_NEWTON_IT])
        stats.newton_failures = int(istate[_NEWTON_FAIL])
        stats.factorizations = int(istate[_FACTOR])
        stats.smallest_step = float(fstate[_SMALLEST])
        stats.largest_step = float(fstate[_LARGEST])
        self.system.counter.residuals += int(istate[_RESIDUALS])
        self.system.counter.jacobians += int(istate[_JACOBIANS])

        if status == _OK:
            return samples
        if status in (_LENGTH_UNDEFINED, _HUB_UNDEFINED):
            exc = self._profile_error(status, float(info[_INFO_T]))
        elif status == _NEWTON_FAILED:
            exc = StepFailure(
                f"Newton iterations did not converge at t = {self.t:.6g} s "
                f"(step {info[_INFO_H]:.3g} s after {int(info[_INFO_HALVINGS])} halvings)"
            )
        elif status == _NOTHING_LEFT:
            exc = StepFailure(f"step called at t = {self.t} s with nothing left to integrate")
        else:
            exc = StepFailure(f"the state became non-finite at t = {self.t:.6g} s")
        exc.samples = samples  # type: ignore[attr-defined]
        raise exc

    def _profile_error(self, status: int, t: float) -> Exception:
        """The error the reference raises when a profile is evaluated outside its table."""
        model = self.system.model
        profile = model.length if status == _LENGTH_UNDEFINED else model.support.angle
        try:
            profile.evaluate(t)
        except ValueError as exc:
            return exc
        return ValueError(f"time {t} s is outside the table of {type(profile).__name__}")


def warm_up() -> float:
    """Compile (or load from the on-disk cache) every kernel on a tiny model.

    Returns
    -------
    float
        Wall time spent (s): the compilation time on a cold cache, the loading
        time otherwise.
    """
    from ..formulation.system import assemble
    from ..model import Beam, BeamModel, ConstantRate

    start = time.perf_counter()
    _cf.warm_up()
    _ensure_fresh_cache()
    beam = Beam.circular(0.03, 2000.0, 2e8)
    system = assemble(BeamModel(beam=beam, length=ConstantRate(1.0, 0.1), elements=1))
    q0, v0 = system.initial_state()
    stepper = CompiledGeneralizedAlpha(system, 0.0, q0, v0, GeneralizedAlphaOptions(step=1e-3))
    stepper.advance(2e-3, 2e-3, np.array([1e-3, 2e-3]))
    return time.perf_counter() - start
