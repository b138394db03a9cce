"""A physical start: ``[initial] state = "static"`` (issue 14, item 3)."""

import numpy as np
import pytest

from tests.helpers import paper_beam, scenario
from varbeam.run.simulation import simulate


def ringing(res) -> float:
    """Standard deviation (N) of |pin force| about a degree-6 polynomial fit."""
    t = res["time"].values
    force = np.hypot(res["pin_force_x"].values, res["pin_force_y"].values)
    return float(np.std(force - np.polyval(np.polyfit(t, force, 6), t)))


def test_static_start_removes_the_pin_force_ringing_of_the_retracted_pendulum():
    """Started straight, the released pendulum's beam rings at its pinned-free mode
    (72 rad/s at 1 m, rising as it is pulled in) and the pin force with it: std 30 N
    about the smooth swing over the first 0.5 s (peaks 50 N). Started in equilibrium of
    gravity and of its own initial angular acceleration it does not: 0.02 N."""
    common = dict(solver={"t_end": 0.5}, output={"interval": 1e-3, "snapshots": []})
    straight = simulate(scenario("reverse-spaghetti", **common))
    static = simulate(scenario("reverse-spaghetti", initial={"state": "static"}, **common))
    before, after = ringing(straight), ringing(static)
    print(f"\npin force ringing: undeformed {before:.3g} N, static {after:.3g} N")
    assert before > 20.0
    assert after < 0.05
    # the same swing: theta differs by the straight start's vibration (measured 2.2e-3 rad)
    assert np.max(np.abs(static["theta"].values - straight["theta"].values)) < 5e-3


def test_held_cantilever_started_static_has_its_static_deflection_from_the_start():
    """Hub at theta = 0 at rest, gravity: tip w = -q L^4 / 8 EI at every sample (the
    cubic Hermite elements are nodally exact for a uniform load), to 1e-8."""
    sc = scenario(
        "spaghetti",
        support={"kind": "hub", "angle": {"kind": "constant_rate", "rate": 0.0}},
        length_profile={"rate": 0.0},
        initial={"theta": 0.0, "state": "static"},  # theta: the hub's (0)
        solver={"t_end": 0.5},
    )
    res = simulate(sc)
    beam = paper_beam()
    exact = -beam.mass_per_length * 9.81 / (8.0 * beam.bending_stiffness)
    assert exact == pytest.approx(-0.0545, abs=1e-4)
    assert np.max(np.abs(res["tip_w"].values / exact - 1.0)) < 1e-8


def test_static_start_keeps_the_initial_rates_and_angles():
    sc = scenario("crane-payload", initial={"state": "static", "theta_rate": 0.5})
    res = simulate(
        scenario(
            "crane-payload", initial={"state": "static", "theta_rate": 0.5}, solver={"t_end": 0.01}
        )
    )
    assert res["theta"].values[0] == pytest.approx(sc.initial.theta, abs=0.0)
    assert res["theta_rate"].values[0] == pytest.approx(0.5, abs=0.0)
    assert res["tip_body_angle"].values[0] == pytest.approx(sc.tip_body.angle, abs=0.0)
    assert abs(res["tip_w"].values[0]) > 1e-4  # deformed from the start


@pytest.mark.slow
def test_static_start_converges_on_a_fine_mesh():
    """The Newton solve of the static start stops at the round-off floor of its solve,
    which rises with the mesh's conditioning (1e10 at 200 elements): it used to wander
    there and report no equilibrium."""
    from varbeam import modified
    from varbeam.run.simulation import simulate
    from varbeam.scenario import load_scenario

    sc = modified(
        load_scenario("spaghetti"),
        {
            "mesh.elements": 200,
            "initial.state": "static",
            "solver.t_end": 0.02,
            "output.snapshots": [0.0],
        },
    )
    assert simulate(sc).complete


@pytest.mark.parametrize(
    ("name", "static_load", "before"),
    [
        # (200 kg + 3.08 kg wire) g cos(10 deg): the along-rope load of a pendulum released
        # from rest at 10 degrees (the centripetal part is zero at rest)
        (
            "crane-hoist",
            (200.0 + 7850.0 * np.pi * 0.005**2 * 5.0) * 9.81 * np.cos(np.radians(10.0)),
            900.0,
        ),
        # (20 kg + 3.55 kg rod) g, hanging straight under a trolley at rest
        ("crane-trolley", (20.0 + 7850.0 * np.pi * 0.012**2 * 1.0) * 9.81, 100.0),
    ],
)
def test_built_in_cranes_start_at_their_static_load(name, static_load, before):
    """The built-in cranes start static: the pin force at t = 0 is the static load to
    1e-3 (measured 1.4e-4 and 6e-6: the elastic wire against the rigid rod's formula) and
    does not ring (std about its smooth trend over 1 s: 0.36 N and 0.011 N). Started
    undeformed, as before, it starts at 1.7 N and 2.0 N and rings (std 945 N and 115 N;
    peaks 3,638 N against 1,962 N, and 0 to 441 N), and the run says so beforehand (a
    payload heavier than the beam)."""
    from varbeam.scenario import load_scenario

    common = dict(solver={"t_end": 1.0}, output={"snapshots": []})
    assert load_scenario(name).initial.state == "static"
    static = simulate(scenario(name, **common))
    force = np.hypot(static["pin_force_x"].values, static["pin_force_y"].values)
    assert force[0] == pytest.approx(static_load, rel=1e-3)
    assert ringing(static) < 1e-3 * static_load
    with pytest.warns(UserWarning, match=r"initial.state = 'undeformed' with a .* will ring"):
        straight = simulate(scenario(name, initial={"state": "undeformed"}, **common))
    start = np.hypot(straight["pin_force_x"].values[0], straight["pin_force_y"].values[0])
    assert start < 0.01 * static_load and ringing(straight) > before
