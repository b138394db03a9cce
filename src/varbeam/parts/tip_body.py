"""A rigid body on a frictionless pin at the beam tip (a hook, a bucket, a sensor pod).

It owns the coordinate ``tip.phi``: the absolute angle (rad) of the line from the
pin to its centre of mass, at distance ell. With psi = phi - theta and
e_psi = [cos psi, sin psi] (body frame), the centre's acceleration minus g is
a_t + ell (phiddot J e_psi - phidot^2 e_psi), so the force on the beam tip is

    f = m (a_t + ell (phiddot J e_psi - phidot^2 e_psi))

and the body's own equation is ell (J e_psi) . f + I_c phiddot = 0.
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from varbeam.jit import kernel
from varbeam.model import TipBody
from varbeam.parts.base import TD_LD, ForceScratch
from varbeam.parts.part import Drawing, PackContext, Part, SeriesSpec, register_kernels
from varbeam.parts.tip_point import (
    TipPoint,
    apply_tip_force,
    apply_tip_force_tangent,
    point_mass_energies,
    tip_acceleration,
    tip_acceleration_tangent,
    tip_marker,
)

__all__ = ["PART", "TipBodyOperators", "tip_body_residual", "tip_body_tangent"]


class TipBodyOperators(NamedTuple):
    """A tip body: mass (kg), inertia about its centre (kg m^2), offset ell (m),
    q index ``iphi`` and border position ``bphi`` of its angle, the tip's place ``point``."""

    mass: float
    inertia: float
    offset: float
    iphi: int
    bphi: int
    point: TipPoint


@kernel(internal=True)
def _tip_body_force(
    op: TipBodyOperators, td: np.ndarray, q: np.ndarray, v: np.ndarray, a: np.ndarray
) -> tuple[float, float, float, float, float, float]:
    """(ubar_t x, ubar_t y, f x, f y, cos psi, sin psi): tip position (m), force (N)."""
    ut0, ut1, at0, at1 = tip_acceleration(op.point, td, q, v, a)
    psi = q[op.iphi] - q[op.point.ith]
    ep0 = math.cos(psi)
    ep1 = math.sin(psi)
    phid = v[op.iphi]
    phidd = a[op.iphi]
    mt = op.mass
    mel = mt * op.offset
    f0 = mt * at0 + mel * (phidd * -ep1 - phid * phid * ep0)
    f1 = mt * at1 + mel * (phidd * ep0 - phid * phid * ep1)
    return ut0, ut1, f0, f1, ep0, ep1


@kernel(inline=True)
def tip_body_residual(
    op: TipBodyOperators,
    t: float,
    td: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    ws: ForceScratch,
) -> None:
    """Add the tip body's generalized forces (beam rows and its own ``tip.phi`` row)."""
    ut0, ut1, f0, f1, ep0, ep1 = _tip_body_force(op, td, q, v, a)
    ws.res[op.iphi] += op.offset * (-ep1 * f0 + ep0 * f1) + op.inertia * a[op.iphi]
    apply_tip_force(op.point, q, ut0, ut1, f0, f1, ws.res)
    ws.tip_scal[0], ws.tip_scal[1] = f0, f1


@kernel(inline=True)
def tip_body_tangent(
    op: TipBodyOperators,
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
    """Add the tip body's cq dF/dq + cv dF/dv + ca dF/da."""
    ut0, ut1, f0, f1, ep0, ep1 = _tip_body_force(op, td, q, v, a)
    tipd, tipb = ws.tip_d, ws.tip_b
    tip_acceleration_tangent(op.point, td, q, v, a, cq, cv, ca, op.mass, tipd, tipb)
    bphi, bth = op.bphi, op.point.bth
    jp0 = -ep1
    jp1 = ep0
    phid = v[op.iphi]
    phidd = a[op.iphi]
    mel = op.mass * op.offset
    ell = op.offset
    dpsi0 = -mel * (phidd * ep0 + phid * phid * jp0)  # d f / d psi
    dpsi1 = -mel * (phidd * ep1 + phid * phid * jp1)
    tipb[0, bphi] += cq * dpsi0 + cv * (-2.0 * mel * phid * ep0) + ca * (mel * jp0)
    tipb[1, bphi] += cq * dpsi1 + cv * (-2.0 * mel * phid * ep1) + ca * (mel * jp1)
    tipb[0, bth] -= cq * dpsi0
    tipb[1, bth] -= cq * dpsi1
    apply_tip_force_tangent(op.point, q, ut0, ut1, f0, f1, cq, tipd, tipb, ws)
    jbe, jbb = ws.jbe, ws.jbb
    tix = op.point.index
    for jj in range(tix.size):
        jbe[bphi, tix[jj]] += ell * (jp0 * tipd[0, jj] + jp1 * tipd[1, jj])
    for col in range(jbb.shape[0]):
        jbb[bphi, col] += ell * (jp0 * tipb[0, col] + jp1 * tipb[1, col])
    dphi = -ell * (ep0 * f0 + ep1 * f1)  # d(J e_psi)/d psi = -e_psi
    jbb[bphi, bphi] += cq * dphi
    jbb[bphi, bth] -= cq * dphi
    jbb[bphi, bphi] += ca * op.inertia


register_kernels(TipBodyOperators, tip_body_residual, tip_body_tangent)

_ANGLE = "tip.phi"


class TipBodyPart(Part):
    """The rigid body on a pin at the tip: it owns its angle ``tip.phi``."""

    name = "tip_body"
    model_type = TipBody

    def draw(self, item: TipBody) -> Drawing:
        return Drawing("payload", "on_rod", label=f"payload {item.mass:g} kg")

    def coordinates(self, item: TipBody, integrals) -> tuple[tuple[str, int], ...]:
        return ((_ANGLE, 1),)

    def pack(self, item: TipBody, ctx: PackContext) -> TipBodyOperators:
        iphi = ctx.coordinates.index(_ANGLE)
        return TipBodyOperators(
            float(item.mass),
            float(item.inertia),
            float(item.offset),
            int(iphi),
            int(ctx.border_position[iphi]),
            ctx.tip,
        )

    def initial_state(self, item: TipBody, coords, q: np.ndarray, v: np.ndarray) -> None:
        iphi = coords.index(_ANGLE)
        q[iphi], v[iphi] = item.angle, item.angular_velocity

    def held(self, item: TipBody, hanging: float | None, hub_rate: float) -> TipBody:
        angle = item.angle if hanging is None else hanging
        return dataclasses.replace(item, angle=angle, angular_velocity=0.0)

    def payload_mass(self, item: TipBody) -> float:
        return float(item.mass)

    def power(self, item: TipBody, system, t, q, v, forces) -> dict[str, np.ndarray]:
        # as for a point mass: the pin's force on the outward-moving tip material point
        return {"feed": forces.td[:, TD_LD] * forces.tip_force[:, 0]}

    def payload_position(self, item: TipBody, system, t, q, v) -> dict[str, np.ndarray]:
        """Centre of the body (inertial, m), its velocity (m/s), angle (rad) and rate."""
        kin = tip_marker(system, t, q, v)
        iphi = system.coordinates.index(_ANGLE)
        phi = np.atleast_2d(q)[:, iphi]
        phid = np.atleast_2d(v)[:, iphi]
        ell = item.offset
        turn = np.stack([-np.sin(phi), np.cos(phi)], axis=-1)
        return {
            "x": kin["x"] + ell * np.cos(phi),
            "y": kin["y"] + ell * np.sin(phi),
            "velocity": kin["velocity"] + ell * phid[:, None] * turn,
            "angle": phi,
            "angular_velocity": phid,
        }

    def energies(self, item: TipBody, system, t, q, v) -> dict[str, np.ndarray]:
        body = self.payload_position(item, system, t, q, v)
        out = point_mass_energies(item.mass, body, system.model.gravity)
        out["kinetic"] = out["kinetic"] + 0.5 * item.inertia * body["angular_velocity"] ** 2
        return out

    def compute_series(self, item: TipBody, system, t, q, v, a, lam, names):
        body = self.payload_position(item, system, t, q, v)
        values = {
            "tip_body_angle": body["angle"],
            "tip_body_x": body["x"],
            "tip_body_y": body["y"],
        }
        return {name: values[name] for name in names if name in values}


TipBodyPart.SERIES = {
    "tip_body_angle": SeriesSpec("rad", "absolute angle of the tip body's pin-to-centre line"),
    "tip_body_x": SeriesSpec("m", "inertial X of the tip body's centre of mass"),
    "tip_body_y": SeriesSpec("m", "inertial Y of the tip body's centre of mass"),
}

PART = TipBodyPart()
