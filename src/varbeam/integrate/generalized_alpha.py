"""Generalized-alpha for index-3 constrained systems (Arnold and Bruls 2007), compiled.

With the pseudo-acceleration ``abar`` the scheme reads

    (1 - alpha_m) abar_{n+1} + alpha_m abar_n = (1 - alpha_f) qddot_{n+1} + alpha_f qddot_n
    q_{n+1} = q_n + h qdot_n + h^2 (1/2 - beta) abar_n + h^2 beta abar_{n+1}
    qdot_{n+1} = qdot_n + h (1 - gamma) abar_n + h gamma abar_{n+1}

and the equations of motion and the position constraints are imposed at t_{n+1}:
F(q, qdot, qddot) + C_q^T lambda = 0, C(q) = 0. The parameters follow from the
spectral radius at infinity rho_inf in [0, 1]:

    alpha_m = (2 rho - 1)/(rho + 1), alpha_f = rho/(rho + 1),
    gamma = 1/2 + alpha_f - alpha_m, beta = (gamma + 1/2)^2 / 4.

Newton iterates on q_{n+1} with qdot and qddot following (dqdot = gamma' dq,
dqddot = beta' dq) from the predictor qddot_{n+1} = qddot_n + h (the last step's jerk)
(against qddot_n alone it takes one iteration a step instead of 1.3 at h = 1.6e-5 s on
the seed case, and 1.0 instead of 1.8 for adaptive steps); the iteration matrix is
built from the components' analytic tangents and scaled as in Bottasso, Bauchau and
Cardona (2007): the dynamic rows are divided by beta' and the multipliers solved for
in the same units, which keeps its condition number independent of h. It stops when
the increment is below newton_tol, or, once the increments have stopped shrinking,
when the residual is at its rounding floor (:func:`_at_rounding_floor`: a fine mesh's
residual cannot be computed to better than its stiffness terms' rounding, and the
increments that noise makes grow like n^4 h^2); a Newton that converges slowly has
its linear solves refined (:func:`~varbeam.assembly.solve.refine_solution`).

Adaptive steps control the error of the outputs, not of every coordinate. The local
error of the coordinates is c h^3 d3q/dt3 with c = beta - gamma/2 + 1/12
(:func:`local_error_constant`), the third derivative taken from the third divided
difference of the last four positions (:func:`_coordinate_error`); it is mapped to the
tip position and to L theta (:func:`_output_error`), so the modes that barely move the
tip and the root tangent do not set the step. Each step may spend the share
(atol + rtol L) h / span of the tolerance, scaled by 0.8 c / C_p
(:func:`accumulation_share`) so that the phase drift the errors add up to over the run
stays within the tolerance, and the ratio is held at its envelope over one period of
the slowest motion (:func:`_held_ratio`), so the steps do not lengthen where an
oscillation's local error passes through zero. On a step size change the
pseudo-acceleration is shifted by (alpha_m - alpha_f)(h_new - h) times the estimated
jerk, so that abar keeps approximating qddot(t + (alpha_m - alpha_f) h).

The whole state of the method is one :class:`AlphaState` (a checkpoint is that
structure); the steps, the Newton iterations, the halvings after Newton failures,
the step control and the sampling at requested times run in one compiled call,
and the Python class only drives it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from varbeam.assembly.system import (
    LENGTH_UNDEFINED,
    TD_L,
    TD_SUPPORT,
    TIME_OK,
    AssembledSystem,
    CompiledSystem,
    Workspace,
    evaluate_time,
    refine_solution,
    solve_accelerations,
    solve_iteration,
    system_residual,
    system_tangent,
    tip_offset,
)
from varbeam.discretisation.linalg import SOLVE_OK, SOLVE_SINGULAR
from varbeam.integrate.base import IntegratorStats, Sample, StepFailure, Stepper
from varbeam.integrate.interrupt import (
    W_DEADLINE,
    W_FD,
    W_NOW,
    InterruptFlag,
    clock,
    new_watch,
    signal_arrived,
)
from varbeam.jit import ensure_fresh, kernel

__all__ = [
    "AlphaState",
    "GeneralizedAlpha",
    "GeneralizedAlphaOptions",
    "generalized_alpha_parameters",
    "warm_up",
]

#: Newton accepts a state whose residual is at most this many times its rounding
#: noise (the residual's change when every input moves by its last bit): at the
#: floor their ratio was 0.7 to 1.3 (docs/formulation.md, "The Newton test").
FLOOR_FACTOR = 4.0
#: The unit round-off of float64 (2^-53): the relative error of one rounded operation.
ROUNDING_UNIT = 2.0**-53
#: Iterative refinement of a slowly converging Newton's linear solves: at most this
#: many sweeps, until the correction is below REFINE_TARGET of the increment.
REFINE_SWEEPS = 20
REFINE_TARGET = 1e-3

# status codes of the compiled loop
_OK, _BUFFER_FULL, _NEWTON_FAILED, _NOTHING_LEFT, _NONFINITE = 0, 1, 2, 3, 4
_LENGTH_UNDEFINED, _SUPPORT_UNDEFINED = 5, 6
# a signal arrived (the step in progress abandoned: the state is the last accepted step)
_SIGNALLED = 7
# AlphaState.clock slots
_T, _H, _LAST_H, _T_PREVIOUS, _SMALLEST, _LARGEST, _LAST_RATIO, _BACK_H = range(8)
_CLOCK_SLOTS = 8
# AlphaState.counts slots
_HAS_LAST_H, _STEPS, _REJECTED, _NEWTON_IT, _NEWTON_FAIL, _FACTOR, _RESIDUALS, _JACOBIANS = range(8)
# fopts slots
(
    _AM,
    _AF,
    _GAMMA,
    _BETA,
    _RTOL,
    _ATOL,
    _MIN_STEP,
    _MAX_STEP,
    _NEWTON_TOL,
    _SPAN,
    _ERR_C,
    _SHARE,
    _HOLDING,
    _FLOOR,
) = range(14)
# iopts slots
_ADAPTIVE, _MAX_NEWTON, _MAX_HALVINGS = range(3)
# info slots (why the loop stopped)
_INFO_T, _INFO_H, _INFO_HALVINGS = range(3)


def generalized_alpha_parameters(rho_inf: float) -> tuple[float, float, float, float]:
    """(alpha_m, alpha_f, gamma, beta) of the Chung-Hulbert family for ``rho_inf``."""
    if not 0.0 <= rho_inf <= 1.0:
        raise ValueError(f"solver.rho_inf must be in [0, 1], got {rho_inf}")
    alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    alpha_f = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 + alpha_f - alpha_m
    beta = 0.25 * (gamma + 0.5) ** 2
    return alpha_m, alpha_f, gamma, beta


@dataclass(frozen=True)
class GeneralizedAlphaOptions:
    """Settings of :class:`GeneralizedAlpha`.

    Parameters
    ----------
    step : float
        Fixed step, or the first step when adaptive (s).
    rho_inf : float
        Spectral radius at infinite frequency, in [0, 1] (1: no numerical damping).
    adaptive : bool
        Control the step by the error of the outputs (tip position, L theta).
    rtol, atol : float
        Tolerance of the adaptive mode on the accumulated error of the tip position
        and of L theta over ``span``: atol + rtol L(t) (atol in m, rtol relative to
        the current length).
    span : float
        The interval the adaptive mode's tolerance is spent over (s): each step may
        make a local error of (atol + rtol L) h / span.
    holding_time : float, optional
        How long the adaptive mode holds a peak of its error ratio (s); None: span / 5.
        :func:`varbeam.run.simulation.holding_time` gives one period of the slowest motion.
    min_step, max_step : float
        Bounds of the step (s).
    newton_tol : float
        Newton stops when every increment |dq_i| <= newton_tol (1 + |q_i|) (m or rad),
        or, when the increments have stopped shrinking (by half), at a state whose
        residual is within FLOOR_FACTOR of its rounding noise (round-off floor).
    max_newton : int
        Newton iterations per attempt.
    max_halvings : int
        After a Newton failure the step is halved at most this many times.
    """

    step: float = 1e-3
    rho_inf: float = 0.9
    adaptive: bool = False
    rtol: float = 1e-4
    atol: float = 1e-6
    min_step: float = 1e-9
    max_step: float = 0.05
    newton_tol: float = 1e-10
    max_newton: int = 12
    max_halvings: int = 12
    span: float = 1.0
    holding_time: float | None = None

    def __post_init__(self) -> None:
        if not self.span > 0.0:
            raise ValueError(f"span must be > 0 s, got {self.span}")


def local_error_constant(beta: float, gamma: float) -> float:
    """c in the scheme's local position error c h^3 d3q/dt3.

    With abar_n = qddot(t_n + (1/2 - gamma) h) + O(h^2), Taylor expansion of the
    position update gives c = beta - gamma / 2 + 1/12 (1/12 for the trapezoidal
    rule, rho_inf = 1; the velocity update has no h^3 term for any rho_inf).
    """
    return beta - 0.5 * gamma + 1.0 / 12.0


def period_error_constant(rho_inf: float) -> float:
    """C_p in the scheme's relative period error T_h / T - 1 = C_p (omega h)^2 + O(h^4).

    From the eigenvalues of the one-step amplification matrix of the undamped
    oscillator at omega h = 0.01 (the O(h^4) remainder is 1e-6 relative there).
    """
    alpha_m, alpha_f, gamma, beta = generalized_alpha_parameters(rho_inf)
    h = 1e-2  # omega = 1
    # unknowns (q, v, qddot, abar) at n+1 from those at n; qddot = -q
    lhs = np.array(
        [
            [1.0, 0.0, 0.0, -h * h * beta],
            [0.0, 1.0, 0.0, -h * gamma],
            [1.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, -(1.0 - alpha_f), 1.0 - alpha_m],
        ]
    )
    rhs = np.array(
        [
            [1.0, h, 0.0, h * h * (0.5 - beta)],
            [0.0, 1.0, 0.0, h * (1.0 - gamma)],
            [0.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, alpha_f, -alpha_m],
        ]
    )
    eigenvalues = np.linalg.eigvals(np.linalg.solve(lhs, rhs))
    principal = eigenvalues[np.argmax(np.abs(eigenvalues.imag))]
    omega_h = abs(np.angle(principal)) / h
    return (1.0 / omega_h - 1.0) / h**2


#: The share is taken at 0.8 of c / C_p: where the motion is pumped (a pendulum being
#: retracted) an early error grows with the motion, and the rigid retracted pendulum
#: then accumulated 1.05 times its tolerance at the full share.
TOLERANCE_SAFETY = 0.8


def accumulation_share(rho_inf: float) -> float:
    """The share of the tolerance per unit step that keeps the accumulated error at the
    tolerance, c / C_p.

    An oscillation of amplitude A and frequency omega drifts in phase by
    C_p omega^3 h^2 t, so its error reaches A C_p omega^3 h^2 t at its peaks, while the
    envelope of its local estimates, c h^3 omega^3 A a step, adds up to c omega^3 h^2 t A.
    Within 2 % of 1 for rho_inf >= 0.8 (0.996 at the default 0.9).
    """
    _, _, gamma, beta = generalized_alpha_parameters(rho_inf)
    return local_error_constant(beta, gamma) / period_error_constant(rho_inf)


class AlphaState(NamedTuple):
    """The complete state of the method (a checkpoint is this structure).

    Attributes
    ----------
    clock : ndarray, shape (8,)
        t (s), the next step h (s), the last step (s), the start of the last step
        (s), the smallest and the largest step taken (s), the error ratio of the
        last accepted adaptive step, the step before the last (s).
    counts : ndarray of int, shape (8,)
        has-a-last-step flag, steps, rejected steps, Newton iterations, Newton
        failures, factorizations, residual and Jacobian evaluations.
    q, v, a, lam, abar, jerk : ndarray
        Coordinates, velocities, accelerations, multipliers, pseudo-accelerations
        and the jerk estimate of the last step.
    q_prev, v_prev, a_prev, lam_prev : ndarray
        The state at the start of the last step (for interpolation).
    q_back : ndarray
        The coordinates at the start of the step before the last (for the adaptive
        mode's error estimate).
    """

    clock: np.ndarray
    counts: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    lam: np.ndarray
    abar: np.ndarray
    jerk: np.ndarray
    q_prev: np.ndarray
    v_prev: np.ndarray
    a_prev: np.ndarray
    lam_prev: np.ndarray
    q_back: np.ndarray


# --------------------------------------------------------------------------
# compiled building blocks (inlined into _advance)
# --------------------------------------------------------------------------
@kernel(inline=True)
def _py_min(x: float, y: float) -> float:
    # Python's min(x, y): x unless y < x (matters only for NaN)
    return y if y < x else x


@kernel(inline=True)
def _py_max(x: float, y: float) -> float:
    return y if y > x else x


@kernel(inline=True)
def _shifted_abar(fo: np.ndarray, st: AlphaState, h: float, out: np.ndarray) -> None:
    """abar_n re-centred for a step h (it approximates qddot(t_n + (alpha_m - alpha_f) h))."""
    abar, jerk = st.abar, st.jerk
    last_h = st.clock[_LAST_H]
    if st.counts[_HAS_LAST_H] == 0 or h == last_h:
        for i in range(abar.size):
            out[i] = abar[i]
        return
    shift = (fo[_AM] - fo[_AF]) * (h - last_h)
    for i in range(abar.size):
        out[i] = abar[i] + shift * jerk[i]


@kernel(inline=True)
def _attempt(
    cs: CompiledSystem,
    ws: Workspace,
    fo: np.ndarray,
    io: np.ndarray,
    st: AlphaState,
    h: float,
    scratch: np.ndarray,
) -> tuple[bool, int, int]:
    """One step attempt of size h from the current state (scratch[0] holds the shifted abar).

    The new state is left in scratch rows 1..5 (q, v, a, abar, lambda).

    Returns
    -------
    converged : bool
    iterations : int
    status : int
        _OK, or _LENGTH_UNDEFINED / _SUPPORT_UNDEFINED when a tabulated profile is
        evaluated outside its table.
    """
    am, af, gam, bet = fo[_AM], fo[_AF], fo[_GAMMA], fo[_BETA]
    nq = cs.layout.n_coordinates
    nc = cs.layout.n_multipliers
    presc = cs.support.index
    q, v, a, lam = st.q, st.v, st.a, st.lam
    abar_s, q1, v1, a1, abar1 = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4]
    lam1 = scratch[5, :nc]
    counts = st.counts
    t1 = st.clock[_T] + h
    jerk = st.jerk
    for i in range(nq):
        a1[i] = a[i] + h * jerk[i]  # predictor: qddot extrapolated with the last jerk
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
    td = ws.td
    time_status = evaluate_time(cs.length, cs.support, t1, td)
    if time_status != TIME_OK:
        undefined = _LENGTH_UNDEFINED if time_status == LENGTH_UNDEFINED else _SUPPORT_UNDEFINED
        return False, 0, undefined
    tol = fo[_NEWTON_TOL]
    max_newton = io[_MAX_NEWTON]
    cq = 1.0 / beta_p
    cv = gamma_p / beta_p
    res, rhs, sol = ws.forces.res, ws.rhs, ws.sol
    noisy = scratch[9, :nq]
    previous_norm = math.inf
    stalled = False  # the last increment shrank by less than half: test the residual's floor
    hopeless = False  # and so did the one before (not counting the first refined one)
    refining = False  # the linear solves are refined, from the first slow contraction on
    fresh = False  # the last increment was the first refined one
    for iteration in range(1, max_newton + 2):
        if stalled:
            # the residual at the state with every input moved by its last bit
            _perturbed_residual(cs, ws, t1, td, q1, v1, a1, lam1, scratch)
            counts[_RESIDUALS] += 1
        elif iteration > max_newton:
            break
        system_residual(cs.parts, t1, td, q1, v1, a1, ws.forces)
        counts[_RESIDUALS] += 1
        for i in range(nq):
            rhs[i] = res[i]
        for l in range(nc):
            rhs[presc[l]] += lam1[l]  # C_q^T lambda
        if stalled:
            if _at_rounding_floor(fo, rhs, noisy, nq):
                return True, iteration - 1, _OK  # no iteration can improve q
            if iteration > max_newton or (hopeless and iteration > 3 and previous_norm > 1e3 * tol):
                return False, iteration - 1, _OK  # not converging: give up early
        system_tangent(cs.parts, t1, td, q1, v1, a1, cq, cv, 1.0, ws.forces)
        counts[_JACOBIANS] += 1
        for i in range(nq):
            rhs[i] = -(rhs[i] / beta_p)
        for l in range(nc):
            rhs[nq + l] = -(q1[presc[l]] - td[TD_SUPPORT + l])
        status = solve_iteration(cs.layout, ws)
        if status == SOLVE_SINGULAR:
            return False, iteration, _OK
        counts[_FACTOR] += 1
        if refining and status == SOLVE_OK:
            refine_solution(cs.layout, ws, REFINE_SWEEPS, REFINE_TARGET)
        finite = True
        for i in range(nq + nc):
            if not math.isfinite(sol[i]):
                finite = False
        if status != SOLVE_OK or not finite:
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
        now_stalled = iteration >= 2 and norm > 0.5 * previous_norm
        hopeless = now_stalled and stalled and not fresh
        stalled = now_stalled
        fresh = False
        if not refining and iteration >= 2 and norm > 0.25 * previous_norm:
            refining = True  # the first refined increment makes up for the earlier ones
            fresh = True
        previous_norm = norm
    return False, max_newton, _OK


@kernel(inline=True)
def _at_rounding_floor(fo: np.ndarray, r: np.ndarray, noisy: np.ndarray, nq: int) -> bool:
    """Whether the residual ``r`` (F + C_q^T lambda, q rows) is at its rounding floor:
    max |r_i| <= FLOOR_FACTOR max |noisy_i - r_i|, ``noisy`` the residual of the state
    moved by its last bits (:func:`_perturbed_residual`)."""
    big = 0.0
    noise = 0.0
    for i in range(nq):
        big = _py_max(big, abs(r[i]))
        noise = _py_max(noise, abs(noisy[i] - r[i]))
    return big <= fo[_FLOOR] * noise


@kernel(inline=True)
def _rounding_sign(i: int) -> float:
    """A fixed pseudo-random sign for index i (Knuth's multiplicative hash, top bit)."""
    return 1.0 if ((i * 2654435761) & 0xFFFFFFFF) >= 0x80000000 else -1.0


@kernel(inline=True)
def _perturbed_residual(
    cs: CompiledSystem,
    ws: Workspace,
    t1: float,
    td: np.ndarray,
    q1: np.ndarray,
    v1: np.ndarray,
    a1: np.ndarray,
    lam1: np.ndarray,
    scratch: np.ndarray,
) -> None:
    """F + C_q^T lambda at q1, v1, a1, lam1 with each entry moved by its last bit (a
    fixed pseudo-random sign each), into scratch row 9 (rows 6 to 8 hold the inputs).

    Its difference from the residual at the state itself is the residual's
    rounding noise (:func:`_at_rounding_floor`). The residual kernels leave scratch
    behind for the tangent: the caller evaluates the state's own residual after this.
    """
    nq = cs.layout.n_coordinates
    nc = cs.layout.n_multipliers
    presc = cs.support.index
    qp, vp, ap = scratch[6, :nq], scratch[7, :nq], scratch[8, :nq]
    for i in range(nq):
        s = ROUNDING_UNIT * _rounding_sign(i)
        qp[i] = q1[i] + s * abs(q1[i])
        vp[i] = v1[i] + s * abs(v1[i])
        ap[i] = a1[i] + s * abs(a1[i])
    system_residual(cs.parts, t1, td, qp, vp, ap, ws.forces)
    out = scratch[9, :nq]
    res = ws.forces.res
    for i in range(nq):
        out[i] = res[i]
    for l in range(nc):
        out[presc[l]] += lam1[l] + ROUNDING_UNIT * _rounding_sign(nq + l) * abs(lam1[l])


@kernel(inline=True)
def _coordinate_error(
    fo: np.ndarray, st: AlphaState, h: float, q1: np.ndarray, a1: np.ndarray, i: int
) -> float:
    """Local error estimate of coordinate i for the step h just attempted (m or rad).

    c h^3 d3q/dt3, the third derivative from the third divided difference of the
    positions q_{n+1}, q_n, q_{n-1}, q_{n-2} (d3q/dt3 = 6 q[t_{n+1}, ..., t_{n-2}]).
    Positions, not accelerations: with a prescribed coordinate the index-3 scheme's
    accelerations carry a transient that every step change restarts and that grows as
    h shrinks, and the free accelerations inherit it through the mass coupling; and the
    third difference of a mode the scheme damps is bounded by its amplitude instead of
    growing as (omega h)^2. For the first two steps, c h^2 (qddot_{n+1} - qddot_n).
    """
    c = fo[_ERR_C]
    if st.counts[_STEPS] < 2:
        return c * h * h * (a1[i] - st.a[i])
    h1 = st.clock[_LAST_H]
    h2 = st.clock[_BACK_H]
    d0 = (q1[i] - st.q[i]) / h
    d1 = (st.q[i] - st.q_prev[i]) / h1
    d2 = (st.q_prev[i] - st.q_back[i]) / h2
    dd0 = (d0 - d1) / (h + h1)
    dd1 = (d1 - d2) / (h1 + h2)
    third = 6.0 * (dd0 - dd1) / (h + h1 + h2)
    return c * h * h * h * third


@kernel(inline=True)
def _output_error(
    cs: CompiledSystem,
    fo: np.ndarray,
    h: float,
    st: AlphaState,
    q1: np.ndarray,
    a1: np.ndarray,
    td: np.ndarray,
) -> float:
    """Local error estimate of the outputs (m): the larger of the tip position's and
    L times theta's, for the step just attempted (td holds its end time's data).

    The coordinates' local error is c h^3 d3q/dt3 (:func:`_coordinate_error`); it is
    mapped to the tip through the tip's position
    R + A(theta) T e~, linearised: A^T dR + (J ubar_t) dtheta + T_e de. Prescribed
    coordinates are exact and carry no error.
    """
    tp = cs.tip
    dR0 = _coordinate_error(fo, st, h, q1, a1, tp.ir)
    dR1 = _coordinate_error(fo, st, h, q1, a1, tp.ir + 1)
    dth = _coordinate_error(fo, st, h, q1, a1, tp.ith)
    prescribed = cs.layout.prescribed  # frame coordinates only, at most three
    for jj in range(prescribed.size):
        i = prescribed[jj]
        if i == tp.ir:
            dR0 = 0.0
        elif i == tp.ir + 1:
            dR1 = 0.0
        elif i == tp.ith:
            dth = 0.0
    L = td[TD_L]
    th = q1[tp.ith]
    c = math.cos(th)
    s = math.sin(th)
    T = tp.row
    ut0, ut1 = tip_offset(tp, L, q1)
    du0 = c * dR0 + s * dR1
    du1 = -s * dR0 + c * dR1
    e0 = tp.e0
    for jj in range(tp.index.size):
        j = tp.index[jj]
        de = _coordinate_error(fo, st, h, q1, a1, e0 + j)
        du0 += T[0, 1 + j] * de
        du1 += T[1, 1 + j] * de
    du0 -= ut1 * dth
    du1 += ut0 * dth
    tip = math.sqrt(du0 * du0 + du1 * du1)
    angle = L * abs(dth)
    return tip if tip > angle else angle


@kernel(inline=True)
def _interpolate(st: AlphaState, ts: float, out: np.ndarray) -> None:
    """The state at ts within the last step into out = [q, v, a, lam]: cubic Hermite for q
    (from q, qdot) and for qdot (from qdot, qddot), linear for the rest."""
    q, v, a, lam = st.q, st.v, st.a, st.lam
    q0, v0, a0, l0 = st.q_prev, st.v_prev, st.a_prev, st.lam_prev
    t = st.clock[_T]
    t0 = st.clock[_T_PREVIOUS]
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


#: The error ratio of a step grows like h^2 (a local error O(h^3) against an
#: allowance proportional to h).
_ORDER = 2.0
_SAFETY = 0.9
#: Step changes smaller than this are not made (each change costs the shift of the
#: pseudo-acceleration, and jitter in h is what makes a controller reject steps).
_DEADBAND = 1.2


@kernel(inline=True)
def _held_ratio(fo: np.ndarray, clock: np.ndarray, h: float, ratio: float) -> float:
    """The error ratio's envelope: its running maximum, released e-fold over the
    holding time.

    The local estimate of an oscillation passes through zero twice a period, while its
    phase drifts at a steady rate set by the peaks; controlling the instantaneous ratio
    would take long steps at those zeros, which cost accuracy. With several modes the
    envelope also catches the moments their estimates add up, as their errors do. The
    previous value is carried to this step's size with ratio ~ h^2.
    """
    previous = clock[_LAST_RATIO]
    last_h = clock[_LAST_H]
    if previous <= 0.0 or last_h <= 0.0:
        return ratio
    scale = h / last_h
    held = previous * scale * scale * math.exp(-h / fo[_HOLDING])
    return held if held > ratio else ratio


@kernel(inline=True)
def _next_step_factor(ratio: float) -> float:
    """The next step over this one after an accepted step of (held) ratio ``ratio``."""
    if ratio <= 0.0:
        return 2.0
    factor = _py_min(2.0, _py_max(0.2, _SAFETY * ratio ** (-1.0 / _ORDER)))
    if 1.0 <= factor <= _DEADBAND:
        return 1.0
    return factor


@kernel(inline=True)
def _step(
    cs: CompiledSystem,
    ws: Workspace,
    fo: np.ndarray,
    io: np.ndarray,
    st: AlphaState,
    scratch: np.ndarray,
    t_limit: float,
    info: np.ndarray,
    watch: np.ndarray,
    inbox: np.ndarray,
) -> int:
    """One accepted step ending at or before t_limit, or a failure status.

    Before every attempt (the first, and each retry after a halving) it looks for a
    signal (:func:`~varbeam.integrate.interrupt.signal_arrived`): then it returns
    _SIGNALLED with the state and the counters as they were at the last accepted step.
    """
    nq = cs.layout.n_coordinates
    nc = cs.layout.n_multipliers
    am, af = fo[_AM], fo[_AF]
    min_step, max_step = fo[_MIN_STEP], fo[_MAX_STEP]
    adaptive = io[_ADAPTIVE] != 0
    clock, counts = st.clock, st.counts
    abar_s, q1, v1, a1, abar1 = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4]
    lam1 = scratch[5, :nc]
    t = clock[_T]
    remaining = t_limit - t
    if remaining <= 0.0:
        info[_INFO_T] = t
        return _NOTHING_LEFT
    h = _py_min(clock[_H], remaining)
    if remaining - h < 1e-12 * _py_max(1.0, abs(t_limit)):
        h = remaining
    halvings = 0
    # the counters of the last accepted step, put back if a signal abandons this one
    rejected0, newton0, fails0 = counts[_REJECTED], counts[_NEWTON_IT], counts[_NEWTON_FAIL]
    factor0, residuals0, jacobians0 = counts[_FACTOR], counts[_RESIDUALS], counts[_JACOBIANS]
    while True:
        if signal_arrived(watch, inbox):
            counts[_REJECTED], counts[_NEWTON_IT], counts[_NEWTON_FAIL] = rejected0, newton0, fails0
            counts[_FACTOR], counts[_RESIDUALS], counts[_JACOBIANS] = (
                factor0,
                residuals0,
                jacobians0,
            )
            return _SIGNALLED
        _shifted_abar(fo, st, h, abar_s)
        converged, iterations, status = _attempt(cs, ws, fo, io, st, h, scratch)
        if status != _OK:
            info[_INFO_T] = t + h
            return status
        counts[_NEWTON_IT] += iterations
        if not converged:
            counts[_NEWTON_FAIL] += 1
            counts[_REJECTED] += 1
            halvings += 1
            if halvings > io[_MAX_HALVINGS] or h * 0.5 < min_step:
                info[_INFO_T] = t
                info[_INFO_H] = h
                info[_INFO_HALVINGS] = halvings - 1
                return _NEWTON_FAILED
            h *= 0.5
            continue
        if adaptive:
            # error per unit step: each step may spend its share h / span of the
            # run's tolerance, so that the errors add up to about the tolerance
            err = _output_error(cs, fo, h, st, q1, a1, ws.td)
            allowed = fo[_SHARE] * (fo[_ATOL] + fo[_RTOL] * ws.td[TD_L]) * h / fo[_SPAN]
            ratio = err / allowed
            held = _held_ratio(fo, clock, h, ratio)
            if held > 1.0 and h > min_step:
                counts[_REJECTED] += 1
                h = _py_max(h * _py_max(0.2, _SAFETY / math.sqrt(held)), min_step)
                continue
            clock[_H] = _py_min(_py_max(h * _next_step_factor(held), min_step), max_step)
            clock[_LAST_RATIO] = held
        # accept (abar_s is the shifted abar for this h)
        for i in range(nq):
            abar1[i] = ((1.0 - af) * a1[i] + af * st.a[i] - am * abar_s[i]) / (1.0 - am)
        clock[_T_PREVIOUS] = t
        clock[_BACK_H] = clock[_LAST_H]
        for i in range(nq):
            st.q_back[i] = st.q_prev[i]
            st.q_prev[i] = st.q[i]
            st.v_prev[i] = st.v[i]
            st.a_prev[i] = st.a[i]
            st.jerk[i] = (a1[i] - st.a[i]) / h
            st.q[i] = q1[i]
            st.v[i] = v1[i]
            st.a[i] = a1[i]
            st.abar[i] = abar1[i]
        for l in range(nc):
            st.lam_prev[l] = st.lam[l]
            st.lam[l] = lam1[l]
        clock[_T] = t + h
        clock[_LAST_H] = h
        counts[_HAS_LAST_H] = 1
        counts[_STEPS] += 1
        clock[_SMALLEST] = _py_min(clock[_SMALLEST], h)
        clock[_LARGEST] = _py_max(clock[_LARGEST], h)
        return _OK


@kernel(inline=True)
def _sample(st: AlphaState, times: np.ndarray, samples: np.ndarray, k: int) -> tuple[int, int]:
    """Sample the last step at every pending time it passed; then the finiteness check."""
    t = st.clock[_T]
    while k < times.size and times[k] <= t + 1e-12:
        if k >= samples.shape[0]:
            return k, _BUFFER_FULL
        _interpolate(st, times[k], samples[k])
        k += 1
    for i in range(st.q.size):
        if not (math.isfinite(st.q[i]) and math.isfinite(st.v[i])):
            return k, _NONFINITE
    return k, _OK


@kernel
def _advance(
    cs: CompiledSystem,
    ws: Workspace,
    fo: np.ndarray,
    io: np.ndarray,
    st: AlphaState,
    scratch: np.ndarray,
    t_stop: float,
    t_end: float,
    times: np.ndarray,
    samples: np.ndarray,
    resume: bool,
    info: np.ndarray,
    watch: np.ndarray,
    inbox: np.ndarray,
) -> tuple[int, int]:
    """Steps until t >= t_stop (never past t_end), sampling at ``times``.

    Returns (samples taken, status). With ``resume`` the sampling of the last accepted
    step is completed first (after a _BUFFER_FULL return). It also returns, with _OK
    and t < t_stop, after the first accepted step whose last attempt began past the
    monotonic time ``watch[W_DEADLINE]`` (s), and with _SIGNALLED when a signal
    arrives (:func:`_step`).
    """
    k = 0
    pending = resume  # the last accepted step still has to be sampled
    while True:
        # a single call site keeps k a plain int64 (no literal specialisation)
        if pending:
            k, status = _sample(st, times, samples, k)
            if status != _OK:
                return k, status
            if watch[W_NOW] > watch[W_DEADLINE]:  # (read at the step's last attempt)
                return k, _OK
        # base.reached(t, t_stop), inlined: the same criterion as the driver's
        if not st.clock[_T] < t_stop - 1e-12 * _py_max(1.0, abs(t_stop)):
            return k, _OK
        status = _step(cs, ws, fo, io, st, scratch, t_end, info, watch, inbox)
        if status != _OK:
            return k, status
        pending = True


@kernel
def _interpolate_at(st: AlphaState, ts: float, out: np.ndarray) -> None:
    """:func:`_interpolate` callable from Python."""
    _interpolate(st, ts, out)


# --------------------------------------------------------------------------
# the Python shell
# --------------------------------------------------------------------------
class GeneralizedAlpha(Stepper):
    """Index-3 generalized-alpha stepper with Newton iterations (see module docstring).

    Parameters
    ----------
    system : AssembledSystem
        The equations to integrate.
    t0 : float
        Initial time (s).
    q0, v0 : ndarray
        Initial coordinates and velocities (consistent with the constraints).
    options : GeneralizedAlphaOptions, optional
    """

    name = "generalized-alpha"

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
        super().__init__(system)
        ensure_fresh("integrate")
        self.options = o = options or GeneralizedAlphaOptions()
        self.alpha_m, self.alpha_f, self.gamma, self.beta = generalized_alpha_parameters(o.rho_inf)
        cs = system.compiled
        self._cs = cs
        self._ws = system.workspace()
        nq, nc = cs.layout.n_coordinates, cs.layout.n_multipliers
        q = np.array(q0, dtype=float)
        v = np.array(v0, dtype=float)
        t0 = float(t0)
        if evaluate_time(cs.length, cs.support, t0, self._ws.td) != TIME_OK:
            raise StepFailure(f"a profile of the model is not defined at t = {t0} s")
        if solve_accelerations(cs, self._ws, t0, self._ws.td, q, v, np.zeros(nq)) != SOLVE_OK:
            raise StepFailure(f"singular mass matrix at t = {t0:.6g} s")
        a = self._ws.sol[:nq].copy()
        lam = self._ws.sol[nq:].copy()
        h = min(o.step, o.max_step) if o.adaptive else o.step
        self.state = AlphaState(
            clock=np.array([t0, h, 0.0, t0, math.inf, 0.0, 0.0, 0.0]),
            counts=np.array([0, 0, 0, 0, 0, 0, 1, 1], dtype=np.int64),
            q=q,
            v=v,
            a=a,
            lam=lam,
            abar=a.copy(),
            jerk=np.zeros(nq),
            q_prev=q.copy(),
            v_prev=v.copy(),
            a_prev=a.copy(),
            lam_prev=lam.copy(),
            q_back=q.copy(),
        )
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
                o.span,
                local_error_constant(self.beta, self.gamma),
                TOLERANCE_SAFETY * accumulation_share(o.rho_inf),
                o.holding_time if o.holding_time is not None else o.span / 5.0,
                FLOOR_FACTOR,
            ],
            dtype=float,
        )
        self._iopts = np.array([int(o.adaptive), o.max_newton, o.max_halvings], dtype=np.int64)
        self._scratch = np.zeros((10, max(nq, nc)))
        self._watch, self._inbox = new_watch()

    # -- the state -----------------------------------------------------------
    @property
    def t(self) -> float:
        return float(self.state.clock[_T])

    @property
    def t_previous(self) -> float:
        return float(self.state.clock[_T_PREVIOUS])

    @property
    def h(self) -> float:
        """The next step (s)."""
        return float(self.state.clock[_H])

    @property
    def last_step(self) -> float | None:
        """The last accepted step (s), None before the first."""
        return float(self.state.clock[_LAST_H]) if self.state.counts[_HAS_LAST_H] else None

    q = property(lambda self: self.state.q)
    v = property(lambda self: self.state.v)
    a = property(lambda self: self.state.a)
    lam = property(lambda self: self.state.lam)

    @property
    def stats(self) -> IntegratorStats:
        c, k = self.state.counts, self.state.clock
        return IntegratorStats(
            steps=int(c[_STEPS]),
            rejected_steps=int(c[_REJECTED]),
            newton_iterations=int(c[_NEWTON_IT]),
            newton_failures=int(c[_NEWTON_FAIL]),
            factorizations=int(c[_FACTOR]),
            residual_evaluations=int(c[_RESIDUALS]),
            jacobian_evaluations=int(c[_JACOBIANS]),
            smallest_step=float(k[_SMALLEST]),
            largest_step=float(k[_LARGEST]),
        )

    def state_dict(self) -> dict[str, np.ndarray]:
        """The complete integrator state as named arrays (for checkpoints).

        Restoring it with :meth:`load_state_dict` into a stepper built from the same
        system and options continues the integration bit for bit.
        """
        return {name: np.array(value) for name, value in self.state._asdict().items()}

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """Restore a state saved by :meth:`state_dict`."""
        fields = {}
        if "q_back" not in state:  # a checkpoint from before the output error control
            state = {**state, "q_back": state["q_prev"]}
        for name in AlphaState._fields:
            dtype = np.int64 if name == "counts" else float
            fields[name] = np.array(state[name], dtype=dtype)
        missing = _CLOCK_SLOTS - fields["clock"].size
        if missing > 0:
            fields["clock"] = np.concatenate([fields["clock"], np.zeros(missing)])
        self.state = AlphaState(**fields)

    @property
    def settings(self) -> dict[str, float | str | bool]:
        o = self.options
        return {
            "method": self.name,
            "step": o.step,
            "rho_inf": o.rho_inf,
            "adaptive": o.adaptive,
            "rtol": o.rtol,
            "atol": o.atol,
            "newton_tol": o.newton_tol,
            "backend": "compiled",
        }

    # -- the contract --------------------------------------------------------
    def _step_impl(self, t_limit: float) -> None:
        # one compiled call that stops after the first accepted step
        t = self.t
        just_after = t + 3e-12 * max(1.0, abs(t))
        self._run(just_after, t_limit, np.zeros(0))

    def interpolate(self, t: float) -> Sample:
        cs = self._cs
        nq, nc = cs.layout.n_coordinates, cs.layout.n_multipliers
        out = np.empty(3 * nq + nc)
        _interpolate_at(self.state, float(t), out)
        return out[:nq], out[nq : 2 * nq], out[2 * nq : 3 * nq], out[3 * nq :]

    def _capacity(self, times: np.ndarray, t_stop: float) -> int:
        """Sample rows enough for one call: steps end at most one step past t_stop."""
        if self._sample_capacity is not None:
            return min(times.size, max(1, self._sample_capacity))
        o = self.options
        h_max = max(self.h, o.min_step, o.max_step if o.adaptive else 0.0)
        bound = t_stop + 2.0 * h_max + 1e-9 * max(1.0, abs(t_stop))
        return min(times.size, int(np.searchsorted(times, bound, side="right")) + 1)

    def advance(
        self,
        t_stop: float,
        t_end: float,
        sample_times: np.ndarray,
        wall_budget: float = math.inf,
        interrupt: InterruptFlag | None = None,
    ) -> list[Sample]:
        """Take steps until ``self.t >= t_stop`` without passing ``t_end`` (compiled).

        Same contract as :meth:`Stepper.advance`; a signal is seen before every Newton
        attempt (a step's first and every retry after a halving), through the wakeup
        pipe of ``interrupt``.
        """
        if self.status != "running":
            raise StepFailure(f"the stepper has {self.status} at t = {self.t:.6g} s")
        times = np.ascontiguousarray(sample_times, dtype=float)
        return self._run(t_stop, t_end, times, wall_budget, interrupt)

    def _run(
        self,
        t_stop: float,
        t_end: float,
        times: np.ndarray,
        wall_budget: float = math.inf,
        interrupt: InterruptFlag | None = None,
    ) -> list[Sample]:
        # the pipe is named afresh at every call: a closed one is never read
        watch = self._watch
        watch[W_FD] = interrupt.fd if interrupt is not None else -1.0
        watch[W_DEADLINE] = clock() + wall_budget
        try:
            return self._compiled_run(t_stop, t_end, times)
        finally:
            watch[W_FD] = -1.0

    def _compiled_run(self, t_stop: float, t_end: float, times: np.ndarray) -> list[Sample]:
        cs = self._cs
        nq, nc = cs.layout.n_coordinates, cs.layout.n_multipliers
        info = np.zeros(3)
        width = 3 * nq + nc
        samples: list[Sample] = []
        resume = False
        while True:
            buffer = np.empty((self._capacity(times, t_stop), width))
            k, status = _advance(
                cs,
                self._ws,
                self._fopts,
                self._iopts,
                self.state,
                self._scratch,
                float(t_stop),
                float(t_end),
                times,
                buffer,
                resume,
                info,
                self._watch,
                self._inbox,
            )
            for row in buffer[:k]:
                samples.append((row[:nq], row[nq : 2 * nq], row[2 * nq : 3 * nq], row[3 * nq :]))
            times = times[k:]
            if status != _BUFFER_FULL:
                break
            resume = True
        if status in (_OK, _SIGNALLED):
            return samples
        self.status = "failed"
        if status in (_LENGTH_UNDEFINED, _SUPPORT_UNDEFINED):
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
        """The profile's own error for a time outside its table."""
        model = self.system.model
        profiles = (
            [model.length] if status == _LENGTH_UNDEFINED else model.support.prescribed().values()
        )
        for profile in profiles:
            try:
                profile.evaluate(t)
            except ValueError as exc:
                return exc
        return ValueError(f"time {t} s is outside the table of a profile")


def warm_up() -> float:
    """Compile (or load from the on-disk cache) every kernel on a tiny model.

    Returns
    -------
    float
        Wall time spent (s): the compilation time on a cold cache, the loading
        time otherwise.
    """
    import time

    from varbeam.assembly.system import assemble
    from varbeam.model import Beam, BeamModel, ConstantRate

    start = time.perf_counter()
    beam = Beam.circular(0.03, 2000.0, 2e8)
    system = assemble(BeamModel(beam=beam, length=ConstantRate(1.0, 0.1), elements=1))
    q0, v0 = system.initial_state()
    stepper = GeneralizedAlpha(system, 0.0, q0, v0, GeneralizedAlphaOptions(step=1e-3))
    stepper.advance(2e-3, 2e-3, np.array([1e-3, 2e-3]))
    system.forces(0.0, q0, v0, np.zeros_like(q0), jacobian=True)
    return time.perf_counter() - start
