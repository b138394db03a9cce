"""Generalized-alpha for index-3 constrained systems (Arnold and Bruls 2007).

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
dqddot = beta' dq); the iteration matrix is built from the analytic Jacobians of
F and scaled as in Bottasso, Bauchau and Cardona (2007): the dynamic rows are
divided by beta' and the multipliers solved for in the same units, which keeps its
condition number independent of h.

Adaptive steps use the local error estimate of the Newmark update,
err = (beta - 1/6) h^2 (qddot_{n+1} - qddot_n), which is O(h^3) per step; on a step
size change the pseudo-acceleration is shifted by (alpha_m - alpha_f)(h_new - h) times
the estimated jerk, so that abar keeps approximating qddot(t + (alpha_m - alpha_f) h).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..formulation.system import AssembledSystem
from .base import StepFailure, Stepper

__all__ = ["GeneralizedAlpha", "GeneralizedAlphaOptions", "generalized_alpha_parameters"]

#: Newton accepts increments that stall (shrink by less than half) below this
#: multiple of newton_tol: they sit at the round-off floor of the linear solve.
ROUND_OFF_FLOOR = 100.0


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
        Control the step by the local error estimate.
    rtol, atol : float
        Relative and absolute local error tolerances of the adaptive mode
        (atol in m or rad).
    min_step, max_step : float
        Bounds of the step (s).
    newton_tol : float
        Newton stops when every increment |dq_i| <= newton_tol (1 + |q_i|) (m or rad),
        or when the increments stall below 100 newton_tol (round-off floor).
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


class GeneralizedAlpha(Stepper):
    """Index-3 generalized-alpha stepper with Newton iterations (see module docstring)."""

    name = "generalized-alpha"

    def __init__(
        self,
        system: AssembledSystem,
        t0: float,
        q0: np.ndarray,
        v0: np.ndarray,
        options: GeneralizedAlphaOptions | None = None,
    ):
        super().__init__(system, t0, q0, v0)
        self.options = options or GeneralizedAlphaOptions()
        self.alpha_m, self.alpha_f, self.gamma, self.beta = generalized_alpha_parameters(
            self.options.rho_inf
        )
        self.abar = self.a.copy()
        self.h = (
            min(self.options.step, self.options.max_step)
            if self.options.adaptive
            else (self.options.step)
        )
        self._previous = (self.t, self.q.copy(), self.v.copy(), self.a.copy(), self.lam.copy())
        self._last_h: float | None = None
        self._jerk = np.zeros_like(self.a)
        free = np.ones(system.n_coordinates, dtype=bool)
        free[system.prescribed] = False
        self._error_mask = free

    # -- checkpoints -----------------------------------------------------------
    def state_dict(self) -> dict[str, np.ndarray]:
        """The complete integrator state as named float arrays (for checkpoints).

        Restoring it with :meth:`load_state_dict` into a stepper built from the
        same system and options continues the integration bit for bit.
        """
        t0, q0, v0, a0, l0 = self._previous
        stats = self.stats
        counter = self.system.counter
        return {
            "t": np.array([self.t, self.t_previous, t0]),
            "q": self.q.copy(),
            "v": self.v.copy(),
            "a": self.a.copy(),
            "lam": self.lam.copy(),
            "abar": self.abar.copy(),
            "jerk": self._jerk.copy(),
            "previous_q": q0.copy(),
            "previous_v": v0.copy(),
            "previous_a": a0.copy(),
            "previous_lam": l0.copy(),
            "step": np.array([self.h, np.nan if self._last_h is None else self._last_h]),
            "counts": np.array(
                [
                    stats.steps,
                    stats.rejected_steps,
                    stats.newton_iterations,
                    stats.newton_failures,
                    stats.factorizations,
                    counter.residuals,
                    counter.jacobians,
                ],
                dtype=np.int64,
            ),
            "step_range": np.array([stats.smallest_step, stats.largest_step]),
        }

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """Restore a state saved by :meth:`state_dict`."""
        t = np.asarray(state["t"], dtype=float)
        self.t, self.t_previous = float(t[0]), float(t[1])
        for name in ("q", "v", "a", "lam", "abar"):
            setattr(self, name, np.array(state[name], dtype=float))
        self._jerk = np.array(state["jerk"], dtype=float)
        self._previous = (
            float(t[2]),
            *(np.array(state[f"previous_{k}"], dtype=float) for k in ("q", "v", "a", "lam")),
        )
        h, last_h = (float(x) for x in state["step"])
        self.h = h
        self._last_h = None if np.isnan(last_h) else last_h
        c = [int(x) for x in state["counts"]]
        s = self.stats
        s.steps, s.rejected_steps, s.newton_iterations, s.newton_failures, s.factorizations = c[:5]
        self.system.counter.residuals, self.system.counter.jacobians = c[5], c[6]
        s.smallest_step, s.largest_step = (float(x) for x in state["step_range"])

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
        }

    # -- one attempt -------------------------------------------------------
    def _attempt(self, h: float):
        """Try a step of size h; return the new state or None if Newton fails."""
        sys_ = self.system
        am, af, gam, bet = self.alpha_m, self.alpha_f, self.gamma, self.beta
        t1 = self.t + h
        abar = self._shifted_abar(h)
        a = self.a.copy()  # predictor: qddot_{n+1} = qddot_n
        abar1 = ((1.0 - af) * a + af * self.a - am * abar) / (1.0 - am)
        q = self.q + h * self.v + h * h * ((0.5 - bet) * abar + bet * abar1)
        v = self.v + h * ((1.0 - gam) * abar + gam * abar1)
        lam = self.lam.copy()
        beta_p = (1.0 - am) / (bet * h * h * (1.0 - af))
        gamma_p = gam / (bet * h)
        nq, nc = sys_.n_coordinates, sys_.n_multipliers
        mat = np.zeros((nq + nc, nq + nc))
        tol = self.options.newton_tol
        previous_norm = math.inf
        for iteration in range(1, self.options.max_newton + 1):
            f = sys_.forces(t1, q, v, a, jacobian=True)
            Cq = sys_.constraint_jacobian(t1, q)
            r_eq = (f.residual + Cq.T @ lam) / beta_p
            r_c = sys_.constraint(t1, q)
            mat[:nq, :nq] = f.da + (gamma_p / beta_p) * f.dv + f.dq / beta_p
            mat[:nq, nq:] = Cq.T
            mat[nq:, :nq] = Cq
            mat[nq:, nq:] = 0.0
            try:
                sol = np.linalg.solve(mat, -np.concatenate([r_eq, r_c]))
            except np.linalg.LinAlgError:
                return None, iteration
            self.stats.factorizations += 1
            dq = sol[:nq]
            if not np.all(np.isfinite(sol)):
                return None, iteration
            q = q + dq
            v = v + gamma_p * dq
            a = a + beta_p * dq
            lam = lam + beta_p * sol[nq:]
            norm = float(np.max(np.abs(dq) / (1.0 + np.abs(q))))
            if norm <= tol:
                return (t1, q, v, a, lam), iteration
            if iteration >= 2 and norm > 0.5 * previous_norm and norm <= ROUND_OFF_FLOOR * tol:
                # the increments stopped shrinking just above tol: round-off of the iteration
                # matrix (its condition number grows like n^4 with the clamped-root frame),
                # so more iterations cannot improve q
                return (t1, q, v, a, lam), iteration
            if iteration >= 3 and norm > 0.5 * previous_norm and norm > 1e3 * tol:
                return None, iteration  # not converging quadratically: give up early
            previous_norm = norm
        return None, self.options.max_newton

    def _error_norm(self, h: float, a1: np.ndarray) -> float:
        o = self.options
        err = (self.beta - 1.0 / 6.0) * h * h * (a1 - self.a)
        scale = o.atol + o.rtol * np.abs(self.q)
        ratio = (err / scale)[self._error_mask]
        return float(np.sqrt(np.mean(ratio * ratio))) if ratio.size else 0.0

    # -- the contract --------------------------------------------------------
    def step(self, t_limit: float) -> None:
        o = self.options
        remaining = t_limit - self.t
        if remaining <= 0.0:
            raise StepFailure(f"step called at t = {self.t} s with nothing left to integrate")
        h = min(self.h, remaining)
        if remaining - h < 1e-12 * max(1.0, abs(t_limit)):
            h = remaining
        halvings = 0
        while True:
            result, iterations = self._attempt(h)
            self.stats.newton_iterations += iterations
            if result is None:
                self.stats.newton_failures += 1
                self.stats.rejected_steps += 1
                halvings += 1
                if halvings > o.max_halvings or h * 0.5 < o.min_step:
                    raise StepFailure(
                        f"Newton iterations did not converge at t = {self.t:.6g} s "
                        f"(step {h:.3g} s after {halvings - 1} halvings)"
                    )
                h *= 0.5
                continue
            t1, q1, v1, a1, lam1 = result
            if o.adaptive:
                err = self._error_norm(h, a1)
                factor = 0.9 * err ** (-1.0 / 3.0) if err > 0.0 else 5.0
                factor = min(5.0, max(0.2, factor))
                if err > 1.0 and h > o.min_step:
                    self.stats.rejected_steps += 1
                    h = max(h * factor, o.min_step)
                    continue
                self.h = min(max(h * factor, o.min_step), o.max_step)
            self._accept(h, t1, q1, v1, a1, lam1)
            return

    def _shifted_abar(self, h: float) -> np.ndarray:
        """abar_n re-centred for a step h (it approximates qddot(t_n + (alpha_m - alpha_f) h))."""
        if self._last_h is None or h == self._last_h:
            return self.abar
        return self.abar + (self.alpha_m - self.alpha_f) * (h - self._last_h) * self._jerk

    def _accept(self, h, t1, q1, v1, a1, lam1) -> None:
        am, af = self.alpha_m, self.alpha_f
        abar1 = ((1.0 - af) * a1 + af * self.a - am * self._shifted_abar(h)) / (1.0 - am)
        self._previous = (self.t, self.q, self.v, self.a, self.lam)
        self._jerk = (a1 - self.a) / h
        self.t_previous = self.t
        self.t, self.q, self.v, self.a, self.lam = t1, q1, v1, a1, lam1
        self.abar = abar1
        self._last_h = h
        self.stats.record_step(h)

    def interpolate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        t0, q0, v0, a0, l0 = self._previous
        h = self.t - t0
        if h <= 0.0 or t >= self.t:
            return self.q.copy(), self.v.copy(), self.a.copy(), self.lam.copy()
        if t <= t0:
            return q0.copy(), v0.copy(), a0.copy(), l0.copy()
        s = (t - t0) / h
        # cubic Hermite for q (from q, qdot) and for qdot (from qdot, qddot); linear for the rest
        h00, h10, h01, h11 = (
            2 * s**3 - 3 * s**2 + 1,
            s**3 - 2 * s**2 + s,
            -2 * s**3 + 3 * s**2,
            (s**3 - s**2),
        )
        q = h00 * q0 + h10 * h * v0 + h01 * self.q + h11 * h * self.v
        v = h00 * v0 + h10 * h * a0 + h01 * self.v + h11 * h * self.a
        a = (1 - s) * a0 + s * self.a
        lam = (1 - s) * l0 + s * self.lam
        return q, v, a, lam
