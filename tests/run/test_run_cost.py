"""The cost estimate before a run: measured on its first steps, refused past solver.max_wall."""

import warnings

import numpy as np
import pytest

from tests.helpers import scenario
from varbeam.run import cost as run_cost
from varbeam.run.cost import RunCost, check_run_cost, estimate_run_cost
from varbeam.run.simulation import build_system, make_stepper, simulate
from varbeam.scenario import ScenarioError


def _stepper(sc):
    return make_stepper(build_system(sc).system, sc, sc.solver.t_end)


def test_the_probe_leaves_the_run_bit_identical():
    """The probe's steps are undone: the run after an estimate is the run without one."""
    sc = scenario("spaghetti", solver={"t_end": 0.2})
    times = np.linspace(0.0, 0.2, 21)
    plain = _stepper(sc)
    estimated = _stepper(sc)
    cost = estimate_run_cost(estimated, sc, 0.2)
    assert cost is not None and cost.seconds > 0.0 and cost.steps == pytest.approx(200)
    assert estimated.t == 0.0 and estimated.stats == plain.stats
    a = plain.advance(0.2, 0.2, times)
    b = estimated.advance(0.2, 0.2, times)
    for sample, other in zip(a, b, strict=True):
        assert all(np.array_equal(x, y) for x, y in zip(sample, other, strict=True))
    assert estimated.stats == plain.stats


def test_a_run_estimated_past_max_wall_is_refused_in_one_line():
    sc = scenario("spaghetti", solver={"max_wall": 1e-6})
    with pytest.raises(ScenarioError) as info:
        simulate(sc)
    text = str(info.value)
    assert "\n" not in text
    assert text.startswith("the run would take about ") and "a step" in text
    assert "more than solver.max_wall = 1e-06 s" in text
    assert "solver.max_wall = " in text and "--max-wall" in text  # how to allow it


def test_a_long_estimate_is_said_before_the_run(monkeypatch):
    monkeypatch.setattr(run_cost, "ESTIMATE_SHOWN", 0.0)
    sc = scenario("spaghetti", solver={"t_end": 0.1})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        simulate(sc, series=["tip_x"])
    said = [str(w.message) for w in caught if "the run will take" in str(w.message)]
    assert len(said) == 1 and "about" in said[0] and "100 steps at" in said[0]


def test_adaptive_steps_give_a_lower_bound_and_radau_none():
    sc = scenario("spaghetti", solver={"t_end": 1.0, "adaptive": True, "max_step": 0.01})
    cost = estimate_run_cost(_stepper(sc), sc, 1.0)
    assert cost.lower_bound and cost.steps == pytest.approx(100)
    assert cost.describe().startswith("at least ")
    radau = scenario("spaghetti", solver={"t_end": 0.1, "method": "radau", "step": 1e-3})
    assert check_run_cost(_stepper(radau), radau, 0.1) is None


def test_durations_read_as_people_write_them():
    cost = RunCost(seconds=3 * 3600.0, steps=18000.0, per_step=0.6)
    said = "about 3 h (18,000 steps at 600 ms a step, measured on its first steps)"
    assert cost.describe() == said
    assert run_cost._duration(45.0) == "45 s" and run_cost._duration(150.0) == "2.5 min"
    assert run_cost._duration(3.0 * 86400.0) == "3 days"
    assert run_cost._round_up(100.0) == "150" and run_cost._round_up(7000.0) == "11000"


@pytest.mark.slow
def test_the_hoist_at_the_finest_mesh_is_refused_not_left_to_hang():
    """Issue 23: crane-hoist at 20,000 elements passed validate, then needed 96 s for
    4 ms (about 53 h). Its Newton still halves every step there: the estimate says
    days and the run is refused before it starts. (Started undeformed, as crane-hoist
    was then: its static start's Newton does not converge at 20,000 elements, where the
    stiffness's conditioning ~n^4 leaves the static solves without a correct digit,
    and is refused in one line, tests/assembly/test_statics.py.)"""
    sc = scenario("crane-hoist", mesh={"elements": 20000}, initial={"state": "undeformed"})
    with pytest.raises(ScenarioError, match=r"the run would take about .* more than solver"):
        simulate(sc)
