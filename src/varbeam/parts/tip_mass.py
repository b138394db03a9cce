"""A point mass fixed to the beam tip (payload of a crane or elevator rope).

Its inertia-minus-gravity force f = m_t a_t acts at the tip material point
(:mod:`.tip_point`); it owns no coordinates.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from varbeam.jit import kernel
from varbeam.model import TipMass
from varbeam.parts.base import TD_LD, ForceScratch
from varbeam.parts.part import Drawing, PackContext, Part, register_kernels
from varbeam.parts.tip_point import (
    TipPoint,
    apply_tip_force,
    apply_tip_force_tangent,
    point_mass_energies,
    tip_acceleration,
    tip_acceleration_tangent,
    tip_marker,
)

__all__ = ["PART", "TipMassOperators", "tip_mass_residual", "tip_mass_tangent"]


class TipMassOperators(NamedTuple):
    """A tip point mass: ``mass`` (kg), the tip's place ``point``."""

    mass: float
    point: TipPoint


@kernel(inline=True)
def tip_mass_residual(
    op: TipMassOperators,
    t: float,
    td: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    ws: ForceScratch,
) -> None:
    """Add the point mass's generalized forces; its body-frame force goes to ``ws.tip_scal``."""
    ut0, ut1, at0, at1 = tip_acceleration(op.point, td, q, v, a)
    f0 = op.mass * at0
    f1 = op.mass * at1
    apply_tip_force(op.point, q, ut0, ut1, f0, f1, ws.res)
    ws.tip_scal[0], ws.tip_scal[1] = f0, f1


@kernel(inline=True)
def tip_mass_tangent(
    op: TipMassOperators,
    t: float,
    td: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    cq: float,
    cv: float,
    ca: float,
    ws: ForceScratch,
) -> None:
    """Add the point mass's cq dF/dq + cv dF/dv + ca dF/da."""
    ut0, ut1, at0, at1 = tip_acceleration(op.point, td, q, v, a)
    tip_acceleration_tangent(op.point, td, q, v, a, cq, cv, ca, op.mass, ws.tip_d, ws.tip_b)
    apply_tip_force_tangent(
        op.point, q, ut0, ut1, op.mass * at0, op.mass * at1, cq, ws.tip_d, ws.tip_b, ws
    )


register_kernels(TipMassOperators, tip_mass_residual, tip_mass_tangent)


class TipMassPart(Part):
    """The point mass at the tip: forces at the tip marker, no coordinates of its own."""

    name = "tip_mass"
    model_type = TipMass

    def draw(self, item: TipMass) -> Drawing:
        return Drawing("payload", "point", label=f"payload {item.mass:g} kg")

    def pack(self, item: TipMass, ctx: PackContext) -> TipMassOperators:
        return TipMassOperators(float(item.mass), ctx.tip)

    def payload_mass(self, item: TipMass) -> float:
        return float(item.mass)

    def power(self, item: TipMass, system, t, q, v, forces) -> dict[str, np.ndarray]:
        # the tip material point moves outward with L': the payload's force on it,
        # against the motion, does the work L' f_x that the virtual velocity misses
        return {"feed": forces.td[:, TD_LD] * forces.tip_force[:, 0]}

    def payload_position(self, item: TipMass, system, t, q, v) -> dict[str, np.ndarray]:
        kin = tip_marker(system, t, q, v)
        return {"x": kin["x"], "y": kin["y"], "velocity": kin["velocity"]}

    def energies(self, item: TipMass, system, t, q, v) -> dict[str, np.ndarray]:
        kin = self.payload_position(item, system, t, q, v)
        return point_mass_energies(item.mass, kin, system.model.gravity)


PART = TipMassPart()
