"""The floating-frame beam's fields at the samples: shape, velocity, energies, root loads.

Everything here is evaluated from the fields of the solution, by Gauss quadrature of
the velocity, strain and position fields along the beam. It does not reuse the
shape-integral matrices of the equations of motion, so the energy checks of the test
suite compare two independent computations of the same energy.

All functions take samples along a leading axis: ``q`` and ``v`` of shape
(k, n_coordinates), ``t`` of shape (k,); ``system`` is an assembled system.
"""

from __future__ import annotations

import numpy as np

from varbeam.discretisation.shape_functions import evaluate_fields, gauss_points
from varbeam.parts.membrane import membrane_states

__all__ = [
    "BeamSamples",
    "axial_forces",
    "beam_energies",
    "bending_moment",
    "neutral_axis",
    "root_loads",
    "transverse_deflection",
]


class BeamSamples:
    """Fields of the sampled states at chosen stations xi along the beam.

    Parameters
    ----------
    system : varbeam.assembly.system.AssembledSystem
        The system that produced the samples.
    t : ndarray, shape (k,)
        Sample times (s).
    q, v : ndarray, shape (k, n_coordinates)
        Coordinates and velocities.
    xi : ndarray, shape (p,)
        Mapped stations in [0, 1].
    """

    def __init__(self, system, t, q, v, xi):
        self.system = system
        self.t = np.atleast_1d(np.asarray(t, dtype=float))
        self.q = np.atleast_2d(q)
        self.v = np.atleast_2d(v)
        self.xi = np.asarray(xi, dtype=float)
        n = system.model.elements
        coords = system.coordinates
        ie = coords["beam.e"]
        self.theta = self.q[:, coords.index("frame.theta")]
        self.theta_rate = self.v[:, coords.index("frame.theta")]
        self.R = self.q[:, coords["frame.R"]]
        self.R_rate = self.v[:, coords["frame.R"]]
        I = system.integrals
        self.e = I.nodal(self.q[:, ie])
        self.ed = I.nodal(self.v[:, ie])
        lengths = np.array([system.length_state(float(s)) for s in self.t])
        self.L, self.Ld = lengths[:, 0], lengths[:, 1]
        self.f = evaluate_fields(self.e, n, self.xi)
        self.fd = evaluate_fields(self.ed, n, self.xi)

    def body_position(self) -> np.ndarray:
        """ubar = [L xi + u, w], shape (k, p, 2) (m)."""
        x = self.L[:, None] * self.xi[None, :] + self.f["u"]
        return np.stack([x, self.f["w"]], axis=-1)

    def body_velocity(self) -> np.ndarray:
        """Body-frame components of the material velocity, shape (k, p, 2) (m/s).

        V_b = [Ldot xi + udot, wdot] + c [L + u', w'] + thetadot J ubar, c = Ldot (1 - xi) / L,
        plus A^T Rdot.
        """
        L, Ld = self.L[:, None], self.Ld[:, None]
        xi = self.xi[None, :]
        c = Ld * (1.0 - xi) / L
        ub = self.body_position()
        thd = self.theta_rate[:, None]
        vx = Ld * xi + self.fd["u"] + c * (L + self.f["du"]) - thd * ub[..., 1]
        vy = self.fd["w"] + c * self.f["dw"] + thd * ub[..., 0]
        th = self.theta
        cos, sin = np.cos(th)[:, None], np.sin(th)[:, None]
        rdx, rdy = self.R_rate[:, 0][:, None], self.R_rate[:, 1][:, None]
        vx = vx + cos * rdx + sin * rdy
        vy = vy - sin * rdx + cos * rdy
        return np.stack([vx, vy], axis=-1)

    def inertial_position(self) -> np.ndarray:
        """r = R + A ubar, shape (k, p, 2) (m)."""
        ub = self.body_position()
        th = self.theta
        cos, sin = np.cos(th)[:, None], np.sin(th)[:, None]
        x = self.R[:, 0][:, None] + cos * ub[..., 0] - sin * ub[..., 1]
        y = self.R[:, 1][:, None] + sin * ub[..., 0] + cos * ub[..., 1]
        return np.stack([x, y], axis=-1)


def _quadrature_stations(n: int, order: int = 5) -> tuple[np.ndarray, np.ndarray]:
    eta, w = gauss_points(order)
    xi = ((np.arange(n)[:, None] + eta[None, :]) / n).ravel()
    return xi, np.tile(w / n, n)


def _quadrature_stations(n: int, order: int = 5) -> tuple[np.ndarray, np.ndarray]:
    eta, w = gauss_points(order)
    xi = ((np.arange(n)[:, None] + eta[None, :]) / n).ravel()
    return xi, np.tile(w / n, n)


def beam_energies(system, t, q, v) -> dict[str, np.ndarray]:
    """Kinetic, strain and gravitational energy (J) of the beam alone.

    The gravity energy is -integral of m g . r dX (zero at the origin).
    """
    model = system.model
    beam = model.beam
    n = model.elements
    xi, w = _quadrature_stations(n)
    s = BeamSamples(system, t, q, v, xi)
    m = beam.mass_per_length
    L = s.L
    vb = s.body_velocity()
    kinetic = 0.5 * m * L * np.einsum("p,kp->k", w, np.sum(vb * vb, axis=-1))
    wxx = s.f["ddw"] / L[:, None] ** 2
    strain = 0.5 * L * np.einsum("p,kp->k", w, beam.bending_stiffness * wxx**2)
    if beam.strain == "quadratic":
        strain = strain + membrane_states(n, beam.axial_stiffness, L, s.e)[0]
    else:
        eps = s.f["du"] / L[:, None]
        strain = strain + 0.5 * L * np.einsum("p,kp->k", w, beam.axial_stiffness * eps**2)
    g = np.asarray(model.gravity, dtype=float)
    gravity = -m * L * np.einsum("p,kp->k", w, s.inertial_position() @ g)
    return {"kinetic": kinetic, "strain": strain, "gravity": gravity}


def axial_forces(system, t, q) -> tuple[np.ndarray, np.ndarray]:
    """The axial force N = EA eps (N, > 0 in tension) of each element at the samples.

    eps is u_X with the linear strain and the element's (constant) membrane strain
    u_X + w_X^2 / 2 with the quadratic one; u is linear on an element, so both are
    constant along it. Returns the elements' centres X / L, shape (n,), and the forces,
    shape (k, n) (element 0 at the root).
    """
    n = system.model.elements
    centres = (np.arange(n) + 0.5) / n
    s = BeamSamples(system, t, q, np.zeros_like(np.atleast_2d(q)), centres)
    beam = system.model.beam
    if beam.strain == "quadratic":
        strain = membrane_states(n, 1.0, s.L, s.e)[1]
    else:
        strain = s.f["du"] / s.L[:, None]
    return centres, beam.axial_stiffness * strain


def root_loads(system, t, q) -> dict[str, np.ndarray]:
    """Bending moment M0 = EI w_XX(0+) (N m) and axial force N0 = EA eps(0+) (N) at the root.

    Recovered from the elastic coordinates of the first element; eps is its axial
    strain (:func:`axial_forces`). The moment is positive when it bends the beam
    towards +w (body y) along the beam.
    """
    s = BeamSamples(system, t, q, np.zeros_like(np.atleast_2d(q)), np.array([0.0]))
    beam = system.model.beam
    moment = beam.bending_stiffness * s.f["ddw"][:, 0] / s.L**2
    return {"moment": moment, "axial_force": axial_forces(system, t, q)[1][:, 0]}


def neutral_axis(system, t, q, xi) -> np.ndarray:
    """Inertial positions (m) of the neutral axis at stations xi, shape (k, p, 2)."""
    s = BeamSamples(system, t, q, np.zeros_like(np.atleast_2d(q)), xi)
    return s.inertial_position()


def transverse_deflection(system, t, q, xi) -> np.ndarray:
    """Elastic transverse displacement w (m, body frame) at stations xi, shape (k, p)."""
    s = BeamSamples(system, t, q, np.zeros_like(np.atleast_2d(q)), xi)
    return s.f["w"]


def bending_moment(system, t, q, xi) -> np.ndarray:
    """Bending moment EI w_XX (N m) at stations xi, shape (k, p)."""
    s = BeamSamples(system, t, q, np.zeros_like(np.atleast_2d(q)), xi)
    return system.model.beam.bending_stiffness * s.f["ddw"] / s.L[:, None] ** 2
