"""Full against reduced (the paper's Fig. 4 and Table 2): accuracy improves with modes."""

import numpy as np
import pytest

from tests.helpers import scenario
from varbeam.comparison import compare, comparison_table


@pytest.mark.parametrize("base", ["spaghetti", "reverse-spaghetti"])
def test_error_against_the_full_model_decreases_as_modes_are_added(base):
    rows = comparison_table(compare(scenario(base), modes=[1, 2, 4, 10]))
    assert [r.model for r in rows] == ["full", "cms-1-0", "cms-2-0", "cms-4-0", "cms-10-0"]
    assert [r.degrees_of_freedom for r in rows] == [18, 4, 5, 7, 13]
    errors = [r.max_tip_x_difference_m for r in rows[1:]]
    print(f"\n{base}: max |tip X - full| for 1, 2, 4, 10 bending modes: {errors}")
    assert np.all(np.diff(errors) < 0)
    assert errors[0] < 5e-3  # one mode (the paper's DOF.1) is already within 5 mm
    # all bending modes, no axial mode: only the axial flexibility is missing
    assert errors[-1] < 1e-3
    thetas = [r.max_theta_difference_rad for r in rows[1:]]
    assert thetas[-1] < thetas[0]


def test_all_modes_reproduce_the_full_model():
    for base, tip in (("spaghetti", {}), ("reverse-spaghetti", {}), ("crane-payload", {})):
        sc = scenario(base, solver={"t_end": 1.0}, **tip)
        n_axial = 4 if base == "crane-payload" else 5
        n_bend = 9 if base == "crane-payload" else 10
        results = compare(sc, modes=[n_bend], axial_modes=n_axial)
        full, red = results[0][1].dataset, results[1][1].dataset
        for name in ("tip_x", "theta", "pin_force_y", "root_moment", "energy_strain"):
            scale = np.max(np.abs(full[name].values)) + 1e-30
            assert np.max(np.abs(full[name].values - red[name].values)) < 1e-9 * scale, name


def test_reduced_model_reports_its_mode_frequencies_at_the_current_length():
    """Fixed-interface frequencies at L(t): bending ~ 1/L^2, axial ~ 1/L (clamped-free)."""
    from tests.helpers import paper_beam
    from varbeam.simulation import simulate, with_modes

    res = simulate(with_modes(scenario("reverse-spaghetti", mesh={"elements": 20}), 2, 1))
    freq = res["mode_frequency"].values
    length = res["length"].values
    beam = paper_beam()
    for k, row in enumerate(freq[::100]):
        L = length[::100][k]
        assert row[0] == pytest.approx(beam.cantilever_bending_frequency(L, 1), rel=1e-6)
        assert row[1] == pytest.approx(beam.cantilever_bending_frequency(L, 2), rel=1e-4)
        assert row[2] == pytest.approx(beam.cantilever_axial_frequency(L, 1), rel=2e-3)
    assert freq[-1, 0] == pytest.approx(4.0 * freq[0, 0])  # L halves: four times the frequency
