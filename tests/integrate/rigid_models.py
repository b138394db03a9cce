"""Rigid-body models with a variable-length first link (independent references).

Derived from angular-momentum balances, independently of the FFRF code:

* the pinned rod of length L(t), mass per length m, fed at the pin (the inflow
  carries no angular momentum about the pin):

      d/dt (m L^3/3 thetadot) = -(m L^2/2) g cos(theta) - L e_theta x F_tip

* with a point mass m_t at the tip, F_tip = m_t (r_tip'' - g), or a rigid body
  (mass M, inertia I_c about its centre, centre at distance l from the tip pin
  along the absolute angle phi) on a pin at the tip:

      M r_c'' = F_pin + M g,   I_c phi'' = -l e_phi x F_pin,   F_tip = F_pin,
      r_c = L e_theta + l e_phi.

Here a x b = a_x b_y - a_y b_x and g = (0, -g).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def rigid_pendulum(
    theta0: float,
    length,
    t_eval: np.ndarray,
    m: float,
    g: float = 9.81,
    tip_mass: float = 0.0,
    body: tuple[float, float, float, float] | None = None,
) -> dict[str, np.ndarray]:
    """Integrate the rigid model; ``length(t) -> (L, Ldot, Lddot)``.

    ``body`` is (M, I_c, l, phi0). Returns theta (and phi) at ``t_eval``.
    """

    def rhs(t, y):
        L, Ld, Ldd = length(t)
        th, thd = y[0], y[1]
        e = np.array([np.cos(th), np.sin(th)])
        ep = np.array([-e[1], e[0]])
        gvec = np.array([0.0, -g])
        if body is None:
            # (m L^3/3 + m_t L^2) thdd = -m L^2 Ld thd - (m L^2/2 + m_t L) g cos - 2 m_t L Ld thd
            inertia = m * L**3 / 3 + tip_mass * L**2
            rhs_ = -(m * L**2 + 2 * tip_mass * L) * Ld * thd - (
                m * L**2 / 2 + tip_mass * L
            ) * g * np.cos(th)
            return [thd, rhs_ / inertia]
        M, Ic, ell, _ = body
        ph, phd = y[2], y[3]
        f = np.array([np.cos(ph), np.sin(ph)])
        fp = np.array([-f[1], f[0]])
        # r_c'' = a0 + thdd * (L ep) + phdd * (l fp), with
        a0 = Ldd * e + 2 * Ld * thd * ep - L * thd**2 * e - ell * phd**2 * f
        # equations linear in (thdd, phdd):
        # rod:  m L^2 Ld thd + m L^3/3 thdd + m L^2/2 g cos + L e x M (r_c'' - g) = 0
        # body: Ic phdd + l f x M (r_c'' - g) = 0
        A = np.array(
            [
                [m * L**3 / 3 + M * L * _cross(e, L * ep), M * L * _cross(e, ell * fp)],
                [M * ell * _cross(f, L * ep), Ic + M * ell * _cross(f, ell * fp)],
            ]
        )
        b = -np.array(
            [
                m * L**2 * Ld * thd + m * L**2 / 2 * g * np.cos(th) + M * L * _cross(e, a0 - gvec),
                M * ell * _cross(f, a0 - gvec),
            ]
        )
        thdd, phdd = np.linalg.solve(A, b)
        return [thd, thdd, phd, phdd]

    y0 = [theta0, 0.0] if body is None else [theta0, 0.0, body[3], 0.0]
    sol = solve_ivp(
        rhs, (t_eval[0], t_eval[-1]), y0, t_eval=t_eval, rtol=1e-12, atol=1e-12, method="DOP853"
    )
    out = {"theta": sol.y[0]}
    if body is not None:
        out["phi"] = sol.y[2]
    return out
