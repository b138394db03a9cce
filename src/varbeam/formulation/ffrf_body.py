"""Equations of motion of the variable-length FFRF beam (readable NumPy reference).

Generalized coordinates ``q = [R_x, R_y, theta, eta_1..eta_m, (phi)]``: the body
frame origin R (m) at the root, the body angle theta (rad), the elastic
coordinates eta (nodal coordinates, or Craig-Bampton coordinates of a reduced
model) and, with a tip body, its absolute angle phi (rad).

The derivation (docs/formulation.md) applies virtual work with the material
acceleration. In the body frame, with the augmented coordinates
e~ = [L; e] and c(xi) = Ldot (1 - xi)/L, the acceleration of the material point
at xi is

    a_b = A^T (Rddot - g) + N~ alpha + (1-xi) N~' gamma1 + (1-xi)^2 N~'' gamma2
          + J N~ delta + (1-xi) J N~' delta1

(gravity folded in), with the coefficient vectors

    alpha  = e~dd - thetadot^2 e~         gamma1 = 2 beta e~d + kappa e~
    gamma2 = beta^2 e~                    delta  = 2 thetadot e~d + thetaddot e~
    delta1 = 2 thetadot beta e~           beta = Ldot/L, kappa = Lddot/L - 2 beta^2

Testing with delta r = delta R + A (N delta e + delta theta J ubar) and the
constant integrals of :mod:`.shape_integrals` gives the generalized forces

    F_R     = mu A P,       P = int a_b
    F_theta = mu e~ . H,    H = int (J N~)^T a_b
    F_e     = mu G[1:] + K(L) e + D edot,   G = int N~^T a_b

with mu = rho A L. Each of P, G, H is linear in the coefficient vectors, which
keeps the Jacobians short: d(P, G, H)/dx = sum over coefficients of
(operator) x d(coefficient)/dx.

A tip payload rides with the tip material point (xi = 1, where c = 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .shape_integrals import J2, ShapeIntegrals

__all__ = [
    "BeamForces",
    "BeamOperators",
    "BodyParameters",
    "CoordinateLayout",
    "beam_forces",
    "rotation",
]


def rotation(theta: float) -> np.ndarray:
    """A(theta) = [[cos, -sin], [sin, cos]]."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class CoordinateLayout:
    """Where each group of generalized coordinates lives in q.

    Parameters
    ----------
    n_elastic : int
        Number of elastic coordinates.
    tip_body : bool
        Whether a rigid tip body adds its angle phi as the last coordinate.
    """

    n_elastic: int
    tip_body: bool = False

    R = slice(0, 2)
    theta = 2

    @property
    def elastic(self) -> slice:
        return slice(3, 3 + self.n_elastic)

    @property
    def phi(self) -> int | None:
        return 3 + self.n_elastic if self.tip_body else None

    @property
    def size(self) -> int:
        return 3 + self.n_elastic + (1 if self.tip_body else 0)


@dataclass(frozen=True)
class BodyParameters:
    """Physical constants of the beam and its payload, as the formulation uses them.

    Parameters
    ----------
    mass_per_length : float
        rho A (kg/m).
    bending_stiffness : float
        E I (N m^2).
    axial_stiffness : float
        E A (N).
    gravity : tuple of float
        Gravity vector (m/s^2).
    damping_mass, damping_stiffness : float
        Rayleigh coefficients (1/s and s).
    tip_mass : float
        Mass at the tip (kg), point mass or tip body.
    tip_inertia : float
        Tip body inertia about its centre (kg m^2); 0 for a point mass.
    tip_offset : float
        Distance from tip pin to the tip body centre (m).
    tip_body : bool
        Whether the payload is a rigid body with its own angle.
    """

    mass_per_length: float
    bending_stiffness: float
    axial_stiffness: float
    gravity: tuple[float, float] = (0.0, -9.81)
    damping_mass: float = 0.0
    damping_stiffness: float = 0.0
    tip_mass: float = 0.0
    tip_inertia: float = 0.0
    tip_offset: float = 0.0
    tip_body: bool = False


@dataclass
class BeamForces:
    """Result of :func:`beam_forces`.

    ``residual`` is F(q, qdot, qddot, t) = inertia - gravity + elastic + damping
    forces (without constraint forces); ``dq``, ``dv``, ``da`` are its Jacobians
    with respect to q, qdot and qddot (None unless requested). ``P``, ``G``, ``H``
    are the integrals named in the module docstring (body frame, per unit mu);
    ``tip_force`` is the tip payload's inertia-minus-gravity force in the body
    frame (N).
    """

    residual: np.ndarray
    dq: np.ndarray | None
    dv: np.ndarray | None
    da: np.ndarray | None
    P: np.ndarray
    G: np.ndarray
    H: np.ndarray
    tip_force: np.ndarray


@dataclass(frozen=True)
class BeamOperators:
    """Shape integrals arranged as the linear maps coefficient -> (P, G, H, tip).

    Built once per model by :meth:`from_integrals`; ``maps[name][coefficient]`` is
    the matrix that multiplies that coefficient vector in the integral ``name``.
    """

    integrals: ShapeIntegrals
    maps: dict[str, dict[str, np.ndarray]]

    @classmethod
    def from_integrals(cls, I: ShapeIntegrals) -> BeamOperators:
        JP0 = J2 @ I.mean
        maps = {
            "P": {
                "ab0": np.eye(2),
                "alpha": I.mean,
                "gamma1": I.mean,  # int (1-xi) N~' = int N~ (by parts, N~(0) = 0)
                "gamma2": I.mean2,
                "delta": JP0,
                "delta1": JP0,
            },
            "G": {
                "ab0": I.mean.T,
                "alpha": I.mass,
                "gamma1": I.transport,
                "gamma2": I.transport2,
                "delta": I.gyroscopic,
                "delta1": I.transport_rot,
            },
            "H": {
                "ab0": I.mean.T @ J2.T,
                "alpha": -I.gyroscopic,
                "gamma1": -I.transport_rot,
                "gamma2": -I.transport2_rot,
                "delta": I.mass,
                "delta1": I.transport,
            },
            "tip": {"ab0": np.eye(2), "alpha": I.tip, "delta": J2 @ I.tip},
        }
        return cls(I, maps)


def beam_forces(
    ops: BeamOperators,
    p: BodyParameters,
    layout: CoordinateLayout,
    length: tuple[float, float, float],
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    jacobian: bool | str = False,
) -> BeamForces:
    """Generalized forces of the beam (and tip payload) and optionally their Jacobians.

    Parameters
    ----------
    ops : BeamOperators
        Dense shape integrals (full or reduced) as linear maps.
    p : BodyParameters
        Physical constants.
    layout : CoordinateLayout
        Coordinate layout of q.
    length : tuple of float
        (L (m), dL/dt (m/s), d2L/dt2 (m/s^2)) at the current time.
    q, v, a : ndarray, shape (layout.size,)
        Coordinates, velocities and accelerations.
    jacobian : bool or "mass"
        Also return dF/dq, dF/dv, dF/da; ``"mass"`` returns only dF/da (the mass
        matrix), which is cheaper.

    Returns
    -------
    BeamForces
    """
    I = ops.integrals
    L, Ld, Ldd = length
    ne = layout.n_elastic
    ie = layout.elastic
    nq = layout.size
    th, thd, thdd = q[2], v[2], a[2]
    e, ed, edd = q[ie], v[ie], a[ie]
    A = rotation(th)
    mu = p.mass_per_length * L
    beta = Ld / L
    kappa = Ldd / L - 2.0 * beta * beta
    g = np.asarray(p.gravity, dtype=float)

    et = np.concatenate(([L], e))
    etd = np.concatenate(([Ld], ed))
    etdd = np.concatenate(([Ldd], edd))
    coeff = {
        "ab0": A.T @ (a[0:2] - g),
        "alpha": etdd - thd * thd * et,
        "gamma1": 2.0 * beta * etd + kappa * et,
        "gamma2": beta * beta * et,
        "delta": 2.0 * thd * etd + thdd * et,
        "delta1": 2.0 * thd * beta * et,
    }

    def combine(name: str) -> np.ndarray:
        return sum(op @ coeff[c] for c, op in ops.maps[name].items())

    P, G, H = combine("P"), combine("G"), combine("H")
    K = (p.bending_stiffness / L**3) * I.bending + (p.axial_stiffness / L) * I.axial
    Mee = mu * I.mass[1:, 1:]
    D = p.damping_mass * Mee + p.damping_stiffness * K

    res = np.zeros(nq)
    res[0:2] = mu * (A @ P)
    res[2] = mu * (et @ H)
    res[ie] = mu * G[1:] + K @ e + D @ ed

    # tip payload: point mass or rigid body on a pin at the tip material point
    T = I.tip
    tip_acc = coeff["ab0"] + T @ coeff["alpha"] + J2 @ (T @ coeff["delta"])
    ubar_tip = T @ et
    m_t = p.tip_mass
    tip_force = m_t * tip_acc
    if p.tip_body:
        iphi = layout.phi
        psi = q[iphi] - th
        e_psi = np.array([math.cos(psi), math.sin(psi)])
        Je_psi = J2 @ e_psi
        phid, phidd = v[iphi], a[iphi]
        ell = p.tip_offset
        tip_force = tip_force + m_t * ell * (phidd * Je_psi - phid * phid * e_psi)
        res[iphi] = ell * (Je_psi @ tip_force) + p.tip_inertia * phidd
    if m_t > 0.0:
        res[0:2] += A @ tip_force
        res[2] += (J2 @ ubar_tip) @ tip_force
        res[ie] += T[:, 1:].T @ tip_force

    out = BeamForces(res, None, None, None, P, G, H, tip_force)
    if not jacobian:
        return out

    # --- Jacobians: d(coefficient)/d(q, v, a), each (dim, nq) -------------
    E = np.zeros((ne + 1, nq))
    E[1:, ie] = np.eye(ne)
    dcoef: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    z2 = np.zeros((2, nq))
    dab_q = z2.copy()
    dab_q[:, 2] = -J2 @ coeff["ab0"]
    dab_a = z2.copy()
    dab_a[:, 0:2] = A.T
    dcoef["ab0"] = (dab_q, z2, dab_a)
    zn = np.zeros((ne + 1, nq))

    def col(vec: np.ndarray, idx: int) -> np.ndarray:
        m = np.zeros((ne + 1, nq))
        m[:, idx] = vec
        return m

    dcoef["alpha"] = (-thd * thd * E, col(-2.0 * thd * et, 2), E)
    dcoef["gamma1"] = (kappa * E, 2.0 * beta * E, zn)
    dcoef["gamma2"] = (beta * beta * E, zn, zn)
    dcoef["delta"] = (thdd * E, 2.0 * thd * E + col(2.0 * etd, 2), col(et, 2))
    dcoef["delta1"] = (2.0 * thd * beta * E, col(2.0 * beta * et, 2), zn)

    parts = (2,) if jacobian == "mass" else (0, 1, 2)

    def dcombine(name: str) -> list[np.ndarray]:
        """d(integral)/d(q, v, a); entries not in ``parts`` are left zero."""
        out_ = [np.zeros((ops.maps[name]["ab0"].shape[0], nq)) for _ in range(3)]
        for c, op in ops.maps[name].items():
            for k in parts:
                out_[k] += op @ dcoef[c][k]
        return out_

    dP, dG, dH = dcombine("P"), dcombine("G"), dcombine("H")
    dq = np.zeros((nq, nq))
    dv = np.zeros((nq, nq))
    da = np.zeros((nq, nq))
    targets = (dq, dv, da)
    for k in parts:
        target = targets[k]
        target[0:2] = mu * (A @ dP[k])
        target[2] = mu * (et @ dH[k])
        target[ie] = mu * dG[k][1:]
    dq[0:2, 2] += mu * (A @ (J2 @ P))
    dq[2, ie] += mu * H[1:]
    dq[ie, ie] += K
    dv[ie, ie] += D

    if m_t > 0.0:
        dacc = dcombine("tip")
        dF = [m_t * d for d in dacc]  # d(tip_force)/d(q, v, a)
        if p.tip_body:
            iphi = layout.phi
            dpsi = -m_t * ell * (phidd * e_psi + phid * phid * Je_psi)  # d tip_force / d psi
            dF[0][:, iphi] += dpsi
            dF[0][:, 2] -= dpsi
            dF[1][:, iphi] += -2.0 * m_t * ell * phid * e_psi
            dF[2][:, iphi] += m_t * ell * Je_psi
        Ju = J2 @ ubar_tip
        for k, target in enumerate((dq, dv, da)):
            target[0:2] += A @ dF[k]
            target[2] += Ju @ dF[k]
            target[ie] += T[:, 1:].T @ dF[k]
        dq[0:2, 2] += A @ (J2 @ tip_force)
        dq[2, ie] += (J2 @ T[:, 1:]).T @ tip_force
        if p.tip_body:
            iphi = layout.phi
            for k, target in enumerate((dq, dv, da)):
                target[iphi] = ell * (Je_psi @ dF[k])
            dphi = -ell * (e_psi @ tip_force)  # d(J e_psi)/d psi = -e_psi
            dq[iphi, iphi] += dphi
            dq[iphi, 2] -= dphi
            da[iphi, iphi] += p.tip_inertia

    out.dq, out.dv, out.da = dq, dv, da
    return out
