"""What every component kernel shares: the workspace and the time-data layout.

The Jacobian of the equations is stored *bordered*: the elastic coordinates of the
beam (``beam.e``) form a band block, every other coordinate (``frame.R``,
``frame.theta``, ``tip.phi``, ...) is a *border* coordinate; ``border`` lists their
q indices and ``border_position[q]`` gives the position of q index ``q`` in it
(-1 for elastic coordinates).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "N_BEAM_VECTORS",
    "TD_L",
    "TD_LD",
    "TD_LDD",
    "TD_SUPPORT",
    "ForceScratch",
    "Workspace",
]

# time data: L, dL/dt, d2L/dt2, then the prescribed values b, rates, accelerations
TD_L, TD_LD, TD_LDD, TD_SUPPORT = 0, 1, 2, 3

#: Rows of the beam's scratch vectors (coefficient and product vectors).
N_BEAM_VECTORS = 15


class ForceScratch(NamedTuple):
    """What the component kernels write: F, its bordered tangent and their scratch.

    Kept apart from the solver's arrays so that a kernel call passes only these (a
    NamedTuple argument is passed array by array).
    """

    res: np.ndarray  # (nq,) residual F
    jee: np.ndarray  # (ne, 2 kb + 1) combined Jacobian, elastic block (band)
    jeb: np.ndarray  # (ne, nb) elastic rows, border columns
    jbe: np.ndarray  # (nb, ne) border rows, elastic columns
    jbb: np.ndarray  # (nb, nb) border rows, border columns
    beam_vec: np.ndarray  # (N_BEAM_VECTORS, m) beam coefficient vectors
    beam_scal: np.ndarray  # (6,) beam scalars handed from residual to tangent
    tip_d: np.ndarray  # (2, ntip) tip force derivative at the tip's elastic columns
    tip_b: np.ndarray  # (2, nb) tip force derivative at the border columns
    tip_scal: np.ndarray  # (8,) tip force and position (post-processing reads them)


class Workspace(NamedTuple):
    """Preallocated scratch arrays of the kernels of one system (kernels allocate nothing)."""

    td: np.ndarray  # (3 + 3 nc,) time data
    forces: ForceScratch
    lu: np.ndarray  # (ne, 2 kb + 1) banded LU factors
    z: np.ndarray  # (ne, nb + 1) B^-1 [Jeb, r_e]
    ecc: np.ndarray  # (nbt, nbt) border block with the constraint rows
    schur: np.ndarray  # (nbt, nbt) Schur complement, then its LU factors
    piv: np.ndarray  # (nq + nc,) pivots of the LU of the border or of the dense matrix
    dense: np.ndarray  # (nq - nc, nq - nc) iteration matrix of the free coordinates (reduced)
    rhs: np.ndarray  # (nq + nc,) right-hand side, q order then multipliers
    xs: np.ndarray  # (nq + nc,) right-hand side / solution in bordered order
    sol: np.ndarray  # (nq + nc,) solution in q order then multipliers
    refine: np.ndarray  # (3, nq + nc) iterative refinement: solution, right-hand side, product
