"""Constant shape integrals of the variable-domain beam (computed once per model).

With the mapped coordinate xi = X/L and element-scaled slopes, the augmented shape matrix
N~(xi) (see :mod:`.shape_functions`) does not depend on time. Every integral that
the equations of motion need is then a constant matrix; L(t), dL/dt and d2L/dt2
enter only as scalar factors. The integrals, all over xi in [0, 1], are

=====================  ===============================================
``mass``               M~   = int N~^T N~
``gyroscopic``         S~   = int N~^T J N~                (skew)
``transport``          G1   = int (1-xi) N~^T N~'
``transport_rot``      G1J  = int (1-xi) N~^T J N~'
``transport2``         G2   = int (1-xi)^2 N~^T N~''
``transport2_rot``     G2J  = int (1-xi)^2 N~^T J N~''
``flux``               D~   = int (1-xi)^2 N~'^T N~'
``flux_rot``           D~J  = int (1-xi)^2 N~'^T J N~'
``mean``               P0   = int N~                       (2 x m)
``mean2``              P2   = int (1-xi)^2 N~''            (2 x m)
``root_slope``         N~'(0+)                            (2 x m)
``tip``                N~(1)                              (2 x m)
``bending``            Kb   = int N_w''^T N_w''           (elastic block only)
``axial``              Ka   = int N_u'^T N_u'             (elastic block only)
=====================  ===============================================

(' = d/dxi, J = [[0, -1], [1, 0]], m = 1 + number of elastic coordinates.)

The second-derivative integrals are taken in the distributional sense: the linear
axial interpolation has kinks at the nodes, so u'' carries point masses there.
Integrating by parts (test functions vanish at the clamped root) gives

    G2 = 2 G1 - D~,   G2J = 2 G1J - D~J,   P2 = 2 P0 - N~'(0+),

which keeps the discrete equations exactly equal to Lagrange's equations of the
discrete kinetic energy with the momentum flux at the root (tested against an
independent sympy derivation).

``tip_slope`` is N~'(1), the xi-derivative of the shape matrix at the tip (a torque
at the tip does work on the tip slope).

Storage follows the structure (:mod:`.operators`): every local element matrix is
computed for all elements at once and scattered into band storage, so memory and
build time grow linearly with n. A reduced model replaces the elastic columns by a
basis Phi (e = Phi eta); since every term is bilinear in the augmented coordinates,
the reduced integrals are Phi~^T X Phi~ with Phi~ = blockdiag(1, Phi) and the
equations keep their form (:func:`project`); they are small and stored with a full
band.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from functools import cached_property

import numpy as np

from varbeam.discretisation.operators import AugmentedOperator, BandMatrix
from varbeam.discretisation.shape_functions import DOFS_PER_NODE, element_shape, gauss_points

__all__ = ["J2", "ShapeIntegrals", "project", "shape_integrals"]

J2 = np.array([[0.0, -1.0], [1.0, 0.0]])

#: Names of the augmented square integrals (AugmentedOperator).
SQUARE = (
    "mass",
    "gyroscopic",
    "transport",
    "transport_rot",
    "transport2",
    "transport2_rot",
    "flux",
    "flux_rot",
)
#: Names of the 2 x (1 + n) boundary and mean rows.
ROWS = ("mean", "mean2", "root_slope", "tip", "tip_slope")
#: Names of the elastic-only stiffness integrals (BandMatrix).
STIFFNESS = ("bending", "axial")


@dataclass(frozen=True)
class ShapeIntegrals:
    """The constant operators of one beam discretisation (full or reduced).

    Attributes are described in the module docstring. Square operators have size
    ``size = 1 + n_coordinates``; index 0 is the rigid column (the coordinate that
    carries L itself), indices 1.. are the elastic coordinates (nodal coordinates
    for the full model, Craig-Bampton coordinates for a reduced one).
    ``basis`` maps the elastic coordinates to nodal ones (None: identity).
    """

    elements: int
    mass: AugmentedOperator
    gyroscopic: AugmentedOperator
    transport: AugmentedOperator
    transport_rot: AugmentedOperator
    transport2: AugmentedOperator
    transport2_rot: AugmentedOperator
    flux: AugmentedOperator
    flux_rot: AugmentedOperator
    mean: np.ndarray
    mean2: np.ndarray
    root_slope: np.ndarray
    tip: np.ndarray
    tip_slope: np.ndarray
    bending: BandMatrix
    axial: BandMatrix
    basis: np.ndarray | None = None

    @property
    def n_coordinates(self) -> int:
        """Number of elastic coordinates."""
        return self.bending.shape[0]

    @property
    def n_nodal(self) -> int:
        """Number of nodal elastic coordinates of the underlying mesh (3n)."""
        return DOFS_PER_NODE * self.elements

    @property
    def size(self) -> int:
        """Size of the augmented matrices (1 + n_coordinates)."""
        return 1 + self.n_coordinates

    @property
    def is_reduced(self) -> bool:
        return self.basis is not None

    @property
    def nbytes(self) -> int:
        """Memory held by the operators (bytes)."""
        return sum(
            getattr(self, f.name).nbytes
            for f in fields(self)
            if hasattr(getattr(self, f.name), "nbytes")
        )

    @property
    def half_bandwidth(self) -> int:
        """Half bandwidth of the elastic blocks (common to all operators)."""
        return self.bending.half_bandwidth

    def nodal(self, eta: np.ndarray) -> np.ndarray:
        """Nodal elastic coordinates (m) of elastic coordinates ``eta`` (any leading axes)."""
        if self.basis is None:
            return np.asarray(eta)
        return np.asarray(eta) @ self.basis.T

    @cached_property
    def for_products(self) -> ShapeIntegrals:
        """These integrals as fast as possible for matrix-vector products: dense for small
        discretisations (up to 400 coordinates), banded otherwise (post-processing)."""
        return self.dense() if self.size <= 400 else self

    def dense(self) -> ShapeIntegrals:
        """The same integrals with every operator as a dense ndarray (small meshes, tests)."""
        changes = {
            f.name: getattr(self, f.name).toarray()
            for f in fields(self)
            if hasattr(getattr(self, f.name), "toarray")
        }
        return replace(self, **changes)


def _element_matrices(n: int) -> dict[str, np.ndarray]:
    """Local 7 x 7 integrals of every element at once, shape (n, 7, 7) each."""
    eta, weight = gauss_points(5)  # exact for the polynomials of degree <= 8 that occur
    N, dN, ddN = element_shape(n, 1, eta)  # (p, 2, 7); only the rigid column depends on i
    xi = (np.arange(n)[:, None] + eta[None, :]) / n  # (n, p)
    Ne = np.broadcast_to(N, (n, *N.shape)).copy()
    Ne[:, :, 0, 0] = xi
    dNe = np.broadcast_to(dN, (n, *dN.shape))
    w = np.broadcast_to(weight / n, xi.shape)  # d xi = d eta / n
    one_minus = 1.0 - xi
    JN = np.einsum("ab,epbc->epac", J2, Ne)
    JdN = np.einsum("ab,pbc->pac", J2, dN)
    JdNe = np.broadcast_to(JdN, dNe.shape)
    return {
        "mass": np.einsum("ep,epai,epaj->eij", w, Ne, Ne),
        "gyroscopic": np.einsum("ep,epai,epaj->eij", w, Ne, JN),
        "transport": np.einsum("ep,epai,epaj->eij", w * one_minus, Ne, dNe),
        "transport_rot": np.einsum("ep,epai,epaj->eij", w * one_minus, Ne, JdNe),
        "flux": np.einsum("ep,epai,epaj->eij", w * one_minus**2, dNe, dNe),
        "flux_rot": np.einsum("ep,epai,epaj->eij", w * one_minus**2, dNe, JdNe),
        "bending": np.einsum("ep,pi,pj->eij", w, ddN[:, 1, :], ddN[:, 1, :]),
        "axial": np.einsum("ep,pi,pj->eij", w, dN[:, 0, :], dN[:, 0, :]),
        "mean": np.einsum("ep,epac->eac", w, Ne),
    }


def _augmented_dofs(n: int) -> np.ndarray:
    """Augmented global index of each local column of each element, shape (n, 7).

    Index 0 is the rigid column; elastic coordinate k has augmented index 1 + k;
    the clamped root node's columns (element 1's first node) are -1.
    """
    i = np.arange(1, n + 1)[:, None]
    k = np.arange(DOFS_PER_NODE)[None, :]
    node_a = np.where(i == 1, -1, 1 + DOFS_PER_NODE * (i - 2) + k)
    node_b = 1 + DOFS_PER_NODE * (i - 1) + k
    return np.concatenate([np.zeros((n, 1), dtype=int), node_a, node_b], axis=1)


def _scatter(local: np.ndarray, dofs: np.ndarray, size: int, kb: int) -> AugmentedOperator:
    """Sum the element matrices into an augmented operator (band storage)."""
    rows = np.broadcast_to(dofs[:, :, None], local.shape).ravel()
    cols = np.broadcast_to(dofs[:, None, :], local.shape).ravel()
    vals = local.ravel()
    keep = (rows >= 0) & (cols >= 0)
    rows, cols, vals = rows[keep], cols[keep], vals[keep]
    # np.bincount sums the entries in their order, as np.add.at does (ten times faster)
    row0 = np.bincount(cols[rows == 0], vals[rows == 0], minlength=size)
    col0 = np.bincount(rows[cols == 0], vals[cols == 0], minlength=size)
    inner = (rows > 0) & (cols > 0)
    width = 2 * kb + 1
    flat = (rows[inner] - 1) * width + kb + cols[inner] - rows[inner]
    band = np.bincount(flat, vals[inner], minlength=(size - 1) * width).reshape(size - 1, width)
    return AugmentedOperator(row0, col0, BandMatrix(band))


def shape_integrals(n: int) -> ShapeIntegrals:
    """Compute the shape integrals of an n-element clamped-root beam.

    Parameters
    ----------
    n : int
        Number of equal elements, >= 1.

    Returns
    -------
    ShapeIntegrals
        Exact integrals (Gauss-Legendre with 5 points per element integrates the
        polynomials of degree <= 8 that occur exactly), in band storage: O(n)
        memory and time.
    """
    if n < 1:
        raise ValueError(f"mesh.elements must be >= 1, got {n}")
    size = 1 + DOFS_PER_NODE * n
    kb = 2 * DOFS_PER_NODE - 1  # two neighbouring nodes share an element
    local = _element_matrices(n)
    dofs = _augmented_dofs(n)
    ops = {name: _scatter(local[name], dofs, size, kb) for name in SQUARE if name in local}
    stiff = {}
    for name in STIFFNESS:
        op = _scatter(local[name], dofs, size, kb)
        stiff[name] = op.block  # strain acts on the elastic coordinates only
    mean = np.zeros((2, size))
    cols = np.broadcast_to(dofs[:, None, :], local["mean"].shape)
    rows = np.broadcast_to(np.arange(2)[None, :, None], local["mean"].shape)
    keep = cols >= 0
    np.add.at(mean, (rows[keep], cols[keep]), local["mean"][keep])

    # boundary values: N~'(0+) from element 1 at eta = 0, N~(1), N~'(1) from element n
    root_slope = np.zeros((2, size))
    _, dN0, _ = element_shape(n, 1, np.array([0.0]))
    k1 = dofs[0] >= 0
    root_slope[:, dofs[0][k1]] = dN0[0][:, k1]
    tip = np.zeros((2, size))
    tip_slope = np.zeros((2, size))
    N1, dN1, _ = element_shape(n, n, np.array([1.0]))
    kn = dofs[-1] >= 0
    tip[:, dofs[-1][kn]] = N1[0][:, kn]
    tip_slope[:, dofs[-1][kn]] = dN1[0][:, kn]

    # second-derivative integrals in the distributional sense, by parts (module docstring)
    ops["transport2"] = ops["transport"].scaled(2.0) + ops["flux"].scaled(-1.0)
    ops["transport2_rot"] = ops["transport_rot"].scaled(2.0) + ops["flux_rot"].scaled(-1.0)
    mean2 = 2.0 * mean - root_slope
    return ShapeIntegrals(
        elements=n,
        mean=mean,
        mean2=mean2,
        root_slope=root_slope,
        tip=tip,
        tip_slope=tip_slope,
        **ops,
        **stiff,
    )


def project(integrals: ShapeIntegrals, basis: np.ndarray) -> ShapeIntegrals:
    """Shape integrals in the coordinates ``eta`` of a basis, e = basis @ eta.

    Parameters
    ----------
    integrals : ShapeIntegrals
        Full (nodal) integrals.
    basis : ndarray, shape (3n, m)
        Columns expressing nodal coordinates in terms of m new coordinates
        (for instance a Craig-Bampton basis).

    Returns
    -------
    ShapeIntegrals
        Integrals of size 1 + m stored with a full band, with ``basis`` recorded.
        Projecting onto the identity basis reproduces the full model exactly.
    """
    if integrals.basis is not None:
        raise ValueError("project() takes the full (nodal) integrals")
    basis = np.asarray(basis, dtype=float)
    if basis.ndim != 2 or basis.shape[0] != integrals.n_coordinates:
        raise ValueError(f"basis must have shape ({integrals.n_coordinates}, m), got {basis.shape}")
    m = basis.shape[1]
    kb = max(m - 1, 0)
    aug = np.zeros((integrals.size, 1 + m))
    aug[0, 0] = 1.0
    aug[1:, 1:] = basis
    square = {
        name: AugmentedOperator.from_dense(getattr(integrals, name).project(aug), kb)
        for name in SQUARE
    }
    rows = {name: getattr(integrals, name) @ aug for name in ROWS}
    stiff = {
        name: BandMatrix.from_dense(getattr(integrals, name).project(basis), kb)
        for name in STIFFNESS
    }
    return ShapeIntegrals(elements=integrals.elements, basis=basis, **square, **rows, **stiff)
