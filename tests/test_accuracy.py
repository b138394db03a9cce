"""Error estimates against true errors, and runs to a tolerance.

True errors are differences from much finer runs of the same scenario: the time
step's with h / 8 on the same mesh, the mesh's with 8 n elements at the same step,
the total's with h / 8 and 4 n (a reduced model's against the full model). Measured
ratios estimate / true (time step, mesh, total) of the tip position:

    spaghetti        0.87  1.40  1.75    reverse-spaghetti  1.25  1.29  1.41
    horizontal, V>0  0.67  1.34  3.50    horizontal, V<0    1.31  1.16  1.38
    spaghetti-cms    1.08  1.23  0.84    crane-payload      1.70  1.41  1.49
    spin-up          1.00  1.01  1.07

(theta and the tip deflection alike). The one total beyond a factor of 3 is the
horizontal release paid out: there the time step's and the mesh's errors (each
2.2e-4 m, each estimated within a factor 1.5) cancel to 5.5e-5 m; the signed sum of
the estimated series catches most of the cancellation, not all of it (an
over-estimate).
"""

import pytest

from varbeam import modified
from varbeam.accuracy import _difference, simulate_to_tolerance
from varbeam.scenario import ScenarioError, load_scenario, parse_scenario
from varbeam.simulation import simulate

CASES = {
    "spaghetti": ("spaghetti", {}),
    "reverse-spaghetti": ("reverse-spaghetti", {}),
    "horizontal-paid-out": ("spaghetti", {"initial.theta": 0.0}),
    "horizontal-retracted": ("reverse-spaghetti", {"initial.theta": 0.0}),
    "spaghetti-cms": ("spaghetti-cms", {}),
    "crane-payload": ("crane-payload", {}),
    "spin-up": ("spin-up", {}),
}
#: Cases whose sources cancel in the total (see the module docstring): bound above only.
CANCELLING = {"horizontal-paid-out": 4.0}


def case(name: str):
    base, changes = CASES[name]
    return modified(load_scenario(base), {**changes, "output.snapshots": []})


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_estimates_are_within_a_factor_3_of_the_true_errors(name):
    sc = case(name)
    main = simulate(sc, error_estimate=True)
    h, n = sc.solver.step, sc.mesh.elements
    finer_step = simulate(modified(sc, {"solver.step": h / 8}))
    finer_mesh = simulate(modified(sc, {"mesh.elements": 8 * n}))
    finer = simulate(
        modified(sc, {"solver.step": h / 8, "mesh.elements": 4 * n, "reduction.method": "none"})
    )
    outputs = ["tip_position", "tip_w"] + ([] if name == "spin-up" else ["theta"])
    for out in outputs:
        time_step, mesh, modes, total = main.dataset[f"error_{out}"].values
        assert main.dataset[f"error_{out}"].attrs["units"] in ("m", "rad")
        for estimate, reference in (
            (time_step, finer_step),
            (mesh, finer_mesh),
            (total, finer),
        ):
            true = _difference(main, reference, out)
            ratio = estimate / true
            high = CANCELLING.get(name, 3.0) if reference is finer else 3.0
            assert 1.0 / 3.0 <= ratio <= high, (out, estimate, true)
        if sc.reduction.method == "none":
            assert modes == 0.0
        else:
            assert modes > 10 * time_step  # one bending mode: the truncation dominates
    assert "estimated error: tip position" in main.dataset.attrs["error_estimate"]


@pytest.mark.slow
@pytest.mark.parametrize(
    "name", ["spaghetti", "reverse-spaghetti", "horizontal-paid-out", "spaghetti-cms"]
)
def test_a_tolerance_is_met(name):
    """1 mm on the tip position (theta to 1 mm / L_max): the achieved error against a
    converged full run (n = 40, h = 1.25e-4 s; its own error is below 2e-5 m) is below
    it. The reduced model's tolerance also chooses its modes."""
    tol = 1e-3
    sc = modified(case(name), {"solver.tolerance": tol})
    result, report = simulate_to_tolerance(sc)
    assert report.met and result.complete
    assert result.dataset.attrs["tolerance_met"] == 1
    if sc.reduction.method != "none":
        assert report.rounds[-1]["modes"] > sc.reduction.bending_modes  # 1 mode is too few
    reference = simulate(
        modified(
            case(name),
            {"mesh.elements": 40, "solver.step": 1.25e-4, "reduction.method": "none"},
        )
    )
    achieved = _difference(result, reference, "tip_position")
    assert achieved < tol
    # the estimate is not an under-estimate by more than a factor 3
    assert result.dataset["error_tip_position"].values[3] >= achieved / 3.0


def test_tolerance_refusals():
    with pytest.raises(ScenarioError, match="below what the solver"):
        simulate(modified(case("spaghetti"), {"solver.tolerance": 1e-12}))
    # above the round-off floor, but the pilot's error constants predict millions of
    # steps on thousands of elements: refused after the pilot, before the sized run
    with pytest.raises(ScenarioError, match=r"would need about .* steps with \d+ elements"):
        simulate(modified(case("spaghetti"), {"solver.tolerance": 3e-9}))
    text = (
        "[beam]\nlength = 1.0\ndensity = 2000.0\nyoungs_modulus = 2.0e8\nradius = 0.03\n"
        "[solver]\ntolerance = 1e-4\n"
    )
    for extra, message in (
        ("step = 2e-3\n", "chooses solver.step"),
        ("adaptive = true\n", "not used with"),
    ):
        with pytest.raises(ScenarioError, match=message):
            parse_scenario(text + extra, "t")
    with pytest.raises(ScenarioError, match=r"chooses mesh\.elements"):
        parse_scenario(text + "[mesh]\nelements = 8\n", "t")
    with pytest.raises(ScenarioError, match="fixed generalized-alpha steps"):
        simulate(modified(case("spaghetti"), {"solver.adaptive": True}), error_estimate=True)


def test_an_interrupted_run_stops_a_sequence_of_runs():
    """Ctrl-C in one of the runs of a tolerance or an estimate stops them all: a
    single run returns what it computed (marked interrupted), the sequence re-raises."""
    from varbeam.accuracy import _not_interrupted

    result = simulate(modified(case("spaghetti"), {"solver.t_end": 0.05}))
    assert _not_interrupted(result) is result
    result.dataset.attrs["stop_reason"] = "interrupted at t = 0.02 s"
    with pytest.raises(KeyboardInterrupt):
        _not_interrupted(result)
