"""Distributed fluid drag on the beam: wind on a crane rope, current on a lowered line.

Morison-type drag per unit length of the beam, on the velocity of the material
relative to the fluid, split along the local tangent t and normal n of the
neutral axis::

    f = -k_n |V_n| V_n n - k_t |V_t| V_t t,    k = 1/2 rho_f C d   (kg/m^2)

with V_n = V . n, V_t = V . t and V = v - U the material's velocity relative to the
fluid's U(t) (uniform in space). In the body frame of the floating-frame beam, at
the mapped station xi (docs/formulation.md, section 1)::

    ubar = [L xi + u, w],   g = d ubar / d xi = [L + u', w'],   t = g / |g|,
    V = [L' xi + udot, wdot] + c g + thetadot J ubar + A^T (Rdot - U),
    c = L' (1 - xi) / L,

where c g is the transport of the material flowing through the guide. The virtual
displacement of a material point at fixed time is dr = dR + A (J ubar dtheta + N de)
(the mapping xi = X / L(t) is fixed at a fixed time), so the drag adds, with the
force against the motion F = -f and X = L xi::

    F_R += int A F dX,   F_theta += int (J ubar) . F dX,   F_e += int N^T F dX

to the generalized forces (Gauss quadrature, :data:`GAUSS_POINTS` per element). Its
power on the material, int f . v dX, is the ``drag`` term of the energy balance
(negative in still fluid; a current can feed energy in). The material's velocity is
(dr/dq) qdot plus the feed velocity w = A ([L' xi, 0] + c g) that a virtual velocity
does not see; the equations balance the former, so int F . w dX joins the ``feed``
term, as a payload's L' f_x does.

Per unit length of what: X is the unstretched length fed at the guide (the
small-strain beam's measure); the diameter is the undeformed one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from varbeam.discretisation.shape_functions import (
    element_augmented_dofs,
    element_shape,
    gauss_points,
)
from varbeam.jit import kernel
from varbeam.model import ConstantRate, Profile
from varbeam.parts.base import TD_L, TD_LD, ForceScratch
from varbeam.parts.part import PackContext, Part, SeriesSpec, register_kernels
from varbeam.parts.profiles import ProfileSet, encode_profiles, profile_eval

__all__ = ["GAUSS_POINTS", "PART", "Drag", "DragOperators", "drag_force"]

#: Gauss points per element: the integrand abs(V) V is not a polynomial; 4 points make
#: the quadrature error (h^8 for smooth integrands) negligible next to the mesh's.
GAUSS_POINTS = 4


@dataclass(frozen=True)
class Drag:
    """Distributed fluid drag on the beam (see the module docstring).

    Parameters
    ----------
    fluid_density : float
        rho_f (kg/m^3), > 0.
    normal_coefficient : float
        C_dn, >= 0 (about 1.2 for a cylinder in crossflow).
    tangential_coefficient : float
        C_dt, >= 0 (skin friction along the beam; 0 by default).
    diameter : float
        Reference diameter d (m), > 0.
    velocity : tuple of Profile
        The fluid's velocity U_x(t), U_y(t) (m/s), inertial frame, uniform in space.
    """

    fluid_density: float
    normal_coefficient: float
    diameter: float
    tangential_coefficient: float = 0.0
    velocity: tuple[Profile, Profile] = (ConstantRate(0.0, 0.0), ConstantRate(0.0, 0.0))

    def __post_init__(self) -> None:
        checks = (
            ("fluid_density", self.fluid_density, 0.0, False),
            ("normal_coefficient", self.normal_coefficient, 0.0, True),
            ("tangential_coefficient", self.tangential_coefficient, 0.0, True),
            ("diameter", self.diameter, 0.0, False),
        )
        for name, value, low, closed in checks:
            ok = math.isfinite(value) and (value >= low if closed else value > low)
            if not ok:
                bound = ">= 0" if closed else "> 0"
                raise ValueError(f"loads.drag.{name} must be finite and {bound}, got {value}")
        if len(self.velocity) != 2:
            raise ValueError("loads.drag.velocity must have two components (m/s)")

    @property
    def coefficients(self) -> tuple[float, float]:
        """(k_n, k_t) = 1/2 rho_f C d (kg/m^2)."""
        half = 0.5 * self.fluid_density * self.diameter
        return half * self.normal_coefficient, half * self.tangential_coefficient


class DragOperators(NamedTuple):
    """The drag's constant operators.

    ``coefficients`` (k_n, k_t) (kg/m^2); ``velocity`` U_x(t), U_y(t) (m/s); per
    quadrature station p: ``xi`` and ``weight`` (in xi, summing to 1), ``index`` (p, k)
    elastic indices (from ``e0``) with the ``rows`` (p, 4, k) of u, w, du/dxi, dw/dxi
    on them; q indices ``e0``, ``ir``, ``ith`` and border positions ``br``, ``bth``;
    ``power`` (2,): the drag's power on the material and its feed share (W), written
    by the residual.
    """

    coefficients: np.ndarray
    velocity: ProfileSet
    xi: np.ndarray
    weight: np.ndarray
    index: np.ndarray
    rows: np.ndarray
    e0: int
    ir: int
    ith: int
    br: int
    bth: int
    power: np.ndarray


def drag_stations(integrals, points: int = GAUSS_POINTS):
    """Quadrature stations of the drag: (xi, weight, index, rows), see DragOperators.

    Nodal integrals: each station's rows hold its element's (up to 6) coordinates;
    reduced ones (e = Phi eta): the rows are projected on the basis, dense over eta.
    """
    n = integrals.elements
    eta, w = gauss_points(points)
    basis = integrals.basis
    width = 6 if basis is None else basis.shape[1]
    count = n * points
    xi = np.empty(count)
    weight = np.empty(count)
    index = np.zeros((count, width), dtype=np.int64)
    rows = np.zeros((count, 4, width))
    for i in range(1, n + 1):
        N, dN, _ = element_shape(n, i, eta)
        dofs = element_augmented_dofs(i)[1:] - 1  # elastic index per local column
        local = np.stack([N[:, 0, 1:], N[:, 1, 1:], dN[:, 0, 1:], dN[:, 1, 1:]], axis=1)
        local[:, :, dofs < 0] = 0.0  # the clamped root node
        dofs = np.where(dofs < 0, 0, dofs)
        sl = slice((i - 1) * points, i * points)
        xi[sl] = (i - 1 + eta) / n
        weight[sl] = w / n
        if basis is None:
            index[sl] = dofs
            rows[sl] = local
        else:
            index[sl] = np.arange(width)
            rows[sl] = local @ basis[dofs]
    return xi, weight, index, rows


@kernel(inline=True)
def drag_force(k_n: float, k_t: float, V0: float, V1: float, g0: float, g1: float):
    """F = -f (N/m) for the relative velocity V and the tangent vector g (body frame),
    and its derivatives: returns (F0, F1, DV (4), DG (4)) with DV = dF/dV, DG = dF/dg
    row-major."""
    gn = math.hypot(g0, g1)
    t0, t1 = g0 / gn, g1 / gn
    n0, n1 = -t1, t0
    vt = V0 * t0 + V1 * t1
    vn = V0 * n0 + V1 * n1
    an, at = abs(vn), abs(vt)
    fn, ft = k_n * an * vn, k_t * at * vt
    F0 = fn * n0 + ft * t0
    F1 = fn * n1 + ft * t1
    # dF/dV = 2 k_n |V_n| n n^T + 2 k_t |V_t| t t^T
    cn, ct = 2.0 * k_n * an, 2.0 * k_t * at
    dv00 = cn * n0 * n0 + ct * t0 * t0
    dv01 = cn * n0 * n1 + ct * t0 * t1
    dv11 = cn * n1 * n1 + ct * t1 * t1
    # dF/dg = (b_n n + b_t t) n^T / |g| (t and n turn with g; |g| scales nothing)
    bn = (k_t * at * vt - 2.0 * k_n * an * vt) / gn
    bt = (2.0 * k_t * at * vn - k_n * an * vn) / gn
    w0 = bn * n0 + bt * t0
    w1 = bn * n1 + bt * t1
    return F0, F1, dv00, dv01, dv01, dv11, w0 * n0, w0 * n1, w1 * n0, w1 * n1


@kernel(inline=True)
def _station_state(op: DragOperators, p: int, L: float, Ld: float, q, v, U0: float, U1: float):
    """ubar, g = d ubar/dxi and V (body frame) at station p, and the feed velocity c."""
    xi = op.xi[p]
    u = 0.0
    w = 0.0
    du = 0.0
    dw = 0.0
    ud = 0.0
    wd = 0.0
    for jj in range(op.index.shape[1]):
        j = op.e0 + op.index[p, jj]
        r = op.rows[p]
        u += r[0, jj] * q[j]
        w += r[1, jj] * q[j]
        du += r[2, jj] * q[j]
        dw += r[3, jj] * q[j]
        ud += r[0, jj] * v[j]
        wd += r[1, jj] * v[j]
    ub0 = L * xi + u
    ub1 = w
    g0 = L + du
    g1 = dw
    c = Ld * (1.0 - xi) / L
    thd = v[op.ith]
    V0 = Ld * xi + ud + c * g0 - thd * ub1 + U0
    V1 = wd + c * g1 + thd * ub0 + U1
    return ub0, ub1, g0, g1, V0, V1, c


@kernel(inline=True)
def _relative_frame_velocity(op: DragOperators, t: float, q, v):
    """cos, sin of theta and A^T (Rdot - U) (m/s), body frame."""
    Ux = profile_eval(op.velocity, np.int64(0), t)[0]
    Uy = profile_eval(op.velocity, np.int64(1), t)[0]
    th = q[op.ith]
    cs = math.cos(th)
    sn = math.sin(th)
    dx = v[op.ir] - Ux
    dy = v[op.ir + 1] - Uy
    return cs, sn, cs * dx + sn * dy, -sn * dx + cs * dy, Ux, Uy


@kernel(internal=True)
def drag_residual(op: DragOperators, t: float, td, q, v, a, fs: ForceScratch) -> None:
    """Add the drag's generalized forces (against the motion) and its power."""
    L, Ld = td[TD_L], td[TD_LD]
    k_n, k_t = op.coefficients[0], op.coefficients[1]
    cs, sn, U0, U1, Ux, Uy = _relative_frame_velocity(op, t, q, v)
    res = fs.res
    # the fluid's velocity in the body frame: V + A^T U is the material's own
    Ub0 = cs * Ux + sn * Uy
    Ub1 = -sn * Ux + cs * Uy
    power = 0.0
    share = 0.0
    for p in range(op.xi.size):
        ub0, ub1, g0, g1, V0, V1, c = _station_state(op, p, L, Ld, q, v, U0, U1)
        out = drag_force(k_n, k_t, V0, V1, g0, g1)
        F0, F1 = out[0], out[1]
        scale = L * op.weight[p]
        res[op.ir] += scale * (cs * F0 - sn * F1)
        res[op.ir + 1] += scale * (sn * F0 + cs * F1)
        res[op.ith] += scale * (ub0 * F1 - ub1 * F0)
        r = op.rows[p]
        for jj in range(op.index.shape[1]):
            res[op.e0 + op.index[p, jj]] += scale * (r[0, jj] * F0 + r[1, jj] * F1)
        power -= scale * (F0 * (V0 + Ub0) + F1 * (V1 + Ub1))
        # the feed velocity [L' xi, 0] + c g: the part of the material's velocity that
        # the virtual velocity (dr/dq) qdot misses
        share += scale * (F0 * (Ld * op.xi[p] + c * g0) + F1 * c * g1)
    op.power[0] = power
    op.power[1] = share


@kernel(internal=True)
def drag_tangent(op: DragOperators, t: float, td, q, v, a, cq, cv, ca, fs: ForceScratch) -> None:
    """Add cq dF/dq + cv dF/dv of the drag (it does not depend on the accelerations)."""
    L, Ld = td[TD_L], td[TD_LD]
    k_n, k_t = op.coefficients[0], op.coefficients[1]
    cs, sn, U0, U1, _, _ = _relative_frame_velocity(op, t, q, v)
    jee, jeb, jbe, jbb = fs.jee, fs.jeb, fs.jbe, fs.jbb
    kb = (jee.shape[1] - 1) // 2
    br, bth = op.br, op.bth
    thd = v[op.ith]
    width = op.index.shape[1]
    for p in range(op.xi.size):
        ub0, ub1, g0, g1, V0, V1, c = _station_state(op, p, L, Ld, q, v, U0, U1)
        F0, F1, d00, d01, d10, d11, g00, g01, g10, g11 = drag_force(k_n, k_t, V0, V1, g0, g1)
        scale = L * op.weight[p]
        r = op.rows[p]
        # columns of the border: Rdot (through A^T), theta (A^T (Rdot - U)) and thetadot
        # dV/dRdot_x = (c, -s), dV/dRdot_y = (s, c); dV/dtheta = (U1, -U0); dV/dthd = J ubar
        cols = ((br, cv * cs, -cv * sn), (br + 1, cv * sn, cv * cs))
        for k in range(2):
            col, x0, x1 = cols[k]
            dF0 = d00 * x0 + d01 * x1
            dF1 = d10 * x0 + d11 * x1
            _add_border_column(op, jbb, jeb, col, r, width, p, scale, cs, sn, ub0, ub1, dF0, dF1)
        x0 = cq * U1 - cv * ub1
        x1 = -cq * U0 + cv * ub0
        dF0 = d00 * x0 + d01 * x1
        dF1 = d10 * x0 + d11 * x1
        _add_border_column(op, jbb, jeb, bth, r, width, p, scale, cs, sn, ub0, ub1, dF0, dF1)
        # d(A F)/dtheta = A J F
        jbb[br, bth] += cq * scale * (-cs * F1 - sn * F0)
        jbb[br + 1, bth] += cq * scale * (-sn * F1 + cs * F0)
        # elastic columns: V through e (c g' + thetadot J N) and edot (N), g through e
        for jj in range(width):
            j = op.index[p, jj]
            nu, nw, dnu, dnw = r[0, jj], r[1, jj], r[2, jj], r[3, jj]
            x0 = cq * (c * dnu - thd * nw) + cv * nu
            x1 = cq * (c * dnw + thd * nu) + cv * nw
            dF0 = d00 * x0 + d01 * x1 + cq * (g00 * dnu + g01 * dnw)
            dF1 = d10 * x0 + d11 * x1 + cq * (g10 * dnu + g11 * dnw)
            jbe[br, j] += scale * (cs * dF0 - sn * dF1)
            jbe[br + 1, j] += scale * (sn * dF0 + cs * dF1)
            # (J ubar) . F with ubar through N: cq (N_u F1 - N_w F0)
            jbe[bth, j] += scale * (ub0 * dF1 - ub1 * dF0 + cq * (nu * F1 - nw * F0))
            for ii in range(width):
                i = op.index[p, ii]
                jee[i, j - i + kb] += scale * (r[0, ii] * dF0 + r[1, ii] * dF1)


@kernel(inline=True)
def _add_border_column(op, jbb, jeb, col, r, width, p, scale, cs, sn, ub0, ub1, dF0, dF1):
    """Add the rows of one border column, given the force's derivative (dF0, dF1)."""
    jbb[op.br, col] += scale * (cs * dF0 - sn * dF1)
    jbb[op.br + 1, col] += scale * (sn * dF0 + cs * dF1)
    jbb[op.bth, col] += scale * (ub0 * dF1 - ub1 * dF0)
    for ii in range(width):
        i = op.index[p, ii]
        jeb[i, col] += scale * (r[0, ii] * dF0 + r[1, ii] * dF1)


register_kernels(DragOperators, drag_residual, drag_tangent)


class DragPart(Part):
    """Distributed drag: forces on the beam's frame and elastic coordinates, no state."""

    name = "drag"
    model_type = Drag
    SERIES: ClassVar[dict[str, SeriesSpec]] = {
        "power_drag": SeriesSpec("W", "power of the fluid drag on the beam (int f . v dX)"),
    }

    def pack(self, item: Drag, ctx: PackContext) -> DragOperators:
        coords, position = ctx.coordinates, ctx.border_position
        ir, ith = coords.index("frame.R"), coords.index("frame.theta")
        xi, weight, index, rows = drag_stations(ctx.integrals)
        return DragOperators(
            np.array(item.coefficients, dtype=float),
            encode_profiles(item.velocity),
            xi,
            weight,
            index,
            rows,
            int(coords.index("beam.e")),
            int(ir),
            int(ith),
            int(position[ir]),
            int(position[ith]),
            np.zeros(2),
        )

    def outputs(self, item: Drag, operators: DragOperators) -> tuple[np.ndarray, ...]:
        return (operators.power,)

    def power(self, item: Drag, system, t, q, v, forces) -> dict[str, np.ndarray]:
        (power,) = forces.outputs[self.name]
        return {"drag": power[:, 0], "feed": power[:, 1]}


PART = DragPart()
