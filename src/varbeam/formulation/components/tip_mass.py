"""A point mass fixed to the beam tip (payload of a crane or elevator rope).

Its inertia-minus-gravity force f = m_t a_t acts at the tip material point
(:mod:`.tip_point`); it owns no coordinates.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ...jit import kernel
from .base import ForceScratch
from .tip_point import (
    TipPoint,
    apply_tip_force,
    apply_tip_force_tangent,
    tip_acceleration,
    tip_acceleration_tangent,
)

__all__ = ["TipMassOperators", "tip_mass_residual", "tip_mass_tangent"]


class TipMassOperators(NamedTuple):
    """A tip point mass: ``active`` (bool), ``mass`` (kg), the tip's place ``point``."""

    active: bool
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
