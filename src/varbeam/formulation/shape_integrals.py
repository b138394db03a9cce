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

A reduced model replaces the elastic columns by a basis Phi (e = Phi eta); since
every term is bilinear in the augmented coordinates, the reduced integrals are
Phi~^T X Phi~ with Phi~ = blockdiag(1, Phi) and the equations keep their form
(:func:`project`).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING

import numpy as np

from .shape_functions import (
    DOFS_PER_NODE,
    element_augmented_dofs,
    element_shape,
    gauss_points,
)

__all__ = ["ShapeIntegrals", "project", "shape_integrals"]

J2 = np.array([[0.0, -1.0], [1.0, 0.0]])

if TYPE_CHECKING:
    pass

# dense for small meshes and reduced models, scipy.sparse.csr_array for large meshes
# (scipy.sparse is imported only when used: it costs 0.15 s at start-up)
Matrix = "np.ndarray | sp.csr_array"


@dataclass(frozen=True)
class ShapeIntegrals:
    """The constant matrices of one beam discretisation (full or reduced).

    Attributes are described in the module docstring. Square matrices have size
    ``size = 1 + n_coordinates``; index 0 is the rigid column (the coordinate that
    carries L itself), indices 1.. are the elastic coordinates (nodal coordinates
    for the full model, Craig-Bampton coordinates for a reduced one).
    ``basis`` maps the elastic coordinates to nodal ones (None: identity).
    """

    elements: int
    mass: Matrix
    gyroscopic: Matrix
    transport: Matrix
    transport_rot: Matrix
    transport2: Matrix
    transport2_rot: Matrix
    flux: Matrix
    flux_rot: Matrix
    mean: np.ndarray
    mean2: np.ndarray
    root_slope: np.ndarray
    tip: np.ndarray
    bending: Matrix
    axial: Matrix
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

    def nodal(self, eta: np.ndarray) -> np.ndarray:
        """Nodal elastic coordinates (m) of elastic coordinates ``eta`` (any leading axes)."""
        if self.basis is None:
            return np.asarray(eta)
        return np.asarray(eta) @ self.basis.T

    def dense(self) -> ShapeIntegrals:
        """The same integrals with every matrix stored dense."""
        changes = {
            f.name: getattr(self, f.name).toarray()
            for f in fields(self)
            if hasattr(getattr(self, f.name), "toarray")
        }
        return replace(self, **changes)


def shape_integrals(n: int, sparse: bool | None = None) -> ShapeIntegrals:
    """Compute the shape integrals of an n-element clamped-root beam.

    Parameters
    ----------
    n : int
        Number of equal elements, >= 1.
    sparse : bool, optional
        Store the square matrices as ``scipy.sparse.csr_array`` (default for n > 40)
        or dense.

    Returns
    -------
    ShapeIntegrals
        Exact integrals (Gauss-Legendre with 5 points per element integrates the
        polynomials of degree <= 8 that occur exactly).
    """
    if n < 1:
        raise ValueError(f"mesh.elements must be >= 1, got {n}")
    if sparse is None:
        sparse = n > 40
    size = 1 + DOFS_PER_NODE * n
    eta, weight = gauss_points(5)
    names = (
        "mass",
        "gyroscopic",
        "transport",
        "transport_rot",
        "flux",
        "flux_rot",
        "bending",
        "axial",
    )
    triplets: dict[str, tuple[list, list, list]] = {k: ([], [], []) for k in names}
    mean = np.zeros((2, size))
    for i in range(1, n + 1):
        N, dN, ddN = element_shape(n, i, eta)
        xi = (i - 1 + eta) / n
        w = weight / n  # d xi = d eta / n
        one_minus = 1.0 - xi
        JN = np.einsum("ab,pbc->pac", J2, N)
        JdN = np.einsum("ab,pbc->pac", J2, dN)
        local = {
            "mass": np.einsum("p,pai,paj->ij", w, N, N),
            "gyroscopic": np.einsum("p,pai,paj->ij", w, N, JN),
            "transport": np.einsum("p,pai,paj->ij", w * one_minus, N, dN),
            "transport_rot": np.einsum("p,pai,paj->ij", w * one_minus, N, JdN),
            "flux": np.einsum("p,pai,paj->ij", w * one_minus**2, dN, dN),
            "flux_rot": np.einsum("p,pai,paj->ij", w * one_minus**2, dN, JdN),
            "bending": np.einsum("p,pi,pj->ij", w, ddN[:, 1, :], ddN[:, 1, :]),
            "axial": np.einsum("p,pi,pj->ij", w, dN[:, 0, :], dN[:, 0, :]),
        }
        dofs = element_augmented_dofs(i)
        keep = np.nonzero(dofs >= 0)[0]
        gi, gj = np.meshgrid(dofs[keep], dofs[keep], indexing="ij")
        for name, mat in local.items():
            rows, cols, vals = triplets[name]
            rows.append(gi.ravel())
            cols.append(gj.ravel())
            vals.append(mat[np.ix_(keep, keep)].ravel())
        mean[:, dofs[keep]] += np.einsum("p,pac->ac", w, N)[:, keep]

    import scipy.sparse as sp

    def build(name: str) -> Matrix:
        rows, cols, vals = triplets[name]
        m = sp.coo_array(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
            shape=(size, size),
        ).tocsr()
        m.sum_duplicates()
        return m

    mats = {name: build(name) for name in names}
    # stiffness acts on elastic coordinates only; the rigid column has no strain
    for name in ("bending", "axial"):
        mats[name] = mats[name][1:, 1:].tocsr()

    # boundary values: N~'(0+) from element 1 at eta = 0, N~(1) from element n at eta = 1
    root_slope = np.zeros((2, size))
    _, dN0, _ = element_shape(n, 1, np.array([0.0]))
    d1 = element_augmented_dofs(1)
    k1 = d1 >= 0
    root_slope[:, d1[k1]] = dN0[0][:, k1]
    tip = np.zeros((2, size))
    N1, _, _ = element_shape(n, n, np.array([1.0]))
    dn = element_augmented_dofs(n)
    kn = dn >= 0
    tip[:, dn[kn]] = N1[0][:, kn]

    mats["transport2"] = (2.0 * mats["transport"] - mats["flux"]).tocsr()
    mats["transport2_rot"] = (2.0 * mats["transport_rot"] - mats["flux_rot"]).tocsr()
    mean2 = 2.0 * mean - root_slope

    integrals = ShapeIntegrals(
        elements=n,
        mean=mean,
        mean2=mean2,
        root_slope=root_slope,
        tip=tip,
        **mats,
    )
    return integrals if sparse else integrals.dense()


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
        Dense integrals of size 1 + m, with ``basis`` recorded. Projecting onto
        the identity basis reproduces the full model exactly.
    """
    if integrals.basis is not None:
        raise ValueError("project() takes the full (nodal) integrals")
    basis = np.asarray(basis, dtype=float)
    if basis.ndim != 2 or basis.shape[0] != integrals.n_coordinates:
        raise ValueError(f"basis must have shape ({integrals.n_coordinates}, m), got {basis.shape}")
    m = basis.shape[1]
    aug = np.zeros((integrals.size, 1 + m))
    aug[0, 0] = 1.0
    aug[1:, 1:] = basis

    def sq(x: Matrix) -> np.ndarray:
        return np.asarray(aug.T @ (x @ aug))

    def el(x: Matrix) -> np.ndarray:
        return np.asarray(basis.T @ (x @ basis))

    return ShapeIntegrals(
        elements=integrals.elements,
        mass=sq(integrals.mass),
        gyroscopic=sq(integrals.gyroscopic),
        transport=sq(integrals.transport),
        transport_rot=sq(integrals.transport_rot),
        transport2=sq(integrals.transport2),
        transport2_rot=sq(integrals.transport2_rot),
        flux=sq(integrals.flux),
        flux_rot=sq(integrals.flux_rot),
        mean=integrals.mean @ aug,
        mean2=integrals.mean2 @ aug,
        root_slope=integrals.root_slope @ aug,
        tip=integrals.tip @ aug,
        bending=el(integrals.bending),
        axial=el(integrals.axial),
        basis=basis,
    )
