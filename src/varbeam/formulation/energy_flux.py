"""Power balance of the discrete variable-length beam.

The total energy E = T + U + V_g of the material in [0, L(t)] (and of the tip
payload) changes only through the root, through the support and through damping.
Taking the actual velocities as virtual velocities in the equations of motion,
delta q = qdot, and using Reynolds' transport theorem for the material moving
with dX/dt = Ldot gives, exactly for the discretisation,

    dE/dt = P_feed + P_support - P_damping

    P_feed    = int_0^L m (a - g) . A w_c dX + Ldot (m |v(0)|^2 / 2 - m g . r(0))
                + e^T (dK/dt) e / 2 + Ldot f_tip,x
    P_support = -lambda^T C_q qdot
    P_damping = edot^T D edot

where w_c = [Ldot, 0] + c N' e is the part of the material velocity that the
virtual velocity qdot does not contain (material moving through the fixed-xi
nodes), c = Ldot (1 - xi)/L, and f_tip,x the body-frame axial component of the
tip payload's inertia-minus-gravity force. The integral is evaluated with the
same constant shape integrals as the equations of motion:

    int a_b . W dxi = G[0] + e~^T Gamma / L,   W = N~ e_0 + (1 - xi) N~' e~ / L,
    Gamma = P0^T ab0 + G1^T alpha + D~ gamma1 - G1J^T delta + D~J delta1
            + (int (1-xi)^3 N~'^T N~'') gamma2

with e~^T (int (1-xi)^3 N~'^T N~'') e~ = 3/2 e~^T D~ e~ - |N~'(0) e~|^2 / 2 (by parts).

For the continuum FORMULATION.md gives
dE/dt = Ldot [e(0) - N0 (1 + u_X(0)) - M0 w_XX(0)]; the discrete flux above tends
to it as the mesh is refined.
"""

from __future__ import annotations

import numpy as np

from .system import AssembledSystem

__all__ = ["power_balance"]


def power_balance(
    system: AssembledSystem, t: float, q: np.ndarray, v: np.ndarray, a: np.ndarray, lam: np.ndarray
) -> dict[str, float]:
    """Terms of dE/dt (W) at one state; see the module docstring.

    Parameters
    ----------
    system : AssembledSystem
        The system.
    t : float
        Time (s).
    q, v, a : ndarray
        Coordinates, velocities and accelerations (consistent with the equations).
    lam : ndarray
        Lagrange multipliers.

    Returns
    -------
    dict
        ``feed``, ``support``, ``damping`` (W) and their sum ``total`` = dE/dt.
    """
    I = system.integrals
    p = system.parameters
    L, Ld, Ldd = system.length_state(t)
    f = system.forces(t, q, v, a, counted=False)
    ie = system.layout.elastic
    e, ed = q[ie], v[ie]
    th, thd, thdd = q[2], v[2], a[2]
    beta = Ld / L
    kappa = Ldd / L - 2.0 * beta * beta
    et = np.concatenate(([L], e))
    etd = np.concatenate(([Ld], ed))
    etdd = np.concatenate(([Ldd], a[ie]))
    c, s = np.cos(th), np.sin(th)
    A = np.array([[c, -s], [s, c]])
    g = np.asarray(p.gravity, dtype=float)
    ab0 = A.T @ (a[0:2] - g)
    alpha = etdd - thd * thd * et
    gamma1 = 2.0 * beta * etd + kappa * et
    delta = 2.0 * thd * etd + thdd * et
    delta1 = 2.0 * thd * beta * et
    root = I.root_slope @ et
    gamma_vec = (
        I.mean.T @ ab0
        + I.transport.T @ alpha
        + I.flux @ gamma1
        - I.transport_rot.T @ delta
        + I.flux_rot @ delta1
    )
    e_term = beta * beta * (1.5 * et @ (I.flux @ et) - 0.5 * root @ root)
    mu = p.mass_per_length * L
    integral = mu * Ld * (f.G[0] + (et @ gamma_vec + e_term) / L)
    v0 = v[0:2] + beta * (A @ root)
    m = p.mass_per_length
    inflow = Ld * (0.5 * m * v0 @ v0 - m * g @ q[0:2])
    dK = Ld * (-3.0 * p.bending_stiffness / L**4 * I.bending - p.axial_stiffness / L**2 * I.axial)
    stiffening = 0.5 * e @ (dK @ e)
    tip = Ld * f.tip_force[0] if p.tip_mass > 0.0 else 0.0
    feed = float(integral + inflow + stiffening + tip)
    K = p.bending_stiffness / L**3 * I.bending + p.axial_stiffness / L * I.axial
    D = p.damping_mass * mu * I.mass[1:, 1:] + p.damping_stiffness * K
    damping = float(ed @ (D @ ed))
    support = float(-lam @ (system.constraint_jacobian(t, q) @ v))
    return {"feed": feed, "support": support, "damping": damping, "total": feed + support - damping}
