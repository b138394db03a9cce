"""Divergence is caught at the first sample out of range, whatever the chunks (issue 14,
item 1).

The guard once ran at the end of wall-clock-sized chunks on the state there: the
Kane-Ryan-Banerjee spin-up kept results up to tip_w = -8.7e5 m and hub_torque = 1e14
N m before it stopped, at a time that changed with the machine's load; and a run
whose deflection grew beyond anything the linear model can describe finished
"complete".
"""

import numpy as np
import pytest
import tomli_w

from tests.helpers import scenario
from varbeam.integrate import integrate
from varbeam.run.simulation import (
    DISPLACEMENT_LIMIT,
    DivergenceGuard,
    build_system,
    make_stepper,
    output_times,
    simulate,
)
from varbeam.scenario import parse_scenario

# Kane, Ryan & Banerjee (1987): L = 10 m, EI = 1.4e4 N m^2, rho A = 1.2 kg/m, hub
# spun up from rest to 6 rad/s in 15 s. The linear floating-frame beam has no
# geometric stiffening: above its first bending frequency (3.8 rad/s) it softens
# without bound.
KRB = {
    "name": "krb-spin-up",
    "beam": {
        "length": 10.0,
        "density": 1000.0,
        "youngs_modulus": 7.0e10,
        "area": 1.2e-3,
        "second_moment": 2.0e-7,
        "strain": "linear",  # the quadratic strain keeps this spin-up bounded
    },
    "length_profile": {"kind": "constant_rate", "rate": 0.0},
    "support": {"kind": "hub", "angle": {"kind": "spin_up", "final_rate": 6.0, "duration": 15.0}},
    "mesh": {"elements": 10},
    "loads": {"gravity": [0.0, 0.0]},
    "solver": {"t_end": 20.0, "step": 1.0e-3},
    "output": {"interval": 0.01},
}


def largest_displacement(res) -> np.ndarray:
    """max(|u|, |w|) over the nodes (m), per sample."""
    q = res["generalized_coordinates"].values[:, 3:]
    return np.max(np.abs(np.concatenate([q[:, 0::3], q[:, 1::3]], axis=1)), axis=1)


def test_spin_up_stops_at_the_same_sample_whatever_the_chunks():
    sc = parse_scenario(tomli_w.dumps(KRB), "krb")
    system = build_system(sc).system
    times = output_times(sc, 20.0)
    stops = set()
    for chunk, wall in ((0.05, 0.1), (3.0, 0.1), (None, 1e-4), (None, 10.0)):
        raw = integrate(
            make_stepper(system, sc, 20.0),
            20.0,
            times,
            chunk=chunk,
            observers=[DivergenceGuard(system, 20.0, step=1e-3)],
            wall_chunk=wall,
        )
        assert not raw.complete
        stops.add((float(raw.time[-1]), raw.message))
    assert len(stops) == 1, stops
    res = simulate(sc)
    assert (float(res["time"].values[-1]), res.message) in stops
    message = res.message
    assert "left the model's range at t = 7.93 s" in message and "0.2 L" in message
    assert "results kept up to t = 7.92 s" in message
    # the cause from the run's own model: the linear strain's spin softening, at the
    # hub's rate then (3.343 rad/s of omega_1 = 3.798 rad/s: 77 % of the stiffness lost)
    assert "the hub turns at 3.343 rad/s against the first bending frequency 3.798" in message
    assert "= 77% of the bending stiffness" in message and "beam.strain = 'quadratic'" in message
    # everything kept is inside the limit (measured: 1.99 m, 313 N m; the old guard kept
    # -8.7e5 m and 1e14 N m)
    assert np.all(largest_displacement(res) <= DISPLACEMENT_LIMIT * 10.0)
    assert np.max(np.abs(res["tip_w"].values)) == pytest.approx(1.987, abs=1e-3)
    assert np.max(np.abs(res["hub_torque"].values)) < 400.0


def test_run_that_finished_complete_with_a_huge_deflection_is_stopped():
    """A 1000 m seed beam released horizontally: over 10 s it used to finish 'complete'
    with |tip_w| = 434 m; a node passes 0.2 L = 200 m at t = 6.4 s."""
    sc = scenario(
        "spaghetti",
        beam={"length": 1000.0},
        length_profile={"rate": 0.0},
        initial={"theta": 0.0},
        solver={"t_end": 10.0, "step": 1e-2},
        output={"interval": 0.1, "snapshots": []},
    )
    res = simulate(sc)
    assert not res.complete
    assert "left the model's range at t = 6.4 s" in res.message
    # the quantity, its value and its limit, then the cause from the run's own model
    assert "elastic displacement 208 m, more than the limit 0.2 L = 200 m" in res.message
    assert "small-deformation range of the linear-strain beam" in res.message
    assert "statically unstable at L = 1000 m; use beam.strain = 'quadratic'" in res.message
    assert np.all(largest_displacement(res) <= DISPLACEMENT_LIMIT * 1000.0)
    assert float(res["time"].values[-1]) == pytest.approx(6.3)


def test_energy_beyond_what_the_problem_can_put_in_stops_the_run():
    """The check also refuses a sample whose kinetic energy exceeds 100 times the
    energy scale, and a non-finite one, naming the first such sample."""
    system = build_system(scenario("spaghetti")).system
    guard = DivergenceGuard(system, 1.0)
    q, v = system.initial_state()
    a, lam = np.zeros_like(q), np.zeros(system.n_multipliers)
    fast = v.copy()
    fast[2] = 1e3  # 1000 rad/s at L = 1.001 m: rho A L^3 omega^2 / 6 = 9.45e5 J
    nan = q.copy()
    nan[4] = np.nan
    samples = [(q, v, a, lam), (q, fast, a, lam), (nan, v, a, lam)]
    found = guard.check(np.array([0.0, 0.01, 0.02]), samples)
    assert found is not None and found[0] == 1
    assert "at t = 0.01 s: kinetic plus strain energy 9.45e+05 J" in found[1]
    limit = f"{guard.energy_limit:.3g} J ({guard.factor:g} times the {guard.energy_scale:.3g} J"
    assert f"more than the limit {limit}" in found[1]
    assert guard.check(np.array([0.0, 0.02]), [samples[0], samples[2]])[0] == 1
    assert guard.check(np.array([0.0]), samples[:1]) is None
