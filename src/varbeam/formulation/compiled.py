"""Compiled (Numba) hot path of the equations of motion: data packing and kernels.

This module computes exactly what :func:`varbeam.formulation.ffrf_body.beam_forces`
computes (same equations, same term grouping where it is free), but without
temporaries and with the structure of the matrices exploited:

* the shape integrals of the full model couple only neighbouring nodes, so their
  elastic-elastic blocks are banded (half bandwidth 5 for 3 dofs per node) while
  row and column 0 (the rigid column, which carries L) are dense. They are stored
  as ``row0`` / ``col0`` (dense, length m = 1 + n_elastic) plus a band array;
* a reduced (projected) model is small and dense: the same storage is used with a
  full band (half bandwidth n_elastic - 1), and its linear systems are solved
  densely with partial pivoting;
* the Jacobians are never formed separately: :func:`jacobian` returns the
  combination ``cq dF/dq + cv dF/dv + ca dF/da`` directly in bordered form

      [ Jee  Jeb ]    Jee: elastic x elastic (banded)
      [ Jbe  Jbb ]    border = [R_x, R_y, theta, (phi)]

  which is what the generalized-alpha iteration matrix needs (ca = 1,
  cv = gamma'/beta', cq = 1/beta'); unit weights recover one Jacobian at a time
  (:func:`compiled_forces`, for tests);
* the iteration matrix of the full model is solved by a bordered banded solver:
  banded LU of the elastic block without pivoting (its symmetric part is positive
  definite for the steps of interest, M + O(h) + O(h^2) K; a non-positive pivot is
  reported as a failure, like a singular matrix), then a dense Schur complement
  of the small border (coordinates R, theta, phi and the multipliers, <= 8).

Every cost per evaluation is O(n_elastic) for the full model.

Length and hub-angle profiles are encoded as (kind code, parameters); ConstantRate,
SmoothRamp, SpinUp and Tabulated (its cubic spline evaluated from the spline's
breakpoints and coefficients as SciPy does) are supported. Python callables
(UserFunction) cannot be compiled: :func:`pack` raises ``NotImplementedError``,
so the caller can fall back to the reference path.
"""

from __future__ import annotations

import hashlib
import math
import time
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np
from numba.core.cpu import CPUTargetOptions

from ..model import Beam, BeamModel, ConstantRate, HubSupport, SmoothRamp, SpinUp, Tabulated
from ..model.profiles import Profile
from .system import AssembledSystem, assemble

__all__ = [
    "KERNEL_OPTIONS",
    "SOURCE_FINGERPRINT",
    "CompiledModel",
    "Workspace",
    "compiled_forces",
    "jacobian",
    "pack",
    "residual",
    "solve_bordered",
    "warm_up",
    "workspace",
]

#: Hash of this file. Kernels compiled in other modules (the integrator) embed
#: these kernels, but Numba's on-disk cache only watches the file of the cached
#: function itself; callers compare this value with the one frozen into their
#: cached code to detect a stale cache (see ``integrate.compiled_alpha``).
SOURCE_FINGERPRINT: int = int.from_bytes(
    hashlib.sha256(Path(__file__).read_bytes()).digest()[:7], "little"
)

# operator slots in CompiledModel.row0 / col0 / band
OP_MASS, OP_GYRO, OP_TRANSPORT, OP_TRANSPORT_ROT, OP_TRANSPORT2, OP_TRANSPORT2_ROT = range(6)
# slots in CompiledModel.vectors
VEC_MEAN, VEC_MEAN2, VEC_TIP = range(3)
# profile kinds
PROFILE_NONE, PROFILE_CONSTANT, PROFILE_RAMP, PROFILE_SPINUP, PROFILE_TABLE = -1, 0, 1, 2, 3
# status of the linear solvers
SOLVE_OK, SOLVE_SINGULAR, SOLVE_NONFINITE = 0, 1, 2
# work vectors (rows of Workspace.vec), each of length m = 1 + n_elastic
_ET, _ETD, _ETDD, _ALPHA, _GAMMA1, _GAMMA2, _DELTA, _DELTA1 = range(8)
_G, _H, _C2AL, _C2DE, _C2D1, _Y, _Z = range(8, 15)
_N_VEC = 15
# scalars handed from residual() to jacobian() (Workspace.scal)
_S_P0, _S_P1, _S_AB0X, _S_AB0Y, _S_TF0, _S_TF1, _S_UT0, _S_UT1 = range(8)

#: Options of every kernel (also used by ``integrate.compiled_alpha``).
#: * numpy error model: a division by zero gives inf/nan as in the reference
#:   instead of raising inside the loop;
#: * no reference counting: Numba's runtime increments and decrements (two atomic
#:   operations) every array inside the NamedTuple arguments and every view at
#:   each call, which made up half the cost of a Newton iteration of a small model.
#:   The kernels allocate nothing and keep no array beyond a call, so they do not
#:   need it; ``_nrt`` is an internal (long-standing) Numba option, hence the check.
#: Array-to-array copies are written as loops: slice assignment pulls Numba's
#: string formatting (for its shape error message) into the cold compilation.
KERNEL_OPTIONS: dict[str, object] = {"cache": True, "error_model": "numpy"}
if hasattr(CPUTargetOptions, "_nrt"):
    KERNEL_OPTIONS["_nrt"] = False
_JIT = KERNEL_OPTIONS


class CompiledModel(NamedTuple):
    """Everything the kernels need about one assembled system, as plain arrays.

    Attributes
    ----------
    n_elastic : int
        Number of elastic coordinates ne (augmented size m = 1 + ne).
    half_bandwidth : int
        Half bandwidth kb of the elastic-elastic blocks (band width 2 kb + 1).
    banded : bool
        Solve the iteration matrix in bordered banded form (full model) or densely
        (reduced model).
    tip_body : bool
        A rigid tip body adds the angle phi as the last coordinate.
    hub : bool
        The support prescribes theta (third constraint row) by ``hub_*``.
    n_coordinates, n_multipliers : int
        Sizes of q and lambda.
    row0, col0 : ndarray, shape (6, m)
        Row 0 and column 0 of the augmented integrals mass, gyroscopic, transport,
        transport_rot, transport2, transport2_rot (dimensionless).
    band : ndarray, shape (6, ne, 2 kb + 1)
        Their elastic-elastic blocks; ``band[k, i, kb + j - i]`` is entry (1+i, 1+j).
    stiffness : ndarray, shape (2, ne, 2 kb + 1)
        Bending and axial integrals (elastic only), same storage.
    vectors : ndarray, shape (3, 2, m)
        mean, mean2 and tip (2 x m each).
    tip_index : ndarray of int
        Elastic indices at which the tip row ``tip[:, 1:]`` is nonzero.
    prescribed, free, border : ndarray of int
        Indices in q of the constrained coordinates, of the others, and of the
        border coordinates [R_x, R_y, theta, (phi)].
    constants : ndarray, shape (10,)
        rho A (kg/m), E I (N m^2), E A (N), g_x, g_y (m/s^2), Rayleigh mass (1/s)
        and stiffness (s) coefficients, tip mass (kg), tip inertia (kg m^2),
        tip offset (m).
    length_kind, length_par, length_x, length_c
        Encoded length profile L(t) (see :func:`encode_profile`).
    hub_kind, hub_par, hub_x, hub_c
        Encoded hub angle profile (kind -1 without a hub).
    """

    n_elastic: int
    half_bandwidth: int
    banded: bool
    tip_body: bool
    hub: bool
    n_coordinates: int
    n_multipliers: int
    row0: np.ndarray
    col0: np.ndarray
    band: np.ndarray
    stiffness: np.ndarray
    vectors: np.ndarray
    tip_index: np.ndarray
    prescribed: np.ndarray
    free: np.ndarray
    border: np.ndarray
    constants: np.ndarray
    length_kind: int
    length_par: np.ndarray
    length_x: np.ndarray
    length_c: np.ndarray
    hub_kind: int
    hub_par: np.ndarray
    hub_x: np.ndarray
    hub_c: np.ndarray


class Workspace(NamedTuple):
    """Preallocated scratch arrays of the kernels (one per model; see :func:`workspace`)."""

    vec: np.ndarray  # (_N_VEC, m) coefficient and product vectors
    scal: np.ndarray  # (8,) P, ab0, tip force, tip position (residual -> jacobian)
    res: np.ndarray  # (nq,) residual
    jee: np.ndarray  # (ne, w) combined Jacobian, elastic block (band)
    jeb: np.ndarray  # (ne, nb) elastic rows, border columns
    jbe: np.ndarray  # (nb, ne) border rows, elastic columns
    jbb: np.ndarray  # (nb, nb) border rows, border columns
    tipd: np.ndarray  # (2, ntip) tip force derivative at the tip's elastic columns
    tipb: np.ndarray  # (2, nb) tip force derivative at the border columns
    lu: np.ndarray  # (ne, w) banded LU factors
    z: np.ndarray  # (ne, nb + 1) B^-1 [Jeb, r_e]
    ecc: np.ndarray  # (nbt, nbt) border block with the constraint rows
    schur: np.ndarray  # (nbt, nbt) Schur complement, then its LU factors
    piv: np.ndarray  # (nq + nc,) pivots of the dense LU
    dense: np.ndarray  # (nq + nc, nq + nc) dense iteration matrix (reduced models)
    rhs: np.ndarray  # (nq + nc,) right-hand side, q order then multipliers
    xs: np.ndarray  # (nq + nc,) right-hand side / solution in bordered order
    sol: np.ndarray  # (nq + nc,) solution in q order then multipliers


# --------------------------------------------------------------------------
# packing (Python)
# --------------------------------------------------------------------------
def encode_profile(profile: Profile | None) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Encode a profile as (kind, parameters, spline breakpoints, spline coefficients).

    Parameters
    ----------
    profile : Profile or None
        ConstantRate, SmoothRamp, SpinUp or Tabulated (exact classes; a subclass
        could override ``evaluate``), or None for "no profile".

    Returns
    -------
    kind : int
    par : ndarray
        ConstantRate: [initial, rate]; SmoothRamp: [initial, target, duration,
        start]; SpinUp: [initial, final_rate, duration]; Tabulated: [t_first,
        t_last] (s).
    x, c : ndarray
        Tabulated only: the spline breakpoints (s) and its (4, k) coefficients.

    Raises
    ------
    NotImplementedError
        For a UserFunction or any other profile type.
    """
    none_x, none_c = np.zeros(0), np.zeros((4, 0))
    if profile is None:
        return PROFILE_NONE, np.zeros(0), none_x, none_c
    kind = type(profile)
    if kind is ConstantRate:
        par = [profile.initial, profile.rate]
        return PROFILE_CONSTANT, np.array(par, dtype=float), none_x, none_c
    if kind is SmoothRamp:
        par = [profile.initial, profile.target, profile.duration, profile.start]
        return PROFILE_RAMP, np.array(par, dtype=float), none_x, none_c
    if kind is SpinUp:
        par = [profile.initial, profile.final_rate, profile.duration]
        return PROFILE_SPINUP, np.array(par, dtype=float), none_x, none_c
    if kind is Tabulated:
        # the spline object that Tabulated.evaluate itself uses, so the
        # coefficients are identical; SciPy keeps it only as a private attribute
        spline = profile.spline
        x = getattr(spline, "x", None)
        c = getattr(spline, "c", None)
        usable = x is not None and c is not None and np.ndim(c) == 2
        if not usable or getattr(spline, "extrapolate", None) is not True:
            raise NotImplementedError(
                "this Tabulated profile does not carry a 1-D extrapolating cubic spline; "
                "use the reference (Python) path"
            )
        par = np.array([profile.t_first, profile.t_last], dtype=float)
        return (
            PROFILE_TABLE,
            par,
            np.ascontiguousarray(x, dtype=float),
            np.ascontiguousarray(c, dtype=float),
        )
    raise NotImplementedError(
        f"profiles of type {kind.__name__} cannot be compiled (only ConstantRate, "
        "SmoothRamp, SpinUp and Tabulated are supported; a UserFunction calls Python "
        "code at every evaluation); use the reference GeneralizedAlpha instead"
    )


def _dense(x) -> np.ndarray:
    """A dense float copy of an ndarray or a scipy.sparse array."""
    return np.asarray(x.toarray() if hasattr(x, "toarray") else x, dtype=float)


def _bandwidth(mat: np.ndarray) -> int:
    rows, cols = np.nonzero(mat)
    return int(np.max(np.abs(rows - cols))) if rows.size else 0


def _to_band(mat: np.ndarray, kb: int) -> np.ndarray:
    """Band storage out[i, kb + j - i] = mat[i, j] for |i - j| <= kb."""
    ne = mat.shape[0]
    out = np.zeros((ne, 2 * kb + 1))
    for d in range(-kb, kb + 1):
        diag = np.diagonal(mat, offset=d)
        if diag.size:
            start = max(0, -d)
            out[start : start + diag.size, kb + d] = diag
    return out


def pack(system: AssembledSystem) -> CompiledModel:
    """Pack an assembled system into the arrays of the compiled kernels.

    Parameters
    ----------
    system : AssembledSystem
        Full (nodal) or reduced (projected) system.

    Returns
    -------
    CompiledModel

    Raises
    ------
    NotImplementedError
        If a profile of the model cannot be compiled (UserFunction) or the
        system's layout is not one the kernels know.
    """
    I = system.integrals
    layout = system.layout
    p = system.parameters
    ne = I.n_coordinates
    if layout.n_elastic != ne or layout.tip_body != p.tip_body:
        raise NotImplementedError("inconsistent coordinate layout; use the reference path")
    hub = isinstance(system.model.support, HubSupport)
    expected = [0, 1, 2] if hub else [0, 1]
    if list(np.asarray(system.prescribed)) != expected:
        raise NotImplementedError(
            f"the compiled kernels expect the prescribed coordinates {expected}, "
            f"got {list(system.prescribed)}"
        )
    squares = [
        _dense(I.mass),
        _dense(I.gyroscopic),
        _dense(I.transport),
        _dense(I.transport_rot),
        _dense(I.transport2),
        _dense(I.transport2_rot),
    ]
    stiff = [_dense(I.bending), _dense(I.axial)]
    vectors = np.ascontiguousarray(
        np.stack([np.asarray(I.mean, float), np.asarray(I.mean2, float), np.asarray(I.tip, float)])
    )
    tip_index = np.nonzero(np.any(vectors[VEC_TIP][:, 1:] != 0.0, axis=0))[0].astype(np.int64)
    banded = not I.is_reduced
    if banded:
        kb = max([_bandwidth(x[1:, 1:]) for x in squares] + [_bandwidth(x) for x in stiff])
        if tip_index.size:
            kb = max(kb, int(tip_index.max() - tip_index.min()))
    else:
        kb = max(ne - 1, 0)
    band = np.stack([_to_band(x[1:, 1:], kb) for x in squares]) if ne else np.zeros((6, 0, 1))
    stiffness = np.stack([_to_band(x, kb) for x in stiff]) if ne else np.zeros((2, 0, 1))

    nq = layout.size
    border = [0, 1, 2] + ([layout.phi] if layout.tip_body else [])
    constants = np.array(
        [
            p.mass_per_length,
            p.bending_stiffness,
            p.axial_stiffness,
            float(p.gravity[0]),
            float(p.gravity[1]),
            p.damping_mass,
            p.damping_stiffness,
            p.tip_mass,
            p.tip_inertia,
            p.tip_offset,
        ],
        dtype=float,
    )
    lk, lp, lx, lc = encode_profile(system.model.length)
    hk, hp, hx, hc = encode_profile(system.model.support.angle if hub else None)
    return CompiledModel(
        n_elastic=int(ne),
        half_bandwidth=int(kb),
        banded=bool(banded),
        tip_body=bool(layout.tip_body),
        hub=bool(hub),
        n_coordinates=int(nq),
        n_multipliers=int(system.n_multipliers),
        row0=np.ascontiguousarray(np.stack([x[0, :] for x in squares])),
        col0=np.ascontiguousarray(np.stack([x[:, 0] for x in squares])),
        band=np.ascontiguousarray(band),
        stiffness=np.ascontiguousarray(stiffness),
        vectors=vectors,
        tip_index=tip_index,
        prescribed=np.ascontiguousarray(system.prescribed, dtype=np.int64),
        free=np.ascontiguousarray(system.free, dtype=np.int64),
        border=np.array(border, dtype=np.int64),
        constants=constants,
        length_kind=int(lk),
        length_par=lp,
        length_x=lx,
        length_c=lc,
        hub_kind=int(hk),
        hub_par=hp,
        hub_x=hx,
        hub_c=hc,
    )


def workspace(cm: CompiledModel) -> Workspace:
    """Allocate the scratch arrays of the kernels for ``cm``."""
    ne = cm.n_elastic
    m = ne + 1
    w = 2 * cm.half_bandwidth + 1
    nb = cm.border.size
    nq, nc = cm.n_coordinates, cm.n_multipliers
    nbt = nb + nc
    nd = 0 if cm.banded else nq + nc
    return Workspace(
        vec=np.zeros((_N_VEC, m)),
        scal=np.zeros(8),
        res=np.zeros(nq),
        jee=np.zeros((ne, w)),
        jeb=np.zeros((ne, nb)),
        jbe=np.zeros((nb, ne)),
        jbb=np.zeros((nb, nb)),
        tipd=np.zeros((2, max(cm.tip_index.size, 1))),
        tipb=np.zeros((2, nb)),
        lu=np.zeros((ne, w)),
        z=np.zeros((ne, nb + 1)),
        ecc=np.zeros((nbt, nbt)),
        schur=np.zeros((nbt, nbt)),
        piv=np.zeros(nq + nc, dtype=np.int64),
        dense=np.zeros((nd, nd)),
        rhs=np.zeros(nq + nc),
        xs=np.zeros(nq + nc),
        sol=np.zeros(nq + nc),
    )


# --------------------------------------------------------------------------
# profiles (compiled)
# --------------------------------------------------------------------------
@numba.njit(**_JIT)
def _spline_eval(x: np.ndarray, c: np.ndarray, t: float) -> tuple[float, float, float]:
    """Value and first two derivatives of a SciPy PPoly (breakpoints x, coefficients c).

    Extrapolates beyond the ends; same interval search (closed on the right at the
    last breakpoint) and the same summation order as SciPy's ``evaluate_poly1``,
    so the values agree bit for bit.
    """
    nx = x.size
    if t != t:
        return math.nan, math.nan, math.nan
    if t < x[0]:
        i = 0
    elif t >= x[nx - 1]:
        i = nx - 2
    else:
        lo, hi = 0, nx - 2
        while lo < hi:  # x[lo] <= t < x[hi + 1]
            mid = (lo + hi + 1) // 2
            if t < x[mid]:
                hi = mid - 1
            else:
                lo = mid
        i = lo
    s = t - x[i]
    k = c.shape[0]
    out0 = out1 = out2 = 0.0
    for dx in range(3):
        res = 0.0
        z = 1.0
        for kp in range(k):
            if kp < dx:
                continue
            prefactor = 1.0
            for f in range(kp, kp - dx, -1):
                prefactor *= f
            res = res + c[k - kp - 1, i] * z * prefactor
            if kp < k - 1 and kp >= dx:
                z *= s
        if dx == 0:
            out0 = res
        elif dx == 1:
            out1 = res
        else:
            out2 = res
    return out0, out1, out2


@numba.njit(**_JIT)
def profile_eval(
    kind: int, par: np.ndarray, x: np.ndarray, c: np.ndarray, t: float
) -> tuple[float, float, float, bool]:
    """(f, df/dt, d2f/dt2, defined) of an encoded profile at time t (s).

    ``defined`` is False only for a Tabulated profile outside its table (where the
    Python profile raises ValueError).
    """
    if kind == PROFILE_CONSTANT:
        return par[0] + par[1] * t, par[1], 0.0, True
    if kind == PROFILE_RAMP:
        initial, target, duration, start = par[0], par[1], par[2], par[3]
        tau = (t - start) / duration
        if tau <= 0.0:
            s, ds, dds = 0.0, 0.0, 0.0
        elif tau >= 1.0:
            s, ds, dds = 1.0, 0.0, 0.0
        else:
            t2 = tau * tau
            s = t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2)
            ds = 30.0 * t2 * (1.0 - tau) ** 2.0
            dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
        delta = target - initial
        return initial + delta * s, delta * ds / duration, delta * dds / duration**2.0, True
    if kind == PROFILE_SPINUP:
        initial, w, big_t = par[0], par[1], par[2]
        if t >= big_t:
            return initial + w * (t - 0.5 * big_t), w, 0.0, True
        if t <= 0.0:
            return initial, 0.0, 0.0, True
        k = 2.0 * math.pi / big_t
        theta = initial + (w / big_t) * (0.5 * t * t + (math.cos(k * t) - 1.0) / k**2.0)
        rate = (w / big_t) * (t - math.sin(k * t) / k)
        acc = (w / big_t) * (1.0 - math.cos(k * t))
        return theta, rate, acc, True
    if kind == PROFILE_TABLE:
        t_first, t_last = par[0], par[1]
        eps = 1e-12 * max(1.0, abs(t_last))
        if t < t_first - eps or t > t_last + eps:
            return math.nan, math.nan, math.nan, False
        f, df, ddf = _spline_eval(x, c, t)
        return f, df, ddf, True
    return 0.0, 0.0, 0.0, True


# --------------------------------------------------------------------------
# residual and combined Jacobian (compiled)
# --------------------------------------------------------------------------
@numba.njit(**_JIT)
def residual(
    cm: CompiledModel,
    L: float,
    Ld: float,
    Ldd: float,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    w: Workspace,
) -> None:
    """Residual F(q, v, a) (without constraint forces) into ``w.res``.

    Parameters
    ----------
    cm : CompiledModel
    L, Ld, Ldd : float
        Length (m), its rate (m/s) and acceleration (m/s^2).
    q, v, a : ndarray, shape (nq,)
        Coordinates, velocities and accelerations (m, rad and rates).
    w : Workspace
        Also receives the intermediate vectors and scalars that :func:`jacobian`
        reuses.
    """
    ne = cm.n_elastic
    m = ne + 1
    kb = cm.half_bandwidth
    nw = 2 * kb + 1
    k = cm.constants
    rho_a, ei, ea, gx, gy = k[0], k[1], k[2], k[3], k[4]
    dmass, dstiff, mt, it, ell = k[5], k[6], k[7], k[8], k[9]
    row0, col0, band, stiff = cm.row0, cm.col0, cm.band, cm.stiffness
    mean, mean2, tip = cm.vectors[VEC_MEAN], cm.vectors[VEC_MEAN2], cm.vectors[VEC_TIP]
    tix = cm.tip_index
    vec = w.vec
    et, etd, etdd = vec[_ET], vec[_ETD], vec[_ETDD]
    alpha, gamma1, gamma2 = vec[_ALPHA], vec[_GAMMA1], vec[_GAMMA2]
    delta, delta1 = vec[_DELTA], vec[_DELTA1]
    G, H = vec[_G], vec[_H]
    res = w.res

    th, thd, thdd = q[2], v[2], a[2]
    c = math.cos(th)
    s = math.sin(th)
    mu = rho_a * L
    beta = Ld / L
    kappa = Ldd / L - 2.0 * beta * beta
    kbc = ei / L**3.0
    kac = ea / L

    et[0], etd[0], etdd[0] = L, Ld, Ldd
    for i in range(ne):
        et[1 + i] = q[3 + i]
        etd[1 + i] = v[3 + i]
        etdd[1 + i] = a[3 + i]
    # ab0 = A^T (Rddot - g): body-frame acceleration of the frame origin minus gravity
    ax = a[0] - gx
    ay = a[1] - gy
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
        ke = 0.0
        ked = 0.0
        med = 0.0
        for kk in range(max(0, kb - i), min(nw, kb + ne - i)):
            j = i + kk - kb
            ja = 1 + j
            bm = band[OP_MASS, i, kk]
            bs = band[OP_GYRO, i, kk]
            bt = band[OP_TRANSPORT, i, kk]
            btr = band[OP_TRANSPORT_ROT, i, kk]
            gi += (
                bm * alpha[ja]
                + bt * gamma1[ja]
                + band[OP_TRANSPORT2, i, kk] * gamma2[ja]
                + bs * delta[ja]
                + btr * delta1[ja]
            )
            hi += (
                -bs * alpha[ja]
                - btr * gamma1[ja]
                - band[OP_TRANSPORT2_ROT, i, kk] * gamma2[ja]
                + bm * delta[ja]
                + bt * delta1[ja]
            )
            kij = kbc * stiff[0, i, kk] + kac * stiff[1, i, kk]
            ke += kij * et[ja]
            ked += kij * etd[ja]
            med += bm * etd[ja]
        G[r] = gi
        H[r] = hi
        # elastic + Rayleigh damping D = dmass (mu M_ee) + dstiff K
        res[3 + i] = mu * gi + ke + (dmass * mu * med + dstiff * ked)

    res[0] = mu * (c * p0 - s * p1)
    res[1] = mu * (s * p0 + c * p1)
    eh = 0.0
    for j in range(m):
        eh += et[j] * H[j]
    res[2] = mu * eh

    # tip payload: point mass or rigid body on a pin at the tip material point
    ta0 = tip[0, 0] * alpha[0]
    ta1 = tip[1, 0] * alpha[0]
    td0 = tip[0, 0] * delta[0]
    td1 = tip[1, 0] * delta[0]
    ut0 = tip[0, 0] * et[0]
    ut1 = tip[1, 0] * et[0]
    for jj in range(tix.size):
        ja = 1 + tix[jj]
        ta0 += tip[0, ja] * alpha[ja]
        ta1 += tip[1, ja] * alpha[ja]
        td0 += tip[0, ja] * delta[ja]
        td1 += tip[1, ja] * delta[ja]
        ut0 += tip[0, ja] * et[ja]
        ut1 += tip[1, ja] * et[ja]
    tf0 = mt * (ab0x + ta0 - td1)
    tf1 = mt * (ab0y + ta1 + td0)
    iphi = 3 + ne
    if cm.tip_body:
        psi = q[iphi] - th
        ep0 = math.cos(psi)
        ep1 = math.sin(psi)
        jp0 = -ep1
        jp1 = ep0
        phid = v[iphi]
        phidd = a[iphi]
        mel = mt * ell
        tf0 += mel * (phidd * jp0 - phid * phid * ep0)
        tf1 += mel * (phidd * jp1 - phid * phid * ep1)
        res[iphi] = ell * (jp0 * tf0 + jp1 * tf1) + it * phidd
    if mt > 0.0:
        res[0] += c * tf0 - s * tf1
        res[1] += s * tf0 + c * tf1
        res[2] += -ut1 * tf0 + ut0 * tf1
        for jj in range(tix.size):
            ja = 1 + tix[jj]
            res[ja + 2] += tip[0, ja] * tf0 + tip[1, ja] * tf1

    sc = w.scal
    sc[_S_P0], sc[_S_P1], sc[_S_AB0X], sc[_S_AB0Y] = p0, p1, ab0x, ab0y
    sc[_S_TF0], sc[_S_TF1], sc[_S_UT0], sc[_S_UT1] = tf0, tf1, ut0, ut1


@numba.njit(**_JIT)
def jacobian(
    cm: CompiledModel,
    L: float,
    Ld: float,
    Ldd: float,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    cq: float,
    cv: float,
    ca: float,
    w: Workspace,
) -> None:
    """Combined Jacobian cq dF/dq + cv dF/dv + ca dF/da into ``w.jee, w.jeb, w.jbe, w.jbb``.

    Must follow :func:`residual` with the same arguments (it reuses the
    coefficient vectors, G, H, P and the tip force left in ``w``).

    Parameters
    ----------
    cm : CompiledModel
    L, Ld, Ldd : float
        Length (m), its rate (m/s) and acceleration (m/s^2).
    q, v, a : ndarray, shape (nq,)
        Coordinates, velocities and accelerations.
    cq, cv, ca : float
        Weights of the three Jacobians (1, s^-1 and s^-2 relative to dF/dq).
    w : Workspace
    """
    ne = cm.n_elastic
    m = ne + 1
    kb = cm.half_bandwidth
    nw = 2 * kb + 1
    k = cm.constants
    rho_a, ei, ea = k[0], k[1], k[2]
    dmass, dstiff, mt, it, ell = k[5], k[6], k[7], k[8], k[9]
    row0, col0, band, stiff = cm.row0, cm.col0, cm.band, cm.stiffness
    mean, mean2, tip = cm.vectors[VEC_MEAN], cm.vectors[VEC_MEAN2], cm.vectors[VEC_TIP]
    tix = cm.tip_index
    vec = w.vec
    et, etd, H = vec[_ET], vec[_ETD], vec[_H]
    sc = w.scal
    p0, p1, ab0x, ab0y = sc[_S_P0], sc[_S_P1], sc[_S_AB0X], sc[_S_AB0Y]
    tf0, tf1, ut0, ut1 = sc[_S_TF0], sc[_S_TF1], sc[_S_UT0], sc[_S_UT1]
    th, thd, thdd = q[2], v[2], a[2]
    c = math.cos(th)
    s = math.sin(th)
    mu = rho_a * L
    beta = Ld / L
    kappa = Ldd / L - 2.0 * beta * beta
    kbc = ei / L**3.0
    kac = ea / L
    thd2 = thd * thd
    twob = 2.0 * beta
    b2 = beta * beta
    twothd = 2.0 * thd
    twothdb = twothd * beta
    ep0 = ep1 = jp0 = jp1 = phid = phidd = 0.0
    if cm.tip_body:
        iphi = 3 + ne
        psi = q[iphi] - th
        ep0 = math.cos(psi)
        ep1 = math.sin(psi)
        jp0 = -ep1
        jp1 = ep0
        phid = v[iphi]
        phidd = a[iphi]

    # each coefficient's derivative is  s_x * (elastic identity)  +  (column theta)
    jee, jeb, jbe, jbb = w.jee, w.jeb, w.jbe, w.jbb
    jee[:] = 0.0
    jeb[:] = 0.0
    jbe[:] = 0.0
    jbb[:] = 0.0
    nb = jbb.shape[0]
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
        for kk in range(max(0, kb - i), min(nw, kb + ne - i)):
            ja = 1 + i + kk - kb
            bm = band[OP_MASS, i, kk]
            bs = band[OP_GYRO, i, kk]
            bt = band[OP_TRANSPORT, i, kk]
            btr = band[OP_TRANSPORT_ROT, i, kk]
            bt2 = band[OP_TRANSPORT2, i, kk]
            bt2r = band[OP_TRANSPORT2_ROT, i, kk]
            jee[i, kk] = (
                wm * bm
                + wg1 * bt
                + wg2 * bt2
                + ws * bs
                + wg1j * btr
                + wk * (kbc * stiff[0, i, kk] + kac * stiff[1, i, kk])
            )
            acc += bm * c2al[ja] + bs * c2de[ja] + btr * c2d1[ja]
            accz += -bs * c2al[ja] + bm * c2de[ja] + bt * c2d1[ja]
            y[ja] += (-s_al * bs - s_g1 * btr - s_g2 * bt2r + s_de * bm + s_d1 * bt) * e_i
        z[r] = accz
        jeb[i, 2] = mu * (acc + mean[0, r] * c2ab0 + mean[1, r] * c2ab1)
        jeb[i, 0] = mca * (c * mean[0, r] - s * mean[1, r])
        jeb[i, 1] = mca * (s * mean[0, r] + c * mean[1, r])

    # border rows, elastic columns
    sa = s_al + s_g1
    sd = s_de + s_d1
    cqmu = cq * mu
    for j in range(ne):
        ja = 1 + j
        d0 = sa * mean[0, ja] + s_g2 * mean2[0, ja] - sd * mean[1, ja]
        d1 = sa * mean[1, ja] + s_g2 * mean2[1, ja] + sd * mean[0, ja]
        jbe[0, j] = mu * (c * d0 - s * d1)
        jbe[1, j] = mu * (s * d0 + c * d1)
        jbe[2, j] = mu * y[ja] + cqmu * H[ja]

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
    jbb[0, 0] = mca * (c * c + s * s)
    jbb[0, 1] = mca * (s * c - c * s)
    jbb[1, 0] = mca * (c * s - s * c)
    jbb[1, 1] = mca * (s * s + c * c)
    jbb[0, 2] = mu * (c * x0 - s * x1)
    jbb[1, 2] = mu * (s * x0 + c * x1)
    jbb[2, 0] = mca * (c * u0 - s * u1)
    jbb[2, 1] = mca * (s * u0 + c * u1)
    jbb[2, 2] = mu * (u0 * c2ab0 + u1 * c2ab1 + etz)

    if mt > 0.0:
        tipd, tipb = w.tipd, w.tipb
        for jj in range(tix.size):
            ja = 1 + tix[jj]
            t0 = tip[0, ja]
            t1 = tip[1, ja]
            tipd[0, jj] = mt * (s_al * t0 - s_de * t1)
            tipd[1, jj] = mt * (s_al * t1 + s_de * t0)
        tipb[:] = 0.0
        mca_t = mt * ca
        tipb[0, 0] = mca_t * c  # d(tip force)/dRddot = m_t A^T
        tipb[1, 0] = -mca_t * s
        tipb[0, 1] = mca_t * s
        tipb[1, 1] = mca_t * c
        tal0 = tip[0, 0] * c2al[0]
        tal1 = tip[1, 0] * c2al[0]
        tde0 = tip[0, 0] * c2de[0]
        tde1 = tip[1, 0] * c2de[0]
        for jj in range(tix.size):
            ja = 1 + tix[jj]
            tal0 += tip[0, ja] * c2al[ja]
            tal1 += tip[1, ja] * c2al[ja]
            tde0 += tip[0, ja] * c2de[ja]
            tde1 += tip[1, ja] * c2de[ja]
        tipb[0, 2] = mt * (c2ab0 + tal0 - tde1)
        tipb[1, 2] = mt * (c2ab1 + tal1 + tde0)
        if cm.tip_body:
            mel = mt * ell
            dpsi0 = -mel * (phidd * ep0 + phid * phid * jp0)
            dpsi1 = -mel * (phidd * ep1 + phid * phid * jp1)
            tipb[0, 3] = cq * dpsi0 + cv * (-2.0 * mel * phid * ep0) + ca * (mel * jp0)
            tipb[1, 3] = cq * dpsi1 + cv * (-2.0 * mel * phid * ep1) + ca * (mel * jp1)
            tipb[0, 2] -= cq * dpsi0
            tipb[1, 2] -= cq * dpsi1
        # R rows: A dF (+ cq A J tip_force in the theta column)
        for jj in range(tix.size):
            j = tix[jj]
            jbe[0, j] += c * tipd[0, jj] - s * tipd[1, jj]
            jbe[1, j] += s * tipd[0, jj] + c * tipd[1, jj]
            jbe[2, j] += (
                -ut1 * tipd[0, jj]
                + ut0 * tipd[1, jj]
                + cq * (-tip[1, 1 + j] * tf0 + tip[0, 1 + j] * tf1)
            )
        for col in range(nb):
            jbb[0, col] += c * tipb[0, col] - s * tipb[1, col]
            jbb[1, col] += s * tipb[0, col] + c * tipb[1, col]
            jbb[2, col] += -ut1 * tipb[0, col] + ut0 * tipb[1, col]
        jbb[0, 2] += cq * (-c * tf1 - s * tf0)
        jbb[1, 2] += cq * (-s * tf1 + c * tf0)
        # elastic rows: T_e^T dF (the tip nodes only, inside the band)
        for ii in range(tix.size):
            i = tix[ii]
            ti0 = tip[0, 1 + i]
            ti1 = tip[1, 1 + i]
            for jj in range(tix.size):
                jee[i, tix[jj] - i + kb] += ti0 * tipd[0, jj] + ti1 * tipd[1, jj]
            for col in range(nb):
                jeb[i, col] += ti0 * tipb[0, col] + ti1 * tipb[1, col]
        if cm.tip_body:
            for jj in range(tix.size):
                jbe[3, tix[jj]] = ell * (jp0 * tipd[0, jj] + jp1 * tipd[1, jj])
            for col in range(nb):
                jbb[3, col] = ell * (jp0 * tipb[0, col] + jp1 * tipb[1, col])
            dphi = -ell * (ep0 * tf0 + ep1 * tf1)
            jbb[3, 3] += cq * dphi
            jbb[3, 2] -= cq * dphi
            jbb[3, 3] += ca * it


# --------------------------------------------------------------------------
# linear algebra (compiled)
# --------------------------------------------------------------------------
@numba.njit(**_JIT)
def band_lu(lu: np.ndarray, kb: int) -> int:
    """In-place LU factorisation without pivoting of a band matrix.

    ``lu[i, kb + j - i]`` holds entry (i, j); on return the unit lower factor is
    below the diagonal and the upper factor on and above it.

    Returns
    -------
    int
        0, 1 if a pivot is not positive (the matrix is not of the kind this
        factorisation is meant for: treated like a singular matrix), 2 if a pivot
        is not finite.
    """
    n = lu.shape[0]
    for j in range(n):
        piv = lu[j, kb]
        if not math.isfinite(piv):
            return SOLVE_NONFINITE
        if not piv > 0.0:
            return SOLVE_SINGULAR
        iend = min(n, j + kb + 1)
        for i in range(j + 1, iend):
            li = lu[i, j - i + kb] / piv
            lu[i, j - i + kb] = li
            if li != 0.0:
                for col in range(j + 1, iend):
                    lu[i, col - i + kb] -= li * lu[j, col - j + kb]
    return SOLVE_OK


@numba.njit(**_JIT)
def band_lu_solve(lu: np.ndarray, kb: int, b: np.ndarray) -> None:
    """Solve with the factors of :func:`band_lu`, in place, for the columns of b (n, k)."""
    n = lu.shape[0]
    nc = b.shape[1]
    for i in range(n):
        for j in range(max(0, i - kb), i):
            lij = lu[i, j - i + kb]
            if lij != 0.0:
                for col in range(nc):
                    b[i, col] -= lij * b[j, col]
    for i in range(n - 1, -1, -1):
        for j in range(i + 1, min(n, i + kb + 1)):
            uij = lu[i, j - i + kb]
            if uij != 0.0:
                for col in range(nc):
                    b[i, col] -= uij * b[j, col]
        d = lu[i, kb]
        for col in range(nc):
            b[i, col] /= d


@numba.njit(**_JIT)
def dense_lu(a: np.ndarray, piv: np.ndarray) -> int:
    """In-place LU with partial pivoting (as LAPACK getrf); 1 if a pivot is exactly zero."""
    n = a.shape[0]
    for k in range(n):
        p = k
        best = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > best:
                best = abs(a[i, k])
                p = i
        piv[k] = p
        if a[p, k] == 0.0:
            return SOLVE_SINGULAR
        if p != k:
            for j in range(n):
                tmp = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = tmp
        d = a[k, k]
        for i in range(k + 1, n):
            li = a[i, k] / d
            a[i, k] = li
            if li != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= li * a[k, j]
    return SOLVE_OK


@numba.njit(**_JIT)
def dense_lu_solve(a: np.ndarray, piv: np.ndarray, b: np.ndarray) -> None:
    """Solve in place with the factors of :func:`dense_lu` (b of shape (n,))."""
    n = a.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for i in range(n):
        acc = b[i]
        for j in range(i):
            acc -= a[i, j] * b[j]
        b[i] = acc
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, n):
            acc -= a[i, j] * b[j]
        b[i] = acc / a[i, i]


@numba.njit(**_JIT)
def bordered_solve(
    lu: np.ndarray,
    kb: int,
    eb: np.ndarray,
    ec: np.ndarray,
    ecc: np.ndarray,
    rhs: np.ndarray,
    x: np.ndarray,
    z: np.ndarray,
    schur: np.ndarray,
    piv: np.ndarray,
) -> int:
    """Solve [[B, Eb, 0], [Ec, Ecc]] x = rhs with B banded (no pivoting), border dense.

    Parameters
    ----------
    lu : ndarray, shape (ne, 2 kb + 1)
        B in band storage; overwritten by its LU factors.
    kb : int
        Half bandwidth of B.
    eb : ndarray, shape (ne, nb1)
        Coupling of the elastic rows to the first nb1 border unknowns (the
        others, e.g. multipliers, do not act on the elastic rows).
    ec : ndarray, shape (nb2, ne)
        Coupling of the first nb2 border rows to the elastic unknowns.
    ecc : ndarray, shape (nbt, nbt)
        Border block.
    rhs : ndarray, shape (ne + nbt,)
    x : ndarray, shape (ne + nbt,)
        Solution (output).
    z : ndarray, shape (ne, nb1 + 1)
        Scratch: B^-1 [Eb, r_e].
    schur : ndarray, shape (nbt, nbt)
        Scratch: Schur complement Ecc - Ec B^-1 Eb, then its LU factors.
    piv : ndarray of int, shape (>= nbt,)
        Scratch pivots.

    Returns
    -------
    int
        0, 1 (non-positive pivot in B or singular Schur complement), 2 (non-finite
        pivot in B).
    """
    ne = lu.shape[0]
    nb1 = eb.shape[1]
    nb2 = ec.shape[0]
    nbt = ecc.shape[0]
    status = band_lu(lu, kb)
    if status != SOLVE_OK:
        return status
    for i in range(ne):
        for col in range(nb1):
            z[i, col] = eb[i, col]
        z[i, nb1] = rhs[i]
    band_lu_solve(lu, kb, z)
    for r in range(nbt):
        for col in range(nbt):
            schur[r, col] = ecc[r, col]
        x[ne + r] = rhs[ne + r]
    for r in range(nb2):
        for i in range(ne):
            eri = ec[r, i]
            if eri != 0.0:
                for col in range(nb1):
                    schur[r, col] -= eri * z[i, col]
                x[ne + r] -= eri * z[i, nb1]
    if dense_lu(schur, piv[:nbt]) != SOLVE_OK:
        return SOLVE_SINGULAR
    xb = x[ne:]
    dense_lu_solve(schur, piv[:nbt], xb)
    for i in range(ne):
        acc = z[i, nb1]
        for col in range(nb1):
            acc -= z[i, col] * xb[col]
        x[i] = acc
    return SOLVE_OK


@numba.njit(**_JIT)
def solve_iteration(cm: CompiledModel, w: Workspace) -> int:
    """Solve the (scaled, bordered) iteration matrix built from ``w.j**``.

    The matrix is [[J, C_q^T], [C_q, 0]] with J the combined Jacobian in ``w``;
    the right-hand side is ``w.rhs`` (q order, then the constraint rows) and the
    solution goes to ``w.sol`` in the same order.

    Returns
    -------
    int
        0, 1 (singular / non-positive banded pivot), 2 (non-finite pivot).
    """
    ne = cm.n_elastic
    nq = cm.n_coordinates
    nc = cm.n_multipliers
    border = cm.border
    presc = cm.prescribed
    nb = border.size
    kb = cm.half_bandwidth
    rhs, sol = w.rhs, w.sol
    if cm.banded:
        # unknowns ordered [elastic, border coordinates, multipliers]
        xs = w.xs
        lu, jee = w.lu, w.jee
        for i in range(ne):
            for kk in range(lu.shape[1]):
                lu[i, kk] = jee[i, kk]
        ecc = w.ecc
        ecc[:, :] = 0.0
        for r in range(nb):
            for col in range(nb):
                ecc[r, col] = w.jbb[r, col]
            for l in range(nc):
                if presc[l] == border[r]:
                    ecc[r, nb + l] = 1.0
                    ecc[nb + l, r] = 1.0
        for i in range(ne):
            xs[i] = rhs[3 + i]
        for r in range(nb):
            xs[ne + r] = rhs[border[r]]
        for l in range(nc):
            xs[ne + nb + l] = rhs[nq + l]
        status = bordered_solve(w.lu, kb, w.jeb, w.jbe, ecc, xs, sol, w.z, w.schur, w.piv)
        if status != SOLVE_OK:
            return status
        # sol holds the bordered-order solution: reorder through xs
        for i in range(ne + nb + nc):
            xs[i] = sol[i]
        for i in range(ne):
            sol[3 + i] = xs[i]
        for r in range(nb):
            sol[border[r]] = xs[ne + r]
        for l in range(nc):
            sol[nq + l] = xs[ne + nb + l]
        return SOLVE_OK
    d = w.dense
    d[:, :] = 0.0
    nw = 2 * kb + 1
    for i in range(ne):
        for kk in range(max(0, kb - i), min(nw, kb + ne - i)):
            d[3 + i, 3 + i + kk - kb] = w.jee[i, kk]
        for col in range(nb):
            d[3 + i, border[col]] = w.jeb[i, col]
    for r in range(nb):
        for j in range(ne):
            d[border[r], 3 + j] = w.jbe[r, j]
        for col in range(nb):
            d[border[r], border[col]] = w.jbb[r, col]
    for l in range(nc):
        d[presc[l], nq + l] = 1.0
        d[nq + l, presc[l]] = 1.0
    if dense_lu(d, w.piv) != SOLVE_OK:
        return SOLVE_SINGULAR
    for i in range(nq + nc):
        sol[i] = rhs[i]
    dense_lu_solve(d, w.piv, sol)
    return SOLVE_OK


@numba.njit(**_JIT)
def solve_accelerations(
    cm: CompiledModel,
    w: Workspace,
    L: float,
    Ld: float,
    Ldd: float,
    q: np.ndarray,
    v: np.ndarray,
    zero: np.ndarray,
    bdd: np.ndarray,
) -> int:
    """Accelerations and multipliers at (q, v).

    Solves [[M, C_q^T], [C_q, 0]] [a; lambda] = [-F(q, v, 0); b''].

    F is affine in the accelerations with coefficient M = dF/da, so one residual at
    a = 0 (``zero``: a zero vector of length nq, passed in because the kernels do
    not allocate) and the mass Jacobian give the index-1 solve; the solution is left
    in ``w.sol`` (accelerations in q order, then the multipliers).

    Returns
    -------
    int
        The status of :func:`solve_iteration`.
    """
    nq = cm.n_coordinates
    residual(cm, L, Ld, Ldd, q, v, zero, w)
    jacobian(cm, L, Ld, Ldd, q, v, zero, 0.0, 0.0, 1.0, w)
    for i in range(nq):
        w.rhs[i] = -w.res[i]
    for l in range(cm.n_multipliers):
        w.rhs[nq + l] = bdd[l]
    return solve_iteration(cm, w)


# --------------------------------------------------------------------------
# Python-callable wrappers (tests, diagnostics)
# --------------------------------------------------------------------------
def _dense_jacobian(cm: CompiledModel, w: Workspace) -> np.ndarray:
    """The combined Jacobian held in ``w`` as a dense (nq, nq) array."""
    nq, ne, kb = cm.n_coordinates, cm.n_elastic, cm.half_bandwidth
    out = np.zeros((nq, nq))
    border = cm.border
    for i in range(ne):
        for kk in range(max(0, kb - i), min(2 * kb + 1, kb + ne - i)):
            out[3 + i, 3 + i + kk - kb] = w.jee[i, kk]
    out[3 : 3 + ne, border] = w.jeb
    out[np.ix_(border, np.arange(3, 3 + ne))] = w.jbe
    out[np.ix_(border, border)] = w.jbb
    return out


def compiled_forces(
    cm: CompiledModel, t: float, q: np.ndarray, v: np.ndarray, a: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Residual and Jacobians from the compiled kernel, as dense arrays.

    Parameters
    ----------
    cm : CompiledModel
    t : float
        Time (s) at which the length profile is evaluated.
    q, v, a : ndarray, shape (nq,)
        Coordinates, velocities, accelerations.

    Returns
    -------
    residual, dq, dv, da : ndarray
        Same as ``beam_forces(..., jacobian=True)``: F and dF/dq, dF/dv, dF/da.
    """
    L, Ld, Ldd, ok = profile_eval(cm.length_kind, cm.length_par, cm.length_x, cm.length_c, t)
    if not ok:
        raise ValueError(f"time {t} s is outside the length table")
    w = workspace(cm)
    q, v, a = (np.ascontiguousarray(x, dtype=float) for x in (q, v, a))
    residual(cm, L, Ld, Ldd, q, v, a, w)
    res = w.res.copy()
    jac = []
    for weights in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)):
        jacobian(cm, L, Ld, Ldd, q, v, a, *weights, w)
        jac.append(_dense_jacobian(cm, w))
    return res, jac[0], jac[1], jac[2]


def solve_bordered(
    band: np.ndarray,
    kb: int,
    eb: np.ndarray,
    ec: np.ndarray,
    ecc: np.ndarray,
    rhs: np.ndarray,
) -> tuple[np.ndarray, int]:
    """Python wrapper of :func:`bordered_solve` (allocates scratch, keeps ``band``).

    Returns
    -------
    x : ndarray
        Solution (meaningful when status is 0).
    status : int
        0 success, 1 non-positive banded pivot or singular border, 2 non-finite pivot.
    """
    ne = band.shape[0]
    nbt = ecc.shape[0]
    lu = np.array(band, dtype=float, order="C")
    x = np.zeros(ne + nbt)
    z = np.zeros((ne, eb.shape[1] + 1))
    schur = np.zeros((nbt, nbt))
    piv = np.zeros(nbt, dtype=np.int64)
    status = bordered_solve(
        lu,
        int(kb),
        np.ascontiguousarray(eb, dtype=float),
        np.ascontiguousarray(ec, dtype=float),
        np.ascontiguousarray(ecc, dtype=float),
        np.ascontiguousarray(rhs, dtype=float),
        x,
        z,
        schur,
        piv,
    )
    return x, int(status)


def warm_up() -> float:
    """Compile (or load from the on-disk cache) the kernels of this module.

    Returns
    -------
    float
        Wall time spent (s).
    """
    start = time.perf_counter()
    beam = Beam.circular(0.03, 2000.0, 2e8)
    system = assemble(BeamModel(beam=beam, length=ConstantRate(1.0, 0.1), elements=1))
    cm = pack(system)
    q, v = system.initial_state()
    compiled_forces(cm, 0.0, q, v, np.zeros_like(q))
    w = workspace(cm)
    w.rhs[:] = 1.0
    solve_iteration(cm, w)
    border = np.ones((2, 2)) + np.eye(2)
    solve_bordered(np.ones((2, 1)), 0, np.zeros((2, 1)), np.zeros((1, 2)), border, np.ones(4))
    par, x, c = np.array([0.0, 1.0, 1.0, 0.0]), np.array([0.0, 1.0]), np.zeros((4, 1))
    for kind in range(4):
        profile_eval(kind, par, x, c, 0.5)
    return time.perf_counter() - start
