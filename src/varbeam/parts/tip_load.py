"""Applied loads at the beam tip: a force and a torque given as functions of time.

The force F(t) (N) acts at the tip material point, given in the inertial frame or in
the body frame; the torque M(t) (N m, counter-clockwise) acts on the tip section,
whose rotation is theta + w_X(L) (small elastic slope). Their virtual work is

    delta W = F . delta r_tip + M (delta theta + delta w_xi(1) / L),

so the load enters as the tip force f = -A^T F (body frame) of :mod:`.tip_point`
and as -M on the theta row and -M N~'_w(1) / L on the elastic rows.
"""

from __future__ import annotations

import math
from typing import ClassVar, NamedTuple

import numpy as np

from varbeam.jit import kernel
from varbeam.model import TipLoad
from varbeam.parts.base import TD_L, TD_LD, ForceScratch
from varbeam.parts.part import PackContext, Part, SeriesSpec, register_kernels
from varbeam.parts.profiles import ProfileSet, encode_profiles, profile_eval
from varbeam.parts.tip_point import (
    TipPoint,
    apply_tip_force,
    apply_tip_force_tangent,
    tip_acceleration,
)

__all__ = ["PART", "TipLoadOperators", "tip_load_residual", "tip_load_tangent"]


class TipLoadOperators(NamedTuple):
    """A tip load: ``body_frame`` (force components in the body frame);
    ``profiles`` F_x, F_y (N), M (N m); ``slope`` = N~'_w(1) (augmented row, 1/xi);
    ``slope_index`` its nonzero elastic indices; the tip's place ``point``; ``values``
    (3,), scratch: the last residual's body-frame force against the motion (N) and
    torque (N m), which the power balance reads."""

    body_frame: bool
    profiles: ProfileSet
    slope: np.ndarray
    slope_index: np.ndarray
    point: TipPoint
    values: np.ndarray


@kernel(internal=True)
def tip_load_values(op: TipLoadOperators, t: float, theta: float) -> tuple[float, float, float]:
    """(f x, f y, M): the load as a body-frame tip force *against* the motion (N), torque."""
    # int64 indices, not literals: one compiled profile_eval for all callers
    fx = profile_eval(op.profiles, np.int64(0), t)[0]
    fy = profile_eval(op.profiles, np.int64(1), t)[0]
    torque = profile_eval(op.profiles, np.int64(2), t)[0]
    if op.body_frame:
        return -fx, -fy, torque
    c = math.cos(theta)
    s = math.sin(theta)
    return -(c * fx + s * fy), -(-s * fx + c * fy), torque


@kernel(inline=True)
def tip_load_residual(
    op: TipLoadOperators,
    t: float,
    td: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    ws: ForceScratch,
) -> None:
    """Add the load's generalized forces (minus its virtual work) at time t (s)."""
    ut0, ut1, _, _ = tip_acceleration(op.point, td, q, v, a)
    f0, f1, torque = tip_load_values(op, t, q[op.point.ith])
    op.values[0], op.values[1], op.values[2] = f0, f1, torque
    apply_tip_force(op.point, q, ut0, ut1, f0, f1, ws.res)
    ws.res[op.point.ith] -= torque
    L = td[TD_L]
    for jj in range(op.slope_index.size):
        j = op.slope_index[jj]
        ws.res[op.point.e0 + j] -= torque * op.slope[1 + j] / L


@kernel(inline=True)
def tip_load_tangent(
    op: TipLoadOperators,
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
    """Add the load's tangent: only its geometry depends on q (an inertial force turns
    with theta in the body frame: d(A^T F)/dtheta = -J A^T F)."""
    ut0, ut1, _, _ = tip_acceleration(op.point, td, q, v, a)
    f0, f1, _ = tip_load_values(op, t, q[op.point.ith])
    tipd, tipb = ws.tip_d, ws.tip_b
    tipd[:] = 0.0
    tipb[:] = 0.0
    if not op.body_frame:
        tipb[0, op.point.bth] = cq * f1
        tipb[1, op.point.bth] = -cq * f0
    apply_tip_force_tangent(op.point, q, ut0, ut1, f0, f1, cq, tipd, tipb, ws)


# --------------------------------------------------------------------------
# post-processing (NumPy)
# --------------------------------------------------------------------------
def load_power(
    tip_row: np.ndarray,
    slope_row: np.ndarray,
    force_body: np.ndarray,
    torque: np.ndarray,
    length: tuple[np.ndarray, np.ndarray],
    theta: tuple[np.ndarray, np.ndarray],
    R_rate: np.ndarray,
    e: np.ndarray,
    e_rate: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """(power of the load (W), its share of the feed term (W)) at k samples.

    The power is F . v_tip + M omega_tip with the tip's material velocity and the
    rotation rate of the tip section, omega_tip = thetadot + d/dt (w_xi(1) / L). The
    equations' virtual velocity (qdot) misses the material's outward motion at the
    tip, so the energy balance also needs Ldot f_x + M Ldot w_xi(1) / L^2, with
    f = -F_b the load as a force against the motion (the same term as for a
    payload): that share is reported with the feed.

    Parameters
    ----------
    tip_row, slope_row : ndarray
        N~(1) (2, m) and the w row of N~'(1) (m,).
    force_body : ndarray, shape (k, 2)
        F in the body frame (N).
    torque : ndarray, shape (k,)
        M (N m).
    length, theta : (value, rate)
        L (m), L' (m/s); theta (rad), theta' (rad/s); shape (k,) each.
    R_rate, e, e_rate : ndarray, shape (k, ...)
        Frame velocity (m/s), elastic coordinates and their rates.
    """
    L, Ld = length
    th, thd = theta
    c, s = np.cos(th), np.sin(th)
    et = np.hstack([L[:, None], e])
    etd = np.hstack([Ld[:, None], e_rate])
    ut = et @ tip_row.T
    v_body = np.stack([-thd * ut[:, 1], thd * ut[:, 0]], axis=1) + etd @ tip_row.T
    v_tip = R_rate + np.stack(
        [c * v_body[:, 0] - s * v_body[:, 1], s * v_body[:, 0] + c * v_body[:, 1]], axis=1
    )
    slope = e @ slope_row[1:]
    omega = thd + e_rate @ slope_row[1:] / L - Ld * slope / L**2
    f0, f1 = force_body[:, 0], force_body[:, 1]
    power = (c * f0 - s * f1) * v_tip[:, 0] + (s * f0 + c * f1) * v_tip[:, 1] + torque * omega
    feed = -Ld * f0 + torque * Ld * slope / L**2
    return power, feed


register_kernels(TipLoadOperators, tip_load_residual, tip_load_tangent)


class TipLoadPart(Part):
    """A force and a torque at the tip, functions of time: forces only, no coordinates."""

    name = "tip_load"
    model_type = TipLoad

    def pack(self, item: TipLoad, ctx: PackContext) -> TipLoadOperators:
        slope = np.ascontiguousarray(np.asarray(ctx.integrals.tip_slope, dtype=float)[1])
        return TipLoadOperators(
            item.frame == "body",
            encode_profiles(item.profiles()),
            slope,
            np.nonzero(slope[1:] != 0.0)[0].astype(np.int64),
            ctx.tip,
            np.zeros(3),
        )

    def outputs(self, item: TipLoad, operators: TipLoadOperators) -> tuple[np.ndarray, ...]:
        return (operators.values,)

    def power(self, item: TipLoad, system, t, q, v, forces) -> dict[str, np.ndarray]:
        op = forces.operators[self.name]
        (values,) = forces.outputs[self.name]
        td = forces.td
        coords = system.coordinates
        ith, ie, ir = coords.index("frame.theta"), coords["beam.e"], coords["frame.R"]
        # the kernel's force is against the motion: the load itself is its negative
        load, share = load_power(
            np.asarray(system.integrals.tip),
            op.slope,
            -values[:, :2],
            values[:, 2],
            (td[:, TD_L], td[:, TD_LD]),
            (q[:, ith], v[:, ith]),
            v[:, ir],
            q[:, ie],
            v[:, ie],
        )
        return {"load": load, "feed": share}

    SERIES: ClassVar[dict[str, SeriesSpec]] = {
        "power_load": SeriesSpec("W", "power of the applied tip force and torque")
    }


PART = TipLoadPart()
