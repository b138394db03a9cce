"""Assembly: a :class:`~varbeam.model.BeamModel` turned into a constrained system.

The assembled system is the index-3 DAE

    F(t, q, qdot, qddot) + C_q^T lambda = 0,     C(t, q) = 0,

that the integrators of :mod:`varbeam.integrate` advance. The support adds
*prescribed-coordinate* constraints C = q[idx] - b(t): the pin fixes R = 0
(paper Eq. 31), the hub also fixes theta = theta_hub(t). The multipliers lambda
are the support reactions: the pin force on the beam is -lambda[0:2] (N), the hub
torque on the beam is -lambda[2] (N m).

``AssembledSystem`` is the contract between formulation and integration; an
integrator needs nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model import BeamModel, HubSupport, TipBody
from .ffrf_body import BeamForces, BeamOperators, BodyParameters, CoordinateLayout, beam_forces
from .shape_integrals import ShapeIntegrals, shape_integrals

__all__ = ["AssembledSystem", "assemble"]


@dataclass
class EvaluationCounter:
    """How often the system was evaluated (the integrators' cost statistics)."""

    residuals: int = 0
    jacobians: int = 0


@dataclass
class AssembledSystem:
    """The equations of one model in one discretisation (full or reduced).

    Attributes
    ----------
    model : BeamModel
        The model it was assembled from.
    integrals : ShapeIntegrals
        Constant shape integrals (nodal, or projected on a reduction basis).
    parameters : BodyParameters
        Physical constants used by the equations.
    layout : CoordinateLayout
        Positions of R, theta, elastic coordinates and phi in q.
    prescribed : ndarray of int
        Indices of coordinates fixed by the support (the constraint rows).
    label : str
        ``full`` or ``cms-B-A``.
    """

    model: BeamModel
    integrals: ShapeIntegrals
    parameters: BodyParameters
    layout: CoordinateLayout
    prescribed: np.ndarray
    label: str = "full"
    counter: EvaluationCounter = field(default_factory=EvaluationCounter)
    operators: BeamOperators = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.operators = BeamOperators.from_integrals(self.integrals)
        self._selector = np.zeros((self.n_multipliers, self.n_coordinates))
        self._selector[np.arange(self.n_multipliers), self.prescribed] = 1.0

    # -- sizes -------------------------------------------------------------
    @property
    def n_coordinates(self) -> int:
        return self.layout.size

    @property
    def n_multipliers(self) -> int:
        return int(self.prescribed.size)

    @property
    def free(self) -> np.ndarray:
        """Indices of the coordinates not fixed by the support (minimal coordinates)."""
        mask = np.ones(self.n_coordinates, dtype=bool)
        mask[self.prescribed] = False
        return np.nonzero(mask)[0]

    # -- time-dependent data ---------------------------------------------
    def length_state(self, t: float) -> tuple[float, float, float]:
        """(L (m), dL/dt (m/s), d2L/dt2 (m/s^2)) at time t (s)."""
        return self.model.length.evaluate(t)

    def prescribed_motion(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Values, rates and accelerations of the prescribed coordinates at t."""
        k = self.n_multipliers
        b, bd, bdd = np.zeros(k), np.zeros(k), np.zeros(k)
        support = self.model.support
        if isinstance(support, HubSupport):
            b[2], bd[2], bdd[2] = support.angle.evaluate(t)
        return b, bd, bdd

    # -- the DAE -------------------------------------------------------------
    def forces(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        a: np.ndarray,
        jacobian: bool | str = False,
        *,
        counted: bool = True,
    ) -> BeamForces:
        """F(t, q, qdot, qddot) and, if asked, its Jacobians (see :func:`beam_forces`).

        ``counted`` evaluations are the integrator's work, tallied in :attr:`counter`;
        post-processing passes ``counted=False``, so the counts do not depend on when
        results are written.
        """
        if counted:
            self.counter.residuals += 1
            if jacobian:
                self.counter.jacobians += 1
        return beam_forces(
            self.operators, self.parameters, self.layout, self.length_state(t), q, v, a, jacobian
        )

    def constraint(self, t: float, q: np.ndarray) -> np.ndarray:
        """C(t, q) = q[prescribed] - b(t)."""
        return q[self.prescribed] - self.prescribed_motion(t)[0]

    def constraint_jacobian(self, t: float, q: np.ndarray) -> np.ndarray:
        """C_q (constant selector matrix, shape (n_multipliers, n_coordinates))."""
        return self._selector

    # -- initial state ---------------------------------------------------
    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """q(0), qdot(0): straight undeformed beam at the initial angle, at rest."""
        q = np.zeros(self.n_coordinates)
        v = np.zeros(self.n_coordinates)
        model = self.model
        if isinstance(model.support, HubSupport):
            q[2], v[2], _ = model.support.angle.evaluate(0.0)
        else:
            q[2], v[2] = model.initial.theta, model.initial.theta_rate
        if isinstance(model.tip, TipBody):
            q[self.layout.phi] = model.tip.angle
            v[self.layout.phi] = model.tip.angular_velocity
        b, bd, _ = self.prescribed_motion(0.0)
        q[self.prescribed], v[self.prescribed] = b, bd
        return q, v

    def consistent_acceleration(
        self, t: float, q: np.ndarray, v: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Accelerations and multipliers that satisfy the equations at (t, q, v).

        Solves [[M, C_q^T], [C_q, 0]] [qddot; lambda] = [-F(t, q, v, 0); b''(t)]
        (F is affine in qddot with coefficient M).
        """
        nq, nc = self.n_coordinates, self.n_multipliers
        f = self.forces(t, q, v, np.zeros(nq), jacobian="mass")
        Cq = self.constraint_jacobian(t, q)
        mat = np.zeros((nq + nc, nq + nc))
        mat[:nq, :nq] = f.da
        mat[:nq, nq:] = Cq.T
        mat[nq:, :nq] = Cq
        rhs = np.concatenate([-f.residual, self.prescribed_motion(t)[2]])
        sol = np.linalg.solve(mat, rhs)
        return sol[:nq], sol[nq:]


def body_parameters(model: BeamModel) -> BodyParameters:
    """Physical constants of a model as the formulation uses them."""
    beam = model.beam
    tip = model.tip
    is_body = isinstance(tip, TipBody)
    return BodyParameters(
        mass_per_length=beam.mass_per_length,
        bending_stiffness=beam.bending_stiffness,
        axial_stiffness=beam.axial_stiffness,
        gravity=tuple(float(g) for g in model.gravity),
        damping_mass=beam.damping.mass_coefficient,
        damping_stiffness=beam.damping.stiffness_coefficient,
        tip_mass=model.tip_mass,
        tip_inertia=tip.inertia if is_body else 0.0,
        tip_offset=tip.offset if is_body else 0.0,
        tip_body=is_body,
    )


def assemble(
    model: BeamModel,
    integrals: ShapeIntegrals | None = None,
    label: str = "full",
) -> AssembledSystem:
    """Assemble the constrained system of ``model``.

    Parameters
    ----------
    model : BeamModel
        The physical model.
    integrals : ShapeIntegrals, optional
        Shape integrals to use (for instance a reduced set from
        :func:`varbeam.formulation.reduction.reduce`); by default the full nodal
        integrals of ``model.elements`` elements.
    label : str
        Name of the discretisation (``full``, ``cms-B-A``).
    """
    if integrals is None:
        integrals = shape_integrals(model.elements, sparse=False)
    elif integrals.elements != model.elements:
        raise ValueError("the shape integrals were built for another mesh")
    if not isinstance(integrals.mass, np.ndarray):
        integrals = integrals.dense()
    layout = CoordinateLayout(integrals.n_coordinates, isinstance(model.tip, TipBody))
    prescribed = np.array([0, 1, 2] if isinstance(model.support, HubSupport) else [0, 1])
    return AssembledSystem(
        model=model,
        integrals=integrals,
        parameters=body_parameters(model),
        layout=layout,
        prescribed=prescribed,
        label=label,
    )
