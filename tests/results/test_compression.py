"""Compression beyond buckling: the floating-frame beam cannot go slack (issue 23, item 6)."""

import math
import warnings

import numpy as np
import pytest

from tests.helpers import scenario
from varbeam.results.checks import buckling_load, compression_warning, effective_length_factor
from varbeam.run.simulation import build_system, simulate


def run(sc):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = simulate(sc)
    return res, [str(w.message) for w in caught]


def test_euler_load_of_the_supports():
    """P_cr = pi^2 EI / (K L)^2: K = 1 on a pin (the frame's rotation is the pendulum, the
    lowest elastic mode the pinned-pinned sine), K = 2 on a hub (clamped-free). The
    10 mm steel wire of crane-hoist: EI = 103.1 N m^2, 40.7 N at 5 m on its pin."""
    pin = build_system(scenario("crane-hoist")).system
    hub = build_system(
        scenario(
            "crane-hoist",
            support={"kind": "hub", "angle": {"kind": "constant_rate", "rate": 0.0}},
            initial={"theta": 0.0},
        )
    ).system
    ei = 2.1e11 * math.pi * 0.005**4 / 4.0
    assert effective_length_factor(pin) == 1.0 and effective_length_factor(hub) == 2.0
    assert buckling_load(pin, 5.0) == pytest.approx(math.pi**2 * ei / 25.0, rel=1e-12)
    assert buckling_load(pin, 5.0) == pytest.approx(40.7, abs=0.05)
    assert buckling_load(hub, 5.0) == pytest.approx(buckling_load(pin, 10.0), rel=1e-12)


def test_a_reeled_in_tether_in_compression_warns_once_with_time_and_station():
    """crane-hoist reeled in from 5 m to 1 m in 1 s instead of 8: the reel-in decelerates
    at up to 23 m/s^2, more than g, so the hook would fly up and the wire go slack; the
    model pushes it instead (the root element reaches -520 N at 0.61 s against a
    buckling load of 210 N at L = 2.2 m; -2,050 N at 0.86 s). One warning, with the time,
    the station and the load, also in the result's attributes."""
    sc = scenario(
        "crane-hoist",
        length_profile={"duration": 1.0},
        solver={"t_end": 0.7},
        output={"snapshots": []},
    )
    res, caught = run(sc)
    found = [w for w in caught if "buckling load" in w]
    assert len(found) == 1, caught
    (line,) = found
    assert line.startswith("axial force -520.1 N at t = 0.61 s, X = 0.2201 m (X/L = 0.1): ")
    assert "buckling load 210 N (Euler, pi^2 EI / (K L)^2 with K = 1, pinned root" in line
    assert "a rope would go slack there" in line and "cannot go slack" in line
    assert "\n" not in line and line in res.dataset.attrs["warnings"]
    # the first sample beyond the load: none before it
    system = build_system(sc).system
    t, q = res["time"].values, res["generalized_coordinates"].values
    early = t < 0.61 - 1e-9
    assert compression_warning(system, t[early], q[early]) is None
    assert np.min(res["root_axial_force"].values[early]) > -buckling_load(system, 2.3)


def test_a_hanging_pendulum_does_not_warn():
    """crane-hoist as built in (the hook hoisted in 8 s, tension 1,600 N and more) and the
    seed pendulum (a stiff beam swinging from -75 degrees: its compression, if any, far
    below pi^2 EI / L^2 = 1,260 N) carry no compression beyond buckling."""
    for base in ("crane-hoist", "spaghetti"):
        res, caught = run(scenario(base, solver={"t_end": 1.0}, output={"snapshots": []}))
        assert res.complete and not [w for w in caught if "buckling" in w], (base, caught)
