"""The static start: the elastic coordinates in equilibrium at t = 0 (Newton)."""

from __future__ import annotations

import numpy as np

__all__ = ["DENSE_STATICS_LIMIT", "static_elastic_state"]

#: Above this many coordinates the Newton solves use the sparse Jacobian: the dense
#: one grows as n^2 (32 MB at 2,000 coordinates, 27 GiB at 20,000 elements), and
#: below it the dense solve is kept so that the static starts stay bit for bit.
DENSE_STATICS_LIMIT = 2000
#: Newton iterations of the static start.
NEWTON_ITERATIONS = 50


def static_elastic_state(system, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """q with the elastic coordinates in equilibrium at t = 0, given the rigid state.

    Solves F(0, q, v, a) + C_q^T lambda = 0 with the elastic accelerations zero,
    the prescribed ones b''(0), for the elastic coordinates e and the accelerations
    of the free frame and payload angles (Newton on the free rows, with dF/dq and
    dF/da). The frame angle, the payload angle, the support and every velocity are
    kept: the beam is deformed by gravity, the payload, the tip load and the inertia
    of the initial rigid motion (the pendulum's own angular acceleration, a hub's,
    the centrifugal load of an initial rate), so that it starts with no elastic
    vibration. For a beam held at rest (a hub) it is the static deflection.
    """
    q = np.array(q, dtype=float)
    v = np.asarray(v, dtype=float)
    e = system.coordinates.indices("beam.e")
    free = system.free
    rigid = np.setdiff1d(free, e)
    a = np.zeros(system.n_coordinates)
    a[system.prescribed] = system.prescribed_motion(0.0)[2]
    scale = max(system.model.length.value(0.0), 1.0)
    previous = np.inf
    sparse = system.n_coordinates > DENSE_STATICS_LIMIT
    for _ in range(NEWTON_ITERATIONS):
        f = system.forces(0.0, q, v, a, jacobian=True, sparse=sparse)
        if sparse:
            from scipy.sparse import hstack
            from scipy.sparse.linalg import spsolve

            jac = hstack([f.dq[free][:, e], f.da[free][:, rigid]], format="csc")
            step = spsolve(jac, -f.residual[free])
        else:
            jac = np.hstack([f.dq[np.ix_(free, e)], f.da[np.ix_(free, rigid)]])
            step = np.linalg.solve(jac, -f.residual[free])
        q[e] += step[: e.size]
        a[rigid] += step[e.size :]
        size = float(np.max(np.abs(step[: e.size]), initial=0.0))
        if size <= 1e-13 * scale:
            return q
        # the round-off floor of the solve rises with the mesh's conditioning
        # (condition number ~1e10 at 200 elements): a step that stopped shrinking
        # quadratically, far below the deflection, has converged
        if size > 0.5 * previous and size <= 1e-8 * max(scale, float(np.max(np.abs(q[e])))):
            return q
        previous = size
    raise ValueError(
        f"initial.state = 'static': no equilibrium found in {NEWTON_ITERATIONS} Newton "
        "iterations (on a very fine mesh the static solves lose their digits: use fewer "
        "mesh.elements, or initial.state = 'undeformed')"
    )
