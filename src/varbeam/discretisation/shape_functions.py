"""Shape functions of the variable-domain beam element in the mapped coordinate.

The beam occupies X in [0, L(t)]; the mapped coordinate xi = X / L is in [0, 1]
and the n elements have fixed extent 1/n in xi. Nodal coordinates per node j
(j = 1..n; the clamped root node 0 is removed) are ordered

    e[3(j-1) + 0] = u_j   axial displacement (m)
    e[3(j-1) + 1] = w_j   transverse displacement (m)
    e[3(j-1) + 2] = s_j   element-scaled slope dw/deta = (1/n) dw/dxi = l dw/dX (m)

with l = L/n the element length. Because the slope is a *mapped* one (measured
per unit of the fixed element coordinate eta, not per metre), the shape
functions N(xi) do not depend on time even though l does: this is what makes
every shape integral a constant matrix (docs/formulation.md, section 1). Scaling
the slope by the element size (rather than using dw/dxi) keeps all nodal
coordinates of the same magnitude, so the mass and iteration matrices stay well
conditioned as n grows (dw/dxi would make their condition number grow like n^2
faster).

Axial displacement is interpolated linearly, transverse displacement by cubic
Hermite polynomials; in element i with local eta = n xi - (i - 1) in [0, 1]:

    u = (1 - eta) u_{i-1} + eta u_i
    w = H1 w_{i-1} + H2 s_{i-1} + H3 w_i + H4 s_i

The *augmented* shape matrix N~(xi) (2 x (1 + 3n)) prepends the rigid column
[xi, 0], so that the body-frame position of the material point at xi is
ubar = N~(xi) [L; e] = [L xi + u, w].
"""

from __future__ import annotations

import functools

import numpy as np

__all__ = [
    "DOFS_PER_NODE",
    "element_augmented_dofs",
    "element_shape",
    "evaluate_fields",
    "gauss_points",
]

DOFS_PER_NODE = 3
LOCAL_SIZE = 1 + 2 * DOFS_PER_NODE  # rigid column + two nodes


def _hermite(eta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cubic Hermite functions H1..H4 of eta and their first two eta-derivatives."""
    e2, e3 = eta * eta, eta * eta * eta
    h = np.stack([1 - 3 * e2 + 2 * e3, eta - 2 * e2 + e3, 3 * e2 - 2 * e3, -e2 + e3])
    dh = np.stack([-6 * eta + 6 * e2, 1 - 4 * eta + 3 * e2, 6 * eta - 6 * e2, -2 * eta + 3 * e2])
    ddh = np.stack([-6 + 12 * eta, -4 + 6 * eta, 6 - 12 * eta, -2 + 6 * eta])
    return h, dh, ddh


def element_shape(n: int, i: int, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Local augmented shape matrix of element ``i`` and its xi-derivatives.

    Parameters
    ----------
    n : int
        Number of elements.
    i : int
        Element number, 1..n.
    eta : ndarray, shape (p,)
        Local coordinates in [0, 1].

    Returns
    -------
    N, dN, ddN : ndarray, shape (p, 2, 7)
        N~ and its first and second derivatives with respect to xi, in the local
        order [rigid, u_{i-1}, w_{i-1}, s_{i-1}, u_i, w_i, s_i].
    """
    eta = np.atleast_1d(np.asarray(eta, dtype=float))
    p = eta.size
    xi = (i - 1 + eta) / n
    h, dh, ddh = _hermite(eta)
    N = np.zeros((p, 2, LOCAL_SIZE))
    dN = np.zeros((p, 2, LOCAL_SIZE))
    ddN = np.zeros((p, 2, LOCAL_SIZE))
    # rigid column: ubar = [L xi, 0]
    N[:, 0, 0] = xi
    dN[:, 0, 0] = 1.0
    # axial, linear
    N[:, 0, 1] = 1 - eta
    N[:, 0, 4] = eta
    dN[:, 0, 1] = -n
    dN[:, 0, 4] = n
    # transverse, Hermite in eta with the element-scaled slopes s = dw/deta
    for k, c in enumerate((2, 3, 5, 6)):
        N[:, 1, c] = h[k]
        dN[:, 1, c] = dh[k] * n
        ddN[:, 1, c] = ddh[k] * n * n
    return N, dN, ddN


def element_augmented_dofs(i: int) -> np.ndarray:
    """Augmented global indices of the local columns of element ``i`` (1-based).

    Index 0 is the rigid column; elastic coordinate k has augmented index 1 + k.
    Columns of the clamped root node (element 1's first node) are marked -1.
    """
    a = DOFS_PER_NODE * (i - 2)  # first elastic index of node i-1
    b = DOFS_PER_NODE * (i - 1)  # first elastic index of node i
    node_a = [-1, -1, -1] if i == 1 else [1 + a, 2 + a, 3 + a]
    node_b = [1 + b, 2 + b, 3 + b]
    return np.array([0, *node_a, *node_b])


def gauss_points(order: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre points and weights on [0, 1] (exact to degree 2*order - 1)."""
    x, w = np.polynomial.legendre.leggauss(order)
    return 0.5 * (x + 1.0), 0.5 * w


FIELDS = ("u", "w", "du", "dw", "ddw")


@functools.lru_cache(maxsize=64)
def _field_operators(n: int, xi_bytes: bytes) -> tuple:
    """Sparse matrices B_f (p x 3n) with field_f(xi) = B_f e, one per name in FIELDS.

    Cached per mesh and stations: post-processing evaluates the same stations for
    every batch of samples. Built for all stations at once (no loop over the elements:
    a 10,000-element mesh's quadrature points once took 18 s element by element).
    Each station has an entry in the six columns of its element's two nodes for every
    field (zero where a field does not use a column), minus the clamped root's.
    """
    import scipy.sparse as sp

    xi = np.frombuffer(xi_bytes, dtype=float)
    p = xi.size
    # element index and local coordinate of every station (the tip belongs to element n)
    elem = np.clip(np.floor(xi * n).astype(int) + 1, 1, n)
    eta = xi * n - (elem - 1)
    h, dh, ddh = _hermite(eta)  # (4, p) each
    zero, one = np.zeros(p), np.ones(p)
    # local columns u_{i-1}, w_{i-1}, s_{i-1}, u_i, w_i, s_i (as element_shape's 1..6)
    local = {
        "u": [1 - eta, zero, zero, eta, zero, zero],
        "w": [zero, h[0], h[1], zero, h[2], h[3]],
        "du": [-n * one, zero, zero, n * one, zero, zero],
        "dw": [zero, dh[0] * n, dh[1] * n, zero, dh[2] * n, dh[3] * n],
        "ddw": [zero, ddh[0] * n * n, ddh[1] * n * n, zero, ddh[2] * n * n, ddh[3] * n * n],
    }
    first = DOFS_PER_NODE * (elem - 2)  # elastic index of u_{i-1} (negative: the root)
    cols = first[:, None] + np.arange(2 * DOFS_PER_NODE)[None, :]  # (p, 6)
    keep = cols >= 0
    rows = np.broadcast_to(np.arange(p)[:, None], cols.shape)[keep]
    shape = (p, DOFS_PER_NODE * n)
    return tuple(
        sp.csr_matrix((np.stack(local[name], axis=1)[keep], (rows, cols[keep])), shape=shape)
        for name in FIELDS
    )


def evaluate_fields(e: np.ndarray, n: int, xi: np.ndarray) -> dict[str, np.ndarray]:
    """Elastic fields of nodal coordinates ``e`` at mapped positions ``xi``.

    Parameters
    ----------
    e : ndarray, shape (3n,) or (k, 3n)
        Nodal elastic coordinates (m); a leading axis evaluates several states.
    n : int
        Number of elements.
    xi : ndarray, shape (p,)
        Mapped positions in [0, 1].

    Returns
    -------
    dict
        ``u``, ``w`` (m), ``du``, ``dw`` (d/dxi, m) and ``ddw`` (d2/dxi2, m),
        each of shape (p,) or (k, p).
    """
    e = np.asarray(e, dtype=float)
    xi = np.ascontiguousarray(np.atleast_1d(np.asarray(xi, dtype=float)))
    squeeze = e.ndim == 1
    e2 = np.atleast_2d(e)
    if xi.size == 0:
        out = {name: np.zeros((e2.shape[0], 0)) for name in FIELDS}
        return {k: v[0] for k, v in out.items()} if squeeze else out
    ops = _field_operators(int(n), xi.tobytes())
    # (B e^T)^T: one sparse product per field for all the states
    out = {name: np.asarray((B @ e2.T).T) for name, B in zip(FIELDS, ops, strict=True)}
    if squeeze:
        out = {k: v[0] for k, v in out.items()}
    return out
