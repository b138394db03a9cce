"""Rigid limit: with E scaled up the pendulum follows the rigid variable-length ODE."""

import math

import numpy as np
import pytest

from tests.helpers import scenario
from tests.integrate.rigid_models import rigid_pendulum
from varbeam.simulation import simulate

M_PER_L = 2000.0 * math.pi * 0.03**2


def run_stiff(rate: float, stiffness_factor: float, step: float, **sections):
    sc = scenario(
        beam={"youngs_modulus": 2.0e8 * stiffness_factor},
        length_profile={"rate": rate},
        solver={"step": step, "t_end": 5.0},
        **sections,
    )
    return simulate(sc)


@pytest.mark.parametrize("rate", [0.1, -0.1], ids=["extension", "extraction"])
def test_rigid_limit_matches_the_variable_length_pendulum(rate):
    """theta'' = -(3 g / 2L) cos(theta) - 3 (Ldot/L) theta'.

    The difference has two parts: the residual flexibility, which falls as 1/E (static
    sag ~ 0.05 m / 1e4 = 5e-6 m), and the O(h^2) time error of generalized-alpha (about
    (omega h)^2/12 per radian swept, ~6e-6 rad over 5 s at h = 5e-4 s). Together they
    stay below 1.5e-5 rad (measured: 7.4e-7 extension, 5.3e-6 extraction, which is
    pumped and ends at L = 0.5 m).
    """
    # the stiff pinned beam's first (pinned-free) period is 0.87 ms at L = 1 m and
    # 0.22 ms at 0.5 m: h = 5e-4 s does not resolve it, and the user is told so
    with pytest.warns(UserWarning, match="does not resolve the first bending mode"):
        res = run_stiff(rate, 1e4, 5e-4)
    t = res["time"].values
    ref = rigid_pendulum(-5 * math.pi / 12, lambda s: (1 + rate * s, rate, 0.0), t, M_PER_L)
    error = np.max(np.abs(res["theta"].values - ref["theta"]))
    assert error < 1.5e-5
    # and the flexible beam (E x 1) differs clearly: the check can fail
    flexible = run_stiff(rate, 1.0, 5e-4)
    assert np.max(np.abs(flexible["theta"].values - ref["theta"])) > 30 * error


def test_tip_mass_changes_the_rigid_limit_as_theory_says():
    """(m L^3/3 + m_t L^2) theta'' = -(m L^2 + 2 m_t L) Ldot theta' - (m L^2/2 + m_t L) g cos."""
    rate, m_t = 0.1, 2.0
    with pytest.warns(UserWarning, match="does not resolve the first bending mode"):
        res = run_stiff(rate, 1e4, 5e-4, loads={"tip_mass": m_t})
    t = res["time"].values
    length = lambda s: (1 + rate * s, rate, 0.0)  # noqa: E731
    ref = rigid_pendulum(-5 * math.pi / 12, length, t, M_PER_L, tip_mass=m_t)
    without = rigid_pendulum(-5 * math.pi / 12, length, t, M_PER_L)
    error = np.max(np.abs(res["theta"].values - ref["theta"]))
    assert error < 1.5e-5  # measured 6.9e-7
    assert np.max(np.abs(ref["theta"] - without["theta"])) > 1e3 * error
