"""The beam body: variable-length FFRF beam, full (banded) or reduced (dense).

Generalized coordinates it acts on: ``frame.R`` (m), ``frame.theta`` (rad) and its
own ``beam.e`` (nodal elastic coordinates, or Craig-Bampton coordinates).

The derivation (``docs/formulation.md``) applies virtual work with the material
acceleration. In the body frame, with the augmented coordinates e~ = [L; e] and
c(xi) = Ldot (1 - xi)/L, the acceleration of the material point at xi is

    a_b = A^T (Rddot - g) + N~ alpha + (1-xi) N~' gamma1 + (1-xi)^2 N~'' gamma2
          + J N~ delta + (1-xi) J N~' delta1

(gravity folded in), with the coefficient vectors

    alpha  = e~dd - thetadot^2 e~         gamma1 = 2 beta e~d + kappa e~
    gamma2 = beta^2 e~                    delta  = 2 thetadot e~d + thetaddot e~
    delta1 = 2 thetadot beta e~           beta = Ldot/L, kappa = Lddot/L - 2 beta^2

Testing with delta r = delta R + A (N delta e + delta theta J ubar) and the
constant integrals of :mod:`..shape_integrals` gives the generalized forces

    F_R     = mu A P,       P = int a_b
    F_theta = mu e~ . H,    H = int (J N~)^T a_b
    F_e     = mu G[1:] + K(L) e + D edot,   G = int N~^T a_b

with mu = rho A L, K(L) = EI/L^3 K_b + EA/L K_a and the Rayleigh damping
D = a mu M~_ee + b K(L). P, G and H are linear in the coefficient vectors, which
keeps the tangent short. The kernels exploit the structure of the operators: the
elastic-elastic blocks are banded (full model) or a full band (reduced model),
row and column 0 dense, so every evaluation costs O(n).
"""

from __future__ import annotations

import math
from typing import ClassVar, NamedTuple

import numpy as np

from varbeam.discretisation.operators import AugmentedOperator, BandMatrix
from varbeam.discretisation.shape_functions import DOFS_PER_NODE
from varbeam.discretisation.shape_integrals import ShapeIntegrals
from varbeam.jit import kernel
from varbeam.model import Beam
from varbeam.parts import beam_fields
from varbeam.parts.base import TD_L, TD_LD, TD_LDD, ForceScratch
from varbeam.parts.membrane import (
    MembraneStrain,
    empty_membrane,
    membrane_energy,
    membrane_of,
    membrane_residual,
    membrane_tangent,
)
from varbeam.parts.part import PackContext, Part, SeriesSpec, register_kernels
from varbeam.parts.tip_point import tip_marker

__all__ = [
    "G_ROW",
    "PART",
    "BeamOperators",
    "beam_residual",
    "beam_tangent",
    "damping_power",
    "feed_power",
    "pack_beam",
]

# operator slots in BeamOperators.row0 / col0 / band
OP_MASS, OP_GYRO, OP_TRANSPORT, OP_TRANSPORT_ROT, OP_TRANSPORT2, OP_TRANSPORT2_ROT = range(6)
# The operators fall in two groups by how they couple axial and transverse motion:
# mass, transport, transport2 and the stiffnesses do not couple them ("direct"), the
# gyroscopic (J-coupled) ones couple only them ("crossed"). A reduced basis whose
# columns are purely axial or purely transverse thus has each elastic entry in one
# group only, and the kernels loop over each group's entries apart (pack_beam).
_DIRECT_SLOTS = (OP_MASS, OP_TRANSPORT, OP_TRANSPORT2)
_CROSSED_SLOTS = (OP_GYRO, OP_TRANSPORT_ROT, OP_TRANSPORT2_ROT)
SQUARE_ORDER = ("mass", "gyroscopic", "transport", "transport_rot", "transport2", "transport2_rot")
STRAIN_LINEAR, STRAIN_QUADRATIC = 0, 1
# slots in BeamOperators.vectors
VEC_MEAN, VEC_MEAN2 = range(2)
# rows of Workspace.beam_vec, each of length m = 1 + n_elastic
_ET, _ETD, _ETDD, _ALPHA, _GAMMA1, _GAMMA2, _DELTA, _DELTA1 = range(8)
_G, _H, _C2AL, _C2DE, _C2D1, _Y, _Z = range(8, 15)
#: Row of Workspace.beam_vec holding G = int N~^T a_b after a residual.
G_ROW = _G


class BeamOperators(NamedTuple):
    """The beam's constant data, as the kernels use it.

    Attributes
    ----------
    n_elastic, half_bandwidth : int
        ne and kb of the elastic block (band width 2 kb + 1; kb = ne - 1 when reduced).
    e0, ir, ith : int
        q indices of the first elastic coordinate, of R_x (R_y follows) and of theta.
    br, bth : int
        Border positions of R_x (R_y follows) and theta.
    row0, col0 : ndarray, shape (6, m)
        Row and column 0 of mass, gyroscopic, transport, transport_rot, transport2,
        transport2_rot (dimensionless).
    band : ndarray, shape (6, ne, 2 kb + 1)
        Their elastic-elastic blocks in band storage.
    stiffness : ndarray, shape (2, ne, 2 kb + 1)
        Bending and axial integrals.
    vectors : ndarray, shape (2, 2, m)
        mean and mean2.
    constants : ndarray, shape (7,)
        rho A (kg/m), E I (N m^2), E A (N), g_x, g_y (m/s^2), Rayleigh mass (1/s) and
        stiffness (s) coefficients.
    strain : int
        STRAIN_LINEAR (u_X) or STRAIN_QUADRATIC (u_X + w_X^2 / 2).
    membrane : MembraneStrain
        The element-mean quadratic strain's constant data (empty for the linear strain).
    split : bool
        Loop over the direct and the crossed operators' entries apart (see ``ranges``).
    ranges : ndarray of int, shape (ne, 4)
        Per elastic row, the band positions [lo, hi) holding the nonzero entries of
        the direct operators (mass, transport, transport2, stiffness), then those of
        the crossed ones (gyroscopic, transport_rot, transport2_rot). Without
        ``split`` both are the union of the two, and one loop does all operators.
    """

    n_elastic: int
    half_bandwidth: int
    e0: int
    ir: int
    ith: int
    br: int
    bth: int
    row0: np.ndarray
    col0: np.ndarray
    band: np.ndarray
    stiffness: np.ndarray
    vectors: np.ndarray
    constants: np.ndarray
    strain: int
    membrane: MembraneStrain
    split: bool
    ranges: np.ndarray


def _as_augmented(x, kb: int) -> AugmentedOperator:
    if isinstance(x, AugmentedOperator):
        return AugmentedOperator(x.row0, x.col0, x.block.with_half_bandwidth(kb))
    return AugmentedOperator.from_dense(np.asarray(x), kb)


def _as_band(x, kb: int) -> BandMatrix:
    if isinstance(x, BandMatrix):
        return x.with_half_bandwidth(kb)
    return BandMatrix.from_dense(np.asarray(x), kb)


def pack_beam(
    integrals: ShapeIntegrals,
    constants: np.ndarray,
    e0: int,
    ir: int,
    ith: int,
    br: int,
    bth: int,
    half_bandwidth: int,
    strain: str = "linear",
) -> BeamOperators:
    """The beam's operators in the kernels' layout (band width ``half_bandwidth``)."""
    kb = half_bandwidth
    squares = [_as_augmented(getattr(integrals, name), kb) for name in SQUARE_ORDER]
    ne = integrals.n_coordinates
    stiff = [_as_band(integrals.bending, kb).band, _as_band(integrals.axial, kb).band]
    bands = [x.block.band for x in squares]
    split, ranges = _loop_ranges(
        [bands[k] for k in _DIRECT_SLOTS] + stiff, [bands[k] for k in _CROSSED_SLOTS]
    )
    return BeamOperators(
        n_elastic=int(ne),
        half_bandwidth=int(kb),
        e0=int(e0),
        ir=int(ir),
        ith=int(ith),
        br=int(br),
        bth=int(bth),
        row0=np.ascontiguousarray(np.stack([x.row0 for x in squares])),
        col0=np.ascontiguousarray(np.stack([x.col0 for x in squares])),
        band=np.ascontiguousarray(
            np.stack([x.block.band for x in squares]).reshape(6, ne, 2 * kb + 1)
        ),
        stiffness=np.ascontiguousarray(np.stack(stiff).reshape(2, ne, 2 * kb + 1)),
        vectors=np.ascontiguousarray(
            np.stack([np.asarray(integrals.mean, float), np.asarray(integrals.mean2, float)])
        ),
        constants=np.asarray(constants, dtype=float),
        strain=STRAIN_QUADRATIC if strain == "quadratic" else STRAIN_LINEAR,
        membrane=membrane_of(integrals) if strain == "quadratic" else empty_membrane(),
        split=split,
        ranges=ranges,
    )


#: Split the loops when that visits at most this fraction of the entries of one loop.
_SPLIT_GAIN = 0.75


def _nonzero_range(bands: list) -> np.ndarray:
    """Per row, [lo, hi) of the band positions where any of ``bands`` is nonzero."""
    nonzero = np.any(np.stack(bands) != 0.0, axis=0)  # (ne, 2 kb + 1)
    out = np.zeros((nonzero.shape[0], 2), dtype=np.int64)
    some = np.any(nonzero, axis=1)
    width = nonzero.shape[1]
    out[some, 0] = np.argmax(nonzero[some], axis=1)
    out[some, 1] = width - np.argmax(nonzero[some, ::-1], axis=1)
    return out


def _loop_ranges(direct: list, crossed: list) -> tuple[bool, np.ndarray]:
    """(split, ranges) of :class:`BeamOperators` from the operators' band storage.

    Exact zeros only are skipped, so the sums are those of the dense loop. The split
    pays when the two groups' entries hardly overlap (a reduced basis of purely axial
    and purely transverse columns: half the products); in the nodal band of the full
    model they overlap and one fused loop over their union is cheaper.
    """
    d, c = _nonzero_range(direct), _nonzero_range(crossed)
    union = np.stack([np.minimum(d[:, 0], c[:, 0]), np.maximum(d[:, 1], c[:, 1])], axis=1)
    # a row with no entry in one group must not widen the union
    union[d[:, 1] == 0] = c[d[:, 1] == 0]
    union[c[:, 1] == 0] = d[c[:, 1] == 0]
    visited = np.sum(d[:, 1] - d[:, 0]) + np.sum(c[:, 1] - c[:, 0])
    split = bool(visited <= _SPLIT_GAIN * np.sum(union[:, 1] - union[:, 0]) * 2)
    if split:
        return True, np.ascontiguousarray(np.concatenate([d, c], axis=1))
    return False, np.ascontiguousarray(np.concatenate([union, union], axis=1))


@kernel(inline=True)
def _residual_entries(op, i, lo, hi, direct, crossed, gi, hi_, vec, kbc, kac):
    """Row i's band entries lo <= kk < hi of G, H, K e, K edot and M edot.

    ``direct`` and ``crossed`` select the operator groups (see ``_DIRECT_SLOTS``); they
    are literals at every call, so each call compiles to the loop of its group only.
    Returns (G_i, H_i, (K e)_i, (K edot)_i, (M edot)_i), G_i and H_i accumulated onto
    ``gi`` and ``hi_``.
    """
    band, stiff, kb = op.band, op.stiffness, op.half_bandwidth
    et, etd = vec[_ET], vec[_ETD]
    alpha, gamma1, gamma2 = vec[_ALPHA], vec[_GAMMA1], vec[_GAMMA2]
    delta, delta1 = vec[_DELTA], vec[_DELTA1]
    ke = 0.0
    ked = 0.0
    med = 0.0
    for kk in range(lo, hi):
        ja = 1 + i + kk - kb
        tg = 0.0
        th = 0.0
        if direct:
            bm = band[OP_MASS, i, kk]
            bt = band[OP_TRANSPORT, i, kk]
            tg = bm * alpha[ja] + bt * gamma1[ja] + band[OP_TRANSPORT2, i, kk] * gamma2[ja]
            th = bm * delta[ja] + bt * delta1[ja]
            # K(L) e for either strain: the quadratic strain's membrane force is this
            # linear part plus what membrane_residual adds
            kij = kbc * stiff[0, i, kk] + kac * stiff[1, i, kk]
            ke += kij * et[ja]
            ked += kij * etd[ja]
            med += bm * etd[ja]
        if crossed:
            bs = band[OP_GYRO, i, kk]
            btr = band[OP_TRANSPORT_ROT, i, kk]
            tg = tg + bs * delta[ja] + btr * delta1[ja]
            bt2r = band[OP_TRANSPORT2_ROT, i, kk]
            th = th - bs * alpha[ja] - btr * gamma1[ja] - bt2r * gamma2[ja]
        gi += tg
        hi_ += th
    return gi, hi_, ke, ked, med


@kernel(inline=True)
def _tangent_entries(op, i, lo, hi, direct, crossed, acc, accz, vec, e_i, wd, wc, jee):
    """Row i's band entries lo <= kk < hi of the tangent: into ``jee`` and the y row,
    and onto ``acc`` and ``accz`` (the theta column and z); groups as in
    :func:`_residual_entries`. ``wd`` and ``wc`` are the weights of the direct and the
    crossed operators.
    """
    band, stiff, kb = op.band, op.stiffness, op.half_bandwidth
    c2al, c2de, c2d1, y = vec[_C2AL], vec[_C2DE], vec[_C2D1], vec[_Y]
    wm, wg1, wg2, wk, kbc, kac, s_de, s_d1 = wd
    ws, wg1j, s_al, s_g1, s_g2 = wc
    for kk in range(lo, hi):
        ja = 1 + i + kk - kb
        tj = 0.0
        ty = 0.0
        if direct:
            bm = band[OP_MASS, i, kk]
            bt = band[OP_TRANSPORT, i, kk]
            tj = (
                wm * bm
                + wg1 * bt
                + wg2 * band[OP_TRANSPORT2, i, kk]
                + wk * (kbc * stiff[0, i, kk] + kac * stiff[1, i, kk])
            )
            acc += bm * c2al[ja]
            accz += bm * c2de[ja] + bt * c2d1[ja]
            ty = s_de * bm + s_d1 * bt
        if crossed:
            bs = band[OP_GYRO, i, kk]
            btr = band[OP_TRANSPORT_ROT, i, kk]
            tj = tj + ws * bs + wg1j * btr
            acc += bs * c2de[ja] + btr * c2d1[ja]
            accz -= bs * c2al[ja]
            ty = ty - s_al * bs - s_g1 * btr - s_g2 * band[OP_TRANSPORT2_ROT, i, kk]
        jee[i, kk] += tj
        y[ja] += ty * e_i
    return acc, accz


@kernel(inline=True)
def beam_residual(
    op: BeamOperators,
    t: float,
    td: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    ws: ForceScratch,
) -> None:
    """Add the beam's generalized forces F(q, v, a) at time t (s) to ``ws.res``.

    Also leaves in ``ws`` the coefficient vectors and scalars that
    :func:`beam_tangent` reuses.
    """
    ne = op.n_elastic
    m = ne + 1
    e0, ir, ith = op.e0, op.ir, op.ith
    k = op.constants
    L, Ld, Ldd = td[TD_L], td[TD_LD], td[TD_LDD]
    rho_a, ei, ea, gx, gy = k[0], k[1], k[2], k[3], k[4]
    dmass, dstiff = k[5], k[6]
    row0, col0 = op.row0, op.col0
    mean, mean2 = op.vectors[VEC_MEAN], op.vectors[VEC_MEAN2]
    vec = ws.beam_vec
    et, etd, etdd = vec[_ET], vec[_ETD], vec[_ETDD]
    alpha, gamma1, gamma2 = vec[_ALPHA], vec[_GAMMA1], vec[_GAMMA2]
    delta, delta1 = vec[_DELTA], vec[_DELTA1]
    G, H = vec[_G], vec[_H]
    res = ws.res

    th, thd, thdd = q[ith], v[ith], a[ith]
    c = math.cos(th)
    s = math.sin(th)
    mu = rho_a * L
    beta = Ld / L
    kappa = Ldd / L - 2.0 * beta * beta
    kbc = ei / (L * L * L)  # not L**3.0: a pow call per evaluation
    kac = ea / L
    linear = op.strain == STRAIN_LINEAR

    et[0], etd[0], etdd[0] = L, Ld, Ldd
    for i in range(ne):
        et[1 + i] = q[e0 + i]
        etd[1 + i] = v[e0 + i]
        etdd[1 + i] = a[e0 + i]
    # ab0 = A^T (Rddot - g): body-frame acceleration of the frame origin minus gravity
    ax = a[ir] - gx
    ay = a[ir + 1] - gy
    ab0x = c * ax + s * ay
    ab0y = -s * ax + c * ay
    thd2 = thd * thd
    twob = 2.0 * beta
    b2 = beta * beta
    twothd = 2.0 * thd
    twothdb = twothd * beta
    for j in range(m):
        alpha[j] = etdd[j] - thd2 * et[j]
        gamma1[j] = twob * etd[j] + kappa * et[j]
        gamma2[j] = b2 * et[j]
        delta[j] = twothd * etd[j] + thdd * et[j]
        delta1[j] = twothdb * et[j]

    # P = int a_b (2-vector)
    p0 = ab0x
    p1 = ab0y
    for j in range(m):
        ag = alpha[j] + gamma1[j]
        dd = delta[j] + delta1[j]
        p0 += mean[0, j] * ag + mean2[0, j] * gamma2[j] - mean[1, j] * dd
        p1 += mean[1, j] * ag + mean2[1, j] * gamma2[j] + mean[0, j] * dd

    # G = int N~^T a_b and H = int (J N~)^T a_b, fused over the six operators
    g0 = mean[0, 0] * ab0x + mean[1, 0] * ab0y
    h0 = mean[0, 0] * ab0y - mean[1, 0] * ab0x
    for j in range(m):
        g0 += (
            row0[OP_MASS, j] * alpha[j]
            + row0[OP_TRANSPORT, j] * gamma1[j]
            + row0[OP_TRANSPORT2, j] * gamma2[j]
            + row0[OP_GYRO, j] * delta[j]
            + row0[OP_TRANSPORT_ROT, j] * delta1[j]
        )
        h0 += (
            -row0[OP_GYRO, j] * alpha[j]
            - row0[OP_TRANSPORT_ROT, j] * gamma1[j]
            - row0[OP_TRANSPORT2_ROT, j] * gamma2[j]
            + row0[OP_MASS, j] * delta[j]
            + row0[OP_TRANSPORT, j] * delta1[j]
        )
    G[0] = g0
    H[0] = h0
    for i in range(ne):
        r = 1 + i
        gi = (
            mean[0, r] * ab0x
            + mean[1, r] * ab0y
            + col0[OP_MASS, r] * alpha[0]
            + col0[OP_TRANSPORT, r] * gamma1[0]
            + col0[OP_TRANSPORT2, r] * gamma2[0]
            + col0[OP_GYRO, r] * delta[0]
            + col0[OP_TRANSPORT_ROT, r] * delta1[0]
        )
        hi = (
            mean[0, r] * ab0y
            - mean[1, r] * ab0x
            - col0[OP_GYRO, r] * alpha[0]
            - col0[OP_TRANSPORT_ROT, r] * gamma1[0]
            - col0[OP_TRANSPORT2_ROT, r] * gamma2[0]
            + col0[OP_MASS, r] * delta[0]
            + col0[OP_TRANSPORT, r] * delta1[0]
        )
        rg = op.ranges[i]
        if op.split:
            gi, hi, ke, ked, med = _residual_entries(
                op, i, rg[0], rg[1], True, False, gi, hi, vec, kbc, kac
            )
            gi, hi, _, _, _ = _residual_entries(
                op, i, rg[2], rg[3], False, True, gi, hi, vec, kbc, kac
            )
        else:
            gi, hi, ke, ked, med = _residual_entries(
                op, i, rg[0], rg[1], True, True, gi, hi, vec, kbc, kac
            )
        G[r] = gi
        H[r] = hi
        # elastic + Rayleigh damping D = dmass (mu M_ee) + dstiff K
        res[e0 + i] += mu * gi + ke + (dmass * mu * med + dstiff * ked)
    if not linear:
        # row _Y is free scratch in the residual (the tangent writes it before use)
        membrane_residual(op.membrane, op.constants[2], L, et, res, e0, vec[_Y])

    res[ir] += mu * (c * p0 - s * p1)
    res[ir + 1] += mu * (s * p0 + c * p1)
    eh = 0.0
    for j in range(m):
        eh += et[j] * H[j]
    res[ith] += mu * eh
    sc = ws.beam_scal
    sc[0], sc[1], sc[2], sc[3] = p0, p1, ab0x, ab0y
    sc[4], sc[5] = c, s  # the tangent's cos and sin (two libm calls fewer)


@kernel(inline=True)
def beam_tangent(
    op: BeamOperators,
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
    """Add cq dF/dq + cv dF/dv + ca dF/da of the beam to the bordered Jacobian in ``ws``.

    Must follow :func:`beam_residual` with the same arguments (it reuses the
    coefficient vectors, G, H, P and cos, sin of theta left in ``ws``). cq, cv, ca weigh the three
    Jacobians (1, s^-1 and s^-2 relative to dF/dq).
    """
    ne = op.n_elastic
    m = ne + 1
    ith = op.ith
    k = op.constants
    L, Ld, Ldd = td[TD_L], td[TD_LD], td[TD_LDD]
    rho_a, ei, ea = k[0], k[1], k[2]
    dmass, dstiff = k[5], k[6]
    row0, col0 = op.row0, op.col0
    mean, mean2 = op.vectors[VEC_MEAN], op.vectors[VEC_MEAN2]
    vec = ws.beam_vec
    et, etd, H = vec[_ET], vec[_ETD], vec[_H]
    sc = ws.beam_scal
    p0, p1, ab0x, ab0y = sc[0], sc[1], sc[2], sc[3]
    thd, thdd = v[ith], a[ith]
    c, s = sc[4], sc[5]
    mu = rho_a * L
    beta = Ld / L
    kappa = Ldd / L - 2.0 * beta * beta
    kbc = ei / (L * L * L)  # not L**3.0: a pow call per evaluation
    kac = ea / L
    linear = op.strain == STRAIN_LINEAR
    thd2 = thd * thd
    twob = 2.0 * beta
    b2 = beta * beta
    twothd = 2.0 * thd
    twothdb = twothd * beta
    # each coefficient's derivative is  s_x * (elastic identity)  +  (column theta)
    jee, jeb, jbe, jbb = ws.jee, ws.jeb, ws.jbe, ws.jbb
    br, bth = op.br, op.bth
    s_al = -cq * thd2 + ca
    s_g1 = cq * kappa + cv * twob
    s_g2 = cq * b2
    s_de = cq * thdd + cv * twothd
    s_d1 = cq * twothdb
    c2al, c2de, c2d1 = vec[_C2AL], vec[_C2DE], vec[_C2D1]
    y, z = vec[_Y], vec[_Z]
    for j in range(m):
        c2al[j] = -cv * twothd * et[j]
        c2de[j] = cv * 2.0 * etd[j] + ca * et[j]
        c2d1[j] = cv * twob * et[j]
    c2ab0 = cq * ab0y  # d(ab0)/dtheta = -J ab0
    c2ab1 = -cq * ab0x

    # y = (d/de of et . H)_e = Y^T et with Y the elastic columns of sum s_x H-operators;
    # z = H-operators applied to the theta columns (for the theta-theta entry)
    for j in range(m):
        y[j] = (
            -s_al * row0[OP_GYRO, j]
            - s_g1 * row0[OP_TRANSPORT_ROT, j]
            - s_g2 * row0[OP_TRANSPORT2_ROT, j]
            + s_de * row0[OP_MASS, j]
            + s_d1 * row0[OP_TRANSPORT, j]
        ) * et[0]
    z0 = 0.0
    for j in range(m):
        z0 += (
            -row0[OP_GYRO, j] * c2al[j]
            + row0[OP_MASS, j] * c2de[j]
            + row0[OP_TRANSPORT, j] * c2d1[j]
        )
    z[0] = z0
    wm = mu * (s_al + cv * dmass)
    wg1 = mu * s_g1
    wg2 = mu * s_g2
    ws = mu * s_de
    wg1j = mu * s_d1
    # elastic and damping stiffness weight of K(L); the quadratic strain's membrane
    # stiffness is K(L) plus what membrane_tangent adds
    wk = cq + cv * dstiff
    mca = mu * ca
    for i in range(ne):
        r = 1 + i
        acc = (
            col0[OP_MASS, r] * c2al[0]
            + col0[OP_GYRO, r] * c2de[0]
            + col0[OP_TRANSPORT_ROT, r] * c2d1[0]
        )
        accz = (
            -col0[OP_GYRO, r] * c2al[0]
            + col0[OP_MASS, r] * c2de[0]
            + col0[OP_TRANSPORT, r] * c2d1[0]
        )
        e_i = et[r]
        rg = op.ranges[i]
        wd = (wm, wg1, wg2, wk, kbc, kac, s_de, s_d1)
        wc = (ws, wg1j, s_al, s_g1, s_g2)
        if op.split:
            acc, accz = _tangent_entries(
                op, i, rg[0], rg[1], True, False, acc, accz, vec, e_i, wd, wc, jee
            )
            acc, accz = _tangent_entries(
                op, i, rg[2], rg[3], False, True, acc, accz, vec, e_i, wd, wc, jee
            )
        else:
            acc, accz = _tangent_entries(
                op, i, rg[0], rg[1], True, True, acc, accz, vec, e_i, wd, wc, jee
            )
        z[r] = accz
        jeb[i, bth] += mu * (acc + mean[0, r] * c2ab0 + mean[1, r] * c2ab1)
        jeb[i, br] += mca * (c * mean[0, r] - s * mean[1, r])
        jeb[i, br + 1] += mca * (s * mean[0, r] + c * mean[1, r])

    # border rows, elastic columns
    sa = s_al + s_g1
    sd = s_de + s_d1
    cqmu = cq * mu
    for j in range(ne):
        ja = 1 + j
        d0 = sa * mean[0, ja] + s_g2 * mean2[0, ja] - sd * mean[1, ja]
        d1 = sa * mean[1, ja] + s_g2 * mean2[1, ja] + sd * mean[0, ja]
        jbe[br, j] += mu * (c * d0 - s * d1)
        jbe[br + 1, j] += mu * (s * d0 + c * d1)
        jbe[bth, j] += mu * y[ja] + cqmu * H[ja]

    # border rows, border columns
    x0 = c2ab0 - cq * p1  # + cq J P
    x1 = c2ab1 + cq * p0
    pm0 = 0.0
    pm1 = 0.0
    etz = 0.0
    for j in range(m):
        dd = c2de[j] + c2d1[j]
        x0 += mean[0, j] * c2al[j] - mean[1, j] * dd
        x1 += mean[1, j] * c2al[j] + mean[0, j] * dd
        pm0 += mean[0, j] * et[j]
        pm1 += mean[1, j] * et[j]
        etz += et[j] * z[j]
    u0 = -pm1  # u = J (mean et)
    u1 = pm0
    jbb[br, br] += mca * (c * c + s * s)
    jbb[br, br + 1] += mca * (s * c - c * s)
    jbb[br + 1, br] += mca * (c * s - s * c)
    jbb[br + 1, br + 1] += mca * (s * s + c * c)
    jbb[br, bth] += mu * (c * x0 - s * x1)
    jbb[br + 1, bth] += mu * (s * x0 + c * x1)
    jbb[bth, br] += mca * (c * u0 - s * u1)
    jbb[bth, br + 1] += mca * (s * u0 + c * u1)
    jbb[bth, bth] += mu * (u0 * c2ab0 + u1 * c2ab1 + etz)
    if not linear:
        # y is no longer needed: scratch for the membrane
        membrane_tangent(op.membrane, op.constants[2], L, et, cq, jee, op.half_bandwidth, y)


# --------------------------------------------------------------------------
# post-processing (NumPy)
# --------------------------------------------------------------------------
def _each(M, X: np.ndarray) -> np.ndarray:
    """M x for each row x of X (k, m): one matrix product for k samples."""
    return np.asarray(M @ X.T).T


def _dots(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """The dot product of each row of X with the same row of Y."""
    return np.einsum("ij,ij->i", X, Y)


def feed_power(
    integrals: ShapeIntegrals,
    constants: np.ndarray,
    vectors: np.ndarray,
    scalars: np.ndarray,
    R: tuple[np.ndarray, np.ndarray],
    strain: str = "linear",
) -> np.ndarray:
    """Power (W) entering the beam through the root with the fed material, at k samples.

    The total energy E = T + U + V_g of the material in [0, L(t)] changes through the
    root, the support, damping and the tip attachments. Taking the actual velocities
    as virtual velocities in the equations of motion and Reynolds' transport theorem
    for the material moving with dX/dt = Ldot gives, exactly for the discretisation,

        P_feed = int_0^L m (a - g) . A w_c dX + Ldot (m |v(0)|^2 / 2 - m g . r(0))
                 + e^T (dK/dt) e / 2

    where w_c = [Ldot, 0] + c N' e is the part of the material velocity that the
    virtual velocity qdot does not contain (material moving through the fixed-xi
    nodes), c = Ldot (1 - xi)/L. With the constant operators

        int a_b . W dxi = G[0] + e~^T Gamma / L,   W = N~ e_0 + (1 - xi) N~' e~ / L,
        Gamma = P0^T ab0 + G1^T alpha + D~ gamma1 - G1J^T delta + D~J delta1
                + (int (1-xi)^3 N~'^T N~'') gamma2

    and e~^T (int (1-xi)^3 N~'^T N~'') e~ = 3/2 e~^T D~ e~ - |N~'(0) e~|^2 / 2 (by parts).

    The kinematic coefficients (e~, its rates, alpha, gamma1, delta, delta1, ab0 and
    G[0]) are the ones :func:`beam_residual` computed at the same state: this function
    reads them from its scratch instead of deriving them again.

    Parameters
    ----------
    integrals : ShapeIntegrals
    constants : ndarray
        As in :class:`BeamOperators`.
    vectors, scalars : ndarray, shape (k, ...)
        ``beam_vec`` and ``beam_scal`` of the force scratch after :func:`beam_residual`,
        one per sample.
    R : (value, rate)
        Frame origin (m) and its velocity (m/s), shape (k, 2) each.

    Returns
    -------
    ndarray, shape (k,)
    """
    I = integrals.for_products
    rho_a, ei, ea, gx, gy = constants[:5]
    et, etd = vectors[:, _ET], vectors[:, _ETD]
    alpha, gamma1 = vectors[:, _ALPHA], vectors[:, _GAMMA1]
    delta, delta1 = vectors[:, _DELTA], vectors[:, _DELTA1]
    g0 = vectors[:, _G, 0]
    L, Ld = et[:, 0], etd[:, 0]
    beta = Ld / L
    ab0 = scalars[:, 2:4]
    c, s = scalars[:, 4], scalars[:, 5]
    g = np.array([gx, gy])
    root = _each(I.root_slope, et)
    gamma_vec = (
        _each(I.mean.T, ab0)
        + _each(I.transport.T, alpha)
        + _each(I.flux, gamma1)
        - _each(I.transport_rot.T, delta)
        + _each(I.flux_rot, delta1)
    )
    e_term = beta * beta * (1.5 * _dots(et, _each(I.flux, et)) - 0.5 * _dots(root, root))
    mu = rho_a * L
    integral = mu * Ld * (g0 + (_dots(et, gamma_vec) + e_term) / L)
    turned = np.stack([c * root[:, 0] - s * root[:, 1], s * root[:, 0] + c * root[:, 1]], axis=1)
    v0 = R[1] + beta[:, None] * turned
    inflow = Ld * (0.5 * rho_a * _dots(v0, v0) - rho_a * (R[0] @ g))
    elastic = et[:, 1:]
    if strain == "quadratic":
        # L' dU/dL at fixed e: bending as below, the membrane energy from its kernel
        membrane = membrane_of(integrals)
        strains = np.empty(membrane.axial_index.shape[0])
        d_axial = np.array(
            [
                membrane_energy(membrane, ea, float(length), row.copy(), strains)[1]
                for length, row in zip(L, et, strict=True)
            ]
        )
        d_bending = -1.5 * ei / L**4 * _dots(elastic, _each(I.bending, elastic))
        return integral + inflow + Ld * (d_bending + d_axial)
    dK_e = Ld[:, None] * (
        -3.0 * ei / L[:, None] ** 4 * _each(I.bending, elastic)
        - ea / L[:, None] ** 2 * _each(I.axial, elastic)
    )
    return integral + inflow + 0.5 * _dots(elastic, dK_e)


def damping_power(
    integrals: ShapeIntegrals, constants: np.ndarray, L: np.ndarray, ed: np.ndarray
) -> np.ndarray:
    """Power (W) dissipated by the Rayleigh damping, edot^T D edot, at k samples
    (``L`` (k,) in m, ``ed`` (k, n) the elastic rates)."""
    rho_a, ei, ea = constants[:3]
    dmass, dstiff = constants[5], constants[6]
    I = integrals.for_products
    L = np.asarray(L, dtype=float)[:, None]
    K_ed = ei / L**3 * _each(I.bending, ed) + ea / L * _each(I.axial, ed)
    M_ed = _each(I.mass, np.hstack([np.zeros((ed.shape[0], 1)), ed]))[:, 1:]
    return _dots(ed, dmass * rho_a * L * M_ed + dstiff * K_ed)


register_kernels(BeamOperators, beam_residual, beam_tangent)


class FloatingFrameBeamPart(Part):
    """The variable-domain beam on a floating frame (the paper's VFE-FFRF, full or CMS).

    It owns the frame's coordinates ``frame.R`` (m) and ``frame.theta`` (rad) and its
    elastic ones ``beam.e``; every other part acts through them. Its marker is the tip
    material point (:func:`~.tip_point.tip_marker`).
    """

    name = "beam"
    model_type = Beam
    SERIES: ClassVar[dict[str, SeriesSpec]] = {
        "theta": SeriesSpec("rad", "body frame angle from the inertial X axis"),
        "theta_rate": SeriesSpec("rad/s", "body frame angular velocity"),
        "tip_x": SeriesSpec("m", "inertial X of the beam tip"),
        "tip_y": SeriesSpec("m", "inertial Y of the beam tip"),
        "tip_u": SeriesSpec("m", "axial elastic displacement of the tip, body frame"),
        "tip_w": SeriesSpec("m", "transverse elastic displacement of the tip, body frame"),
        "root_moment": SeriesSpec(
            "N m", "bending moment EI w_XX at the root (from the elastic coordinates)"
        ),
        "root_axial_force": SeriesSpec(
            "N", "axial force EA u_X at the root (from the elastic coordinates)"
        ),
    }

    def coordinates(self, item: Beam, integrals: ShapeIntegrals) -> tuple[tuple[str, int], ...]:
        return (("frame.R", 2), ("frame.theta", 1), ("beam.e", integrals.n_coordinates))

    def pack(self, item: Beam, ctx: PackContext) -> BeamOperators:
        coords, position = ctx.coordinates, ctx.border_position
        ir, ith = coords.index("frame.R"), coords.index("frame.theta")
        constants = [
            item.mass_per_length,
            item.bending_stiffness,
            item.axial_stiffness,
            ctx.gravity[0],
            ctx.gravity[1],
            item.damping.mass_coefficient,
            item.damping.stiffness_coefficient,
        ]
        return pack_beam(
            ctx.integrals,
            np.array(constants),
            coords.index("beam.e"),
            ir,
            ith,
            int(position[ir]),
            int(position[ith]),
            ctx.half_bandwidth,
            item.strain,
        )

    def initial_state(self, item: Beam, coords, q: np.ndarray, v: np.ndarray) -> None:
        """The beam starts straight and at rest in its frame (e = edot = 0)."""

    def power(self, item: Beam, system, t, q, v, forces) -> dict[str, np.ndarray]:
        ops = forces.operators[self.name]
        ir = system.coordinates["frame.R"]
        ie = system.coordinates["beam.e"]
        feed = feed_power(
            system.integrals,
            ops.constants,
            forces.beam_vectors,
            forces.beam_scalars,
            (q[:, ir], v[:, ir]),
            item.strain,
        )
        damping = damping_power(system.integrals, ops.constants, forces.td[:, TD_L], v[:, ie])
        return {"feed": feed, "damping": damping}

    def energies(self, item: Beam, system, t, q, v) -> dict[str, np.ndarray]:
        return beam_fields.beam_energies(system, t, q, v)

    def compute_series(self, item: Beam, system, t, q, v, a, lam, names):
        ith = system.coordinates.index("frame.theta")
        values = {"theta": q[:, ith], "theta_rate": v[:, ith]}
        if {"tip_x", "tip_y", "tip_u", "tip_w"} & set(names):
            tip = tip_marker(system, t, q, v)
            values.update(tip_x=tip["x"], tip_y=tip["y"], tip_u=tip["u"], tip_w=tip["w"])
        if {"root_moment", "root_axial_force"} & set(names):
            roots = beam_fields.root_loads(system, t, q)
            values.update(root_moment=roots["moment"], root_axial_force=roots["axial_force"])
        return {name: values[name] for name in names if name in values}

    def fields(self, item: Beam, system, t, q, xi, elastic_scale: float = 1.0):
        """The neutral axis (inertial, m; (k, p, 2)), the bending moment (N m) and the
        transverse deflection (m) at stations ``xi``, with the elastic displacement of
        the drawn axis multiplied by ``elastic_scale``."""
        shape = beam_fields.neutral_axis(system, t, q, xi)
        if elastic_scale != 1.0:
            # r = R + A (L xi + u, w) is linear in the elastic part: scaling it is exact
            rigid_q = np.array(q, dtype=float, copy=True)
            rigid_q[:, system.coordinates["beam.e"]] = 0.0
            rigid = beam_fields.neutral_axis(system, t, rigid_q, xi)
            shape = rigid + elastic_scale * (shape - rigid)
        return {
            "position": shape,
            "moment": beam_fields.bending_moment(system, t, q, xi),
            "deflection": beam_fields.transverse_deflection(system, t, q, xi),
        }

    def axial_forces(self, item: Beam, system, t, q) -> tuple[np.ndarray, np.ndarray]:
        """The elements' centres X / L (n,) and their axial forces EA eps (N, (k, n))."""
        return beam_fields.axial_forces(system, t, q)

    def elastic_displacement(self, item: Beam, system, q) -> np.ndarray:
        """The largest nodal elastic translation max |u|, |w| (m) of each sample ``q``."""
        e = system.integrals.nodal(np.atleast_2d(q)[:, system.coordinates["beam.e"]])
        if not e.shape[1]:
            return np.zeros(e.shape[0])
        nodes = e.reshape(e.shape[0], -1, DOFS_PER_NODE)[:, :, :2]  # u, w; not the slope
        return np.max(np.abs(nodes), axis=(1, 2))

    def root(self, item: Beam, system, q) -> tuple[np.ndarray, np.ndarray]:
        """The root position (m, (k, 2)) and the frame angle (rad, (k,))."""
        q = np.atleast_2d(q)
        return q[:, system.coordinates["frame.R"]], q[:, system.coordinates.index("frame.theta")]


PART = FloatingFrameBeamPart()
