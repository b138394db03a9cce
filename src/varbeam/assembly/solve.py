"""The saddle-point solves of an assembled system: the iteration matrix and the
consistent accelerations.

The iteration matrix [[J, C_q^T], [C_q, 0]] is solved in bordered banded form for a
full model (the elastic block is a band, the frame and payload coordinates its
border) and densely for a reduced one; :func:`solve_again` reuses the factors for
another right-hand side, which :func:`refine_solution` does to refine a solve that the
conditioning of a fine mesh left inaccurate; :func:`workspace` allocates every scratch
array once per system (the kernels allocate nothing).
"""

from __future__ import annotations

import math

import numpy as np

from varbeam.assembly.compiled import CompiledSystem, SolverLayout, system_residual, system_tangent
from varbeam.discretisation.linalg import (
    SOLVE_OK,
    SOLVE_SINGULAR,
    bordered_resolve,
    bordered_solve,
    dense_lu,
    dense_lu_solve,
)
from varbeam.jit import kernel
from varbeam.parts.base import N_BEAM_VECTORS, TD_SUPPORT, ForceScratch, Workspace

__all__ = [
    "dense_jacobian",
    "iteration_product",
    "refine_solution",
    "solve_accelerations",
    "solve_again",
    "solve_iteration",
    "workspace",
]


@kernel
def solve_iteration(lay: SolverLayout, ws: Workspace) -> int:
    """Solve [[J, C_q^T], [C_q, 0]] x = ``ws.rhs`` with J the Jacobian held in ``ws``.

    The right-hand side and the solution ``ws.sol`` are in q order, then the
    constraint rows. Returns a status of :mod:`.linalg`.
    """
    ne = lay.n_elastic
    nq = lay.n_coordinates
    nc = lay.n_multipliers
    e0 = lay.e0
    border = lay.border
    presc = lay.prescribed
    nb = border.size
    kb = lay.half_bandwidth
    rhs, sol = ws.rhs, ws.sol
    fs = ws.forces
    if lay.banded:
        # unknowns ordered [elastic, border coordinates, multipliers]
        xs = ws.xs
        lu, jee = ws.lu, fs.jee
        for i in range(ne):
            for kk in range(lu.shape[1]):
                lu[i, kk] = jee[i, kk]
        ecc = ws.ecc
        ecc[:, :] = 0.0
        for r in range(nb):
            for col in range(nb):
                ecc[r, col] = fs.jbb[r, col]
            for l in range(nc):
                if presc[l] == border[r]:
                    ecc[r, nb + l] = 1.0
                    ecc[nb + l, r] = 1.0
        for i in range(ne):
            xs[i] = rhs[e0 + i]
        for r in range(nb):
            xs[ne + r] = rhs[border[r]]
        for l in range(nc):
            xs[ne + nb + l] = rhs[nq + l]
        status = bordered_solve(ws.lu, kb, fs.jeb, fs.jbe, ecc, xs, sol, ws.z, ws.schur, ws.piv)
        if status != SOLVE_OK:
            return status
        # sol holds the bordered-order solution: reorder through xs
        for i in range(ne + nb + nc):
            xs[i] = sol[i]
        for i in range(ne):
            sol[e0 + i] = xs[i]
        for r in range(nb):
            sol[border[r]] = xs[ne + r]
        for l in range(nc):
            sol[nq + l] = xs[ne + nb + l]
        return SOLVE_OK
    # Dense path (reduced models). Every constraint is q[prescribed] = b, so the
    # prescribed increments are the constraint right-hand side s itself and the
    # saddle-point system splits: J_ff x_f = r_f - J_fp s on the free coordinates
    # (an LU of (nq - nc)^2 instead of (nq + nc)^2, which costs about a third), then
    # the multipliers from the prescribed rows, lambda = r_p - J_pf x_f - J_pp s.
    # Free unknowns are ordered [elastic, free border coordinates]; every entry of
    # the matrix is written below (the elastic block's band is full), so it is never
    # zeroed.
    fb = lay.free_border
    pb = lay.prescribed_border
    nfb = fb.size
    d = ws.dense
    xf = ws.xs
    jee, jeb, jbe, jbb = fs.jee, fs.jeb, fs.jbe, fs.jbb
    for i in range(ne):
        for j in range(ne):
            d[i, j] = jee[i, kb + j - i]
        for col in range(nfb):
            d[i, ne + col] = jeb[i, fb[col]]
        acc = rhs[e0 + i]
        for l in range(nc):
            acc -= jeb[i, pb[l]] * rhs[nq + l]
        xf[i] = acc
    for r in range(nfb):
        br = fb[r]
        for j in range(ne):
            d[ne + r, j] = jbe[br, j]
        for col in range(nfb):
            d[ne + r, ne + col] = jbb[br, fb[col]]
        acc = rhs[border[br]]
        for l in range(nc):
            acc -= jbb[br, pb[l]] * rhs[nq + l]
        xf[ne + r] = acc
    if dense_lu(d, ws.piv) != SOLVE_OK:
        return SOLVE_SINGULAR
    dense_lu_solve(d, ws.piv, xf)
    for i in range(ne):
        sol[e0 + i] = xf[i]
    for r in range(nfb):
        sol[border[fb[r]]] = xf[ne + r]
    for l in range(nc):
        sol[presc[l]] = rhs[nq + l]
    for l in range(nc):
        br = pb[l]
        acc = rhs[presc[l]]
        for j in range(ne):
            acc -= jbe[br, j] * sol[e0 + j]
        for col in range(nb):
            acc -= jbb[br, col] * sol[border[col]]
        sol[nq + l] = acc
    return SOLVE_OK


@kernel
def solve_again(lay: SolverLayout, ws: Workspace) -> None:
    """Solve the matrix of the last :func:`solve_iteration` again, for a new ``ws.rhs``.

    Reuses its factors (nothing is factorised); the solution goes to ``ws.sol`` in
    the order of :func:`solve_iteration`. The right-hand side of the constraint rows
    is the prescribed coordinates' increment, as there.
    """
    ne = lay.n_elastic
    nq = lay.n_coordinates
    nc = lay.n_multipliers
    e0 = lay.e0
    border = lay.border
    presc = lay.prescribed
    nb = border.size
    rhs, sol, xs = ws.rhs, ws.sol, ws.xs
    fs = ws.forces
    if lay.banded:
        for i in range(ne):
            xs[i] = rhs[e0 + i]
        for r in range(nb):
            xs[ne + r] = rhs[border[r]]
        for l in range(nc):
            xs[ne + nb + l] = rhs[nq + l]
        bordered_resolve(ws.lu, lay.half_bandwidth, fs.jbe, ws.z, ws.schur, ws.piv, xs, sol)
        for i in range(ne + nb + nc):
            xs[i] = sol[i]
        for i in range(ne):
            sol[e0 + i] = xs[i]
        for r in range(nb):
            sol[border[r]] = xs[ne + r]
        for l in range(nc):
            sol[nq + l] = xs[ne + nb + l]
        return
    # dense path: the free coordinates' LU in ws.dense (see solve_iteration)
    fb = lay.free_border
    pb = lay.prescribed_border
    nfb = fb.size
    jeb, jbe, jbb = fs.jeb, fs.jbe, fs.jbb
    for i in range(ne):
        acc = rhs[e0 + i]
        for l in range(nc):
            acc -= jeb[i, pb[l]] * rhs[nq + l]
        xs[i] = acc
    for r in range(nfb):
        br = fb[r]
        acc = rhs[border[br]]
        for l in range(nc):
            acc -= jbb[br, pb[l]] * rhs[nq + l]
        xs[ne + r] = acc
    dense_lu_solve(ws.dense, ws.piv, xs[: ne + nfb])
    for i in range(ne):
        sol[e0 + i] = xs[i]
    for r in range(nfb):
        sol[border[fb[r]]] = xs[ne + r]
    for l in range(nc):
        sol[presc[l]] = rhs[nq + l]
    for l in range(nc):
        br = pb[l]
        acc = rhs[presc[l]]
        for j in range(ne):
            acc -= jbe[br, j] * sol[e0 + j]
        for col in range(nb):
            acc -= jbb[br, col] * sol[border[col]]
        sol[nq + l] = acc


@kernel
def iteration_product(lay: SolverLayout, ws: Workspace, x: np.ndarray, y: np.ndarray) -> None:
    """y = [[J, C_q^T], [C_q, 0]] x with J the Jacobian held in ``ws`` (x and y in the
    order of :func:`solve_iteration`: q, then the multipliers)."""
    ne = lay.n_elastic
    nq = lay.n_coordinates
    nc = lay.n_multipliers
    e0 = lay.e0
    kb = lay.half_bandwidth
    border = lay.border
    presc = lay.prescribed
    nb = border.size
    fs = ws.forces
    jee, jeb, jbe, jbb = fs.jee, fs.jeb, fs.jbe, fs.jbb
    for i in range(nq + nc):
        y[i] = 0.0
    for i in range(ne):
        acc = 0.0
        for kk in range(max(0, kb - i), min(2 * kb + 1, kb + ne - i)):
            acc += jee[i, kk] * x[e0 + i + kk - kb]
        for col in range(nb):
            acc += jeb[i, col] * x[border[col]]
        y[e0 + i] = acc
    for r in range(nb):
        acc = 0.0
        for j in range(ne):
            acc += jbe[r, j] * x[e0 + j]
        for col in range(nb):
            acc += jbb[r, col] * x[border[col]]
        y[border[r]] = acc
    for l in range(nc):
        y[presc[l]] += x[nq + l]
        y[nq + l] = x[presc[l]]


@kernel
def refine_solution(lay: SolverLayout, ws: Workspace, sweeps: int, target: float) -> int:
    """Iterative refinement of the last :func:`solve_iteration`'s ``ws.sol``.

    A fine mesh makes the iteration matrix so ill-conditioned (its condition number
    grows like n^4 h^2) that the solve is off by a fair fraction in its soft
    directions (the frame angle against the elastic rotation it nearly duplicates:
    58 % at 20,000 elements and h = 1e-3 s), and Newton then converges only at that
    rate. Each sweep solves for the residual of the linear system with the same
    factors, x += A^-1 (b - A x), until the correction is below ``target`` times the
    solution (largest coordinate), stops shrinking (by less than a tenth), or
    ``sweeps`` were made; ``ws.rhs`` is kept. Returns the sweeps made.
    """
    nq = lay.n_coordinates
    nc = lay.n_multipliers
    x, b, y = ws.refine[0], ws.refine[1], ws.refine[2]
    rhs, sol = ws.rhs, ws.sol
    for i in range(nq + nc):
        x[i] = sol[i]
        b[i] = rhs[i]
    previous = math.inf
    made = 0
    while made < sweeps:
        iteration_product(lay, ws, x, y)
        for i in range(nq + nc):
            rhs[i] = b[i] - y[i]
        solve_again(lay, ws)
        made += 1
        size = 0.0
        big = 0.0
        for i in range(nq):
            size = max(size, abs(sol[i]))
            big = max(big, abs(x[i]))
        for i in range(nq + nc):
            x[i] += sol[i]
        ratio = size / big if big > 0.0 else 0.0
        if ratio <= target or ratio > 0.9 * previous:
            break
        previous = ratio
    for i in range(nq + nc):
        sol[i] = x[i]
        rhs[i] = b[i]
    return made


def solve_accelerations(
    cs: CompiledSystem,
    ws: Workspace,
    t: float,
    td: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    zero: np.ndarray,
) -> int:
    """Accelerations and multipliers at (t, q, v), into ``ws.sol``.

    Solves [[M, C_q^T], [C_q, 0]] [a; lambda] = [-F(q, v, 0); b''(t)]: F is affine in
    the accelerations with coefficient M = dF/da, so one residual at a = 0
    (``zero``, a zero vector passed in because kernels do not allocate) and the mass
    Jacobian give the index-1 solve. ``td`` must hold the time data at t.

    Plain Python over three kernels: it runs once per stepper (and per Radau
    evaluation), and a kernel of its own would compile the residual, tangent and
    solve into one more module (2 s of every cold compilation).
    """
    nq = cs.layout.n_coordinates
    nc = cs.layout.n_multipliers
    system_residual(cs.parts, t, td, q, v, zero, ws.forces)
    system_tangent(cs.parts, t, td, q, v, zero, 0.0, 0.0, 1.0, ws.forces)
    ws.rhs[:nq] = -ws.forces.res[:nq]
    ws.rhs[nq : nq + nc] = td[TD_SUPPORT + 2 * nc : TD_SUPPORT + 3 * nc]
    return int(solve_iteration(cs.layout, ws))


def workspace(cs: CompiledSystem) -> Workspace:
    """Allocate the scratch arrays of the kernels for ``cs``."""
    ne = cs.layout.n_elastic
    m = ne + 1
    w = 2 * cs.layout.half_bandwidth + 1
    nb = cs.layout.border.size
    nq, nc = cs.layout.n_coordinates, cs.layout.n_multipliers
    nbt = nb + nc
    nd = 0 if cs.layout.banded else nq - nc  # the free coordinates (solve_iteration)
    forces = ForceScratch(
        res=np.zeros(nq),
        jee=np.zeros((ne, w)),
        jeb=np.zeros((ne, nb)),
        jbe=np.zeros((nb, ne)),
        jbb=np.zeros((nb, nb)),
        beam_vec=np.zeros((N_BEAM_VECTORS, m)),
        beam_scal=np.zeros(6),  # P, ab0, cos and sin of theta (beam_residual)
        tip_d=np.zeros((2, max(cs.tip.index.size, 1))),
        tip_b=np.zeros((2, nb)),
        tip_scal=np.zeros(8),
    )
    return Workspace(
        td=np.zeros(TD_SUPPORT + 3 * nc),
        forces=forces,
        lu=np.zeros((ne, w)),
        z=np.zeros((ne, nb + 1)),
        ecc=np.zeros((nbt, nbt)),
        schur=np.zeros((nbt, nbt)),
        piv=np.zeros(nq + nc, dtype=np.int64),
        dense=np.zeros((nd, nd)),
        rhs=np.zeros(nq + nc),
        xs=np.zeros(nq + nc),
        sol=np.zeros(nq + nc),
        refine=np.zeros((3, nq + nc)),
    )


def sparse_jacobian(cs: CompiledSystem, ws: Workspace):
    """The bordered Jacobian held in ``ws`` as a SciPy sparse (nq, nq) CSR matrix.

    The same entries as :func:`dense_jacobian`, for meshes whose dense Jacobian would
    not fit in memory (27 GiB at 20,000 elements).
    """
    from scipy import sparse

    nq, ne, kb, e0 = (
        cs.layout.n_coordinates,
        cs.layout.n_elastic,
        cs.layout.half_bandwidth,
        cs.layout.e0,
    )
    border = np.asarray(cs.layout.border)
    rows, cols = np.meshgrid(np.arange(ne), np.arange(-kb, kb + 1), indexing="ij")
    cols = rows + cols
    inside = (cols >= 0) & (cols < ne)
    band = (e0 + rows[inside], e0 + cols[inside], ws.forces.jee[:, : 2 * kb + 1][inside])
    elastic = np.arange(e0, e0 + ne)
    eb_r, eb_c = np.meshgrid(elastic, border, indexing="ij")
    be_r, be_c = np.meshgrid(border, elastic, indexing="ij")
    bb_r, bb_c = np.meshgrid(border, border, indexing="ij")
    r = np.concatenate([band[0], eb_r.ravel(), be_r.ravel(), bb_r.ravel()])
    c = np.concatenate([band[1], eb_c.ravel(), be_c.ravel(), bb_c.ravel()])
    v = np.concatenate(
        [band[2], ws.forces.jeb.ravel(), ws.forces.jbe.ravel(), ws.forces.jbb.ravel()]
    )
    # later blocks overwrite earlier ones in the dense form; there they do not overlap
    return sparse.csr_matrix((v, (r, c)), shape=(nq, nq))


def dense_jacobian(cs: CompiledSystem, ws: Workspace) -> np.ndarray:
    """The bordered Jacobian held in ``ws`` as a dense (nq, nq) array."""
    nq, ne, kb, e0 = (
        cs.layout.n_coordinates,
        cs.layout.n_elastic,
        cs.layout.half_bandwidth,
        cs.layout.e0,
    )
    out = np.zeros((nq, nq))
    border = cs.layout.border
    elastic = np.arange(e0, e0 + ne)
    for i in range(ne):
        lo, hi = max(0, kb - i), min(2 * kb + 1, kb + ne - i)
        out[e0 + i, e0 + i - kb + lo : e0 + i - kb + hi] = ws.forces.jee[i, lo:hi]
    out[np.ix_(elastic, border)] = ws.forces.jeb
    out[np.ix_(border, elastic)] = ws.forces.jbe
    out[np.ix_(border, border)] = ws.forces.jbb
    return out
