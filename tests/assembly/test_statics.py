"""The static start on fine meshes: the sparse Jacobian and its Newton solves."""

import numpy as np

from tests.helpers import scenario
from varbeam.assembly import statics
from varbeam.assembly.solve import dense_jacobian, sparse_jacobian
from varbeam.assembly.system import system_tangent
from varbeam.run.simulation import build_system


def _crane(elements: int):
    sc = scenario("crane-hoist", mesh={"elements": elements}, solver={"t_end": 0.01},
                  output={"snapshots": [0.0]})  # fmt: skip
    return build_system(sc).system


def test_the_sparse_jacobian_holds_the_dense_ones_entries():
    system = _crane(12)
    q, v = system.initial_state()
    a = np.zeros_like(q)
    system.forces(0.0, q, v, a)  # fills the time data and the kernels' scratch
    cs, ws = system.compiled, system._ws
    system_tangent(cs.parts, 0.0, ws.td, q, v, a, 1.0, 0.3, 0.1, ws.forces)
    dense = dense_jacobian(cs, ws)
    assert np.count_nonzero(dense) > 3 * system.n_coordinates  # the band and the border
    assert np.array_equal(sparse_jacobian(cs, ws).toarray(), dense)


def test_the_sparse_static_start_is_the_dense_one(monkeypatch):
    """The payload hanging on the stretched wire, solved with dense and with sparse
    factors: the same equilibrium to the Newton tolerance (1e-13 of the length, the
    stretch being ~1e-4 m)."""
    system = _crane(40)
    q, v = system.initial_state()
    e = system.coordinates.indices("beam.e")
    q[e] = 0.0  # undeformed: both solves start from the unstretched wire
    monkeypatch.setattr(statics, "DENSE_STATICS_LIMIT", 0)
    sparse_q = statics.static_elastic_state(system, q, v)
    monkeypatch.setattr(statics, "DENSE_STATICS_LIMIT", 10**9)
    dense_q = statics.static_elastic_state(system, q, v)
    assert np.max(np.abs(dense_q[e])) > 1e-5  # the start is deformed
    np.testing.assert_allclose(sparse_q, dense_q, rtol=0, atol=1e-11)


def test_a_static_start_without_equilibrium_is_refused_in_one_line(monkeypatch):
    """Where Newton cannot reach the equilibrium (here: one iteration allowed, as at
    20,000 elements, where the solves have no correct digit) the start is refused
    with one line naming the setting, not left half-solved."""
    import pytest

    system = _crane(40)
    q, v = system.initial_state()
    q[system.coordinates.indices("beam.e")] = 0.0
    monkeypatch.setattr(statics, "NEWTON_ITERATIONS", 1)
    with pytest.raises(ValueError, match=r"^initial.state = 'static': no equilibrium") as info:
        statics.static_elastic_state(system, q, v)
    assert "\n" not in str(info.value)
