"""Linear algebra of the iteration matrix, compiled (banded, bordered and dense solves).

The iteration matrix of the full model is solved by a bordered banded solver:
banded LU of the elastic block without pivoting (its symmetric part is positive
definite for the steps of interest, M + O(h) + O(h^2) K; a non-positive pivot is
reported as a failure, like a singular matrix), then a dense Schur complement of the
small border (frame coordinates, payload angles and the multipliers). A reduced model
is small: it is solved densely with partial pivoting. Every cost is O(n).
"""

from __future__ import annotations

import math

import numpy as np

from varbeam.jit import kernel

__all__ = [
    "SOLVE_NONFINITE",
    "SOLVE_OK",
    "SOLVE_SINGULAR",
    "band_lu",
    "band_lu_solve",
    "bordered_resolve",
    "bordered_solve",
    "dense_lu",
    "dense_lu_solve",
    "solve_bordered",
]

# status of the linear solvers
SOLVE_OK, SOLVE_SINGULAR, SOLVE_NONFINITE = 0, 1, 2


@kernel(internal=True)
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


@kernel(internal=True)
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


@kernel(internal=True)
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


@kernel(internal=True)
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


@kernel(internal=True)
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


@kernel(internal=True)
def bordered_resolve(
    lu: np.ndarray,
    kb: int,
    ec: np.ndarray,
    z: np.ndarray,
    schur: np.ndarray,
    piv: np.ndarray,
    rhs: np.ndarray,
    x: np.ndarray,
) -> None:
    """Solve the system of the last :func:`bordered_solve` again, for a new ``rhs``.

    Reuses its factors: the banded LU in ``lu``, B^-1 Eb in the first columns of ``z``
    and the Schur complement's LU in ``schur`` and ``piv``; the last column of ``z``
    (B^-1 r_e of that solve) is overwritten. Costs O(ne kb), a fraction of a
    factorisation.
    """
    ne = lu.shape[0]
    nb1 = z.shape[1] - 1
    nb2 = ec.shape[0]
    nbt = schur.shape[0]
    for i in range(ne):
        acc = rhs[i]
        for j in range(max(0, i - kb), i):
            acc -= lu[i, j - i + kb] * z[j, nb1]
        z[i, nb1] = acc
    for i in range(ne - 1, -1, -1):
        acc = z[i, nb1]
        for j in range(i + 1, min(ne, i + kb + 1)):
            acc -= lu[i, j - i + kb] * z[j, nb1]
        z[i, nb1] = acc / lu[i, kb]
    for r in range(nbt):
        x[ne + r] = rhs[ne + r]
    for r in range(nb2):
        acc = 0.0
        for i in range(ne):
            acc += ec[r, i] * z[i, nb1]
        x[ne + r] -= acc
    xb = x[ne:]
    dense_lu_solve(schur, piv[:nbt], xb)
    for i in range(ne):
        acc = z[i, nb1]
        for col in range(nb1):
            acc -= z[i, col] * xb[col]
        x[i] = acc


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
