"""Newton at the rounding floor of a fine mesh, and the refinement of its solves.

A fine mesh's residual cannot be computed to better than the rounding of its
stiffness terms, and the increment that noise makes grows like n^4 h^2: a fixed
increment tolerance then cannot be met (the seed beam at 10,000 elements failed
after 12 halvings). Newton stops at a state whose residual is at its rounding floor
(docs/formulation.md, "The Newton test").
"""

import numpy as np
import pytest

from tests.helpers import scenario
from varbeam.assembly.solve import iteration_product, refine_solution, solve_again
from varbeam.assembly.system import evaluate_time, solve_iteration, system_residual, system_tangent
from varbeam.run.simulation import build_system, make_stepper


def _seed(elements: int, **solver):
    sc = scenario(
        "spaghetti",
        mesh={"elements": elements},
        solver={"t_end": 0.01, **solver},
        output={"snapshots": [0.0]},
    )
    return sc, build_system(sc).system


def _ten_steps(sc, system):
    stepper = make_stepper(system, sc, 0.01)
    stepper.advance(0.01, 0.01, np.zeros(0))
    return stepper


def test_an_unreachable_increment_tolerance_stops_at_the_rounding_floor():
    """newton_tol = 1e-30 is below any increment float64 can resolve: the old test
    (increments stalled below 100 newton_tol) failed every step; at the floor the
    state is the one the default tolerance gives, within that tolerance (3e-12
    measured, in theta)."""
    sc, system = _seed(200)
    tight = _ten_steps(_seed(200, newton_tol=1e-30)[0], system)
    default = _ten_steps(sc, system)
    assert tight.stats.steps == 10 and tight.stats.rejected_steps == 0
    # a few iterations more a step than newton_tol = 1e-10 needs, never max_newton
    assert tight.stats.newton_iterations <= 10 * 8
    scale = 1.0 + np.abs(default.q)
    assert np.max(np.abs(tight.q - default.q) / scale) < 1e-10


def test_default_tolerance_is_unchanged_on_a_coarse_mesh():
    """On the paper's mesh the increments reach newton_tol long before the floor: the
    floor test never runs (no extra residual evaluation a step)."""
    sc, system = _seed(5)
    stepper = _ten_steps(sc, system)
    s = stepper.stats
    assert s.rejected_steps == 0
    assert s.residual_evaluations == s.jacobian_evaluations  # no perturbed residual


@pytest.mark.parametrize(
    "name, changes", [("spaghetti", {"mesh.elements": 30}), ("spaghetti-cms", {})]
)
def test_refinement_solves_the_iteration_matrix_to_round_off(name, changes):
    """The refined solution of the bordered (full) and dense (reduced) iteration
    matrix leaves a residual at round-off, and keeps the right-hand side."""
    from varbeam.scenario import load_scenario, modified

    sc = modified(load_scenario(name), {**changes, "solver.t_end": 0.01, "output.snapshots": [0]})
    system = build_system(sc).system
    stepper = make_stepper(system, sc, 0.01)
    cs, ws = system.compiled, stepper._ws
    evaluate_time(cs.length, cs.support, 0.0, ws.td)
    system_residual(cs.parts, 0.0, ws.td, stepper.q, stepper.v, stepper.a, ws.forces)
    system_tangent(
        cs.parts, 0.0, ws.td, stepper.q, stepper.v, stepper.a, 1e-7, 1e-3, 1.0, ws.forces
    )
    b = np.random.default_rng(1).standard_normal(ws.rhs.size)
    ws.rhs[:] = b
    solve_iteration(cs.layout, ws)
    plain = ws.sol.copy()
    # the same factors solve another right-hand side as a new factorisation does
    ws.rhs[:] = 2.0 * b
    solve_again(cs.layout, ws)
    np.testing.assert_allclose(ws.sol, 2.0 * plain, rtol=1e-12, atol=1e-14 * np.abs(plain).max())
    ws.rhs[:] = b
    solve_iteration(cs.layout, ws)
    sweeps = refine_solution(cs.layout, ws, 5, 1e-3)
    assert 1 <= sweeps <= 5 and np.array_equal(ws.rhs, b)
    product = np.zeros_like(b)
    iteration_product(cs.layout, ws, ws.sol.copy(), product)
    assert np.max(np.abs(product - b)) < 1e-11 * np.max(np.abs(b))


@pytest.mark.slow
@pytest.mark.parametrize("elements", [10000, 20000])
def test_the_seed_beam_at_the_finest_meshes_takes_its_ten_steps(elements):
    """Issue 23: at 10,000 elements 10 steps of 1e-3 s failed after 12 halvings; at
    20,000 the linear solve is off by 58 % in the frame angle and Newton converged at
    that rate (52 steps for 10). Now: 10 steps, none rejected."""
    sc, system = _seed(elements)
    stepper = _ten_steps(sc, system)
    assert stepper.stats.steps == 10 and stepper.stats.rejected_steps == 0
    assert stepper.stats.newton_iterations <= 10 * 8
