"""The equations of motion against an independent derivation and against finite differences."""

import numpy as np
import pytest
from lagrange_reference import lagrange_residual_function

from varbeam.formulation.ffrf_body import (
    BeamOperators,
    BodyParameters,
    CoordinateLayout,
    beam_forces,
)
from varbeam.formulation.shape_integrals import shape_integrals

M_PER_L, EI, EA = 5.655, 127.2, 5.655e5  # Table 1 values, rounded (kg/m, N m^2, N)


def _setup(n, tip_mass=0.0, tip_body=False, damping=(0.0, 0.0), gravity=(0.3, -9.81)):
    ops = BeamOperators.from_integrals(shape_integrals(n))
    p = BodyParameters(
        M_PER_L,
        EI,
        EA,
        gravity=gravity,
        damping_mass=damping[0],
        damping_stiffness=damping[1],
        tip_mass=tip_mass,
        tip_inertia=0.02 if tip_body else 0.0,
        tip_offset=0.15 if tip_body else 0.0,
        tip_body=tip_body,
    )
    return ops, p, CoordinateLayout(3 * n, tip_body)


@pytest.mark.parametrize("n", [1, 2, 3])
@pytest.mark.parametrize("tip_mass", [0.0, 0.8])
def test_matches_lagrange_equations_with_root_flux(n, tip_mass, rng):
    """Virtual work with the material acceleration equals Lagrange's equations of the
    discrete kinetic energy plus the momentum flux at the root (sympy, exact)."""
    reference = lagrange_residual_function(n, tip_mass=tip_mass > 0)
    ops, p, layout = _setup(n, tip_mass)
    # the reference uses slopes dw/dxi, varbeam dw/deta = (1/n) dw/dxi: q_ref = T q
    T = np.diag(np.r_[1.0, 1.0, 1.0, np.tile([1.0, 1.0, float(n)], n)])
    for _ in range(4):
        q = 0.2 * rng.normal(size=layout.size)
        qd, qdd = rng.normal(size=layout.size), rng.normal(size=layout.size)
        length = (0.8 + rng.random(), 0.3 * rng.normal(), 0.3 * rng.normal())
        ours = beam_forces(ops, p, layout, length, q, qd, qdd).residual
        theirs = T.T @ reference(
            T @ q, T @ qd, T @ qdd, *length, M_PER_L, EI, EA, g=p.gravity, m_tip=tip_mass
        )
        assert np.max(np.abs(ours - theirs)) <= 1e-12 * np.max(np.abs(theirs))


@pytest.mark.parametrize(
    "kw",
    [{}, {"tip_mass": 0.7}, {"tip_mass": 0.7, "tip_body": True}, {"damping": (0.4, 2e-3)}],
    ids=["beam", "tip-mass", "tip-body", "damped"],
)
def test_jacobians_match_finite_differences(kw, rng):
    ops, p, layout = _setup(3, **kw)
    q = 0.3 * rng.normal(size=layout.size)
    v, a = rng.normal(size=layout.size), rng.normal(size=layout.size)
    length = (1.2, 0.1, -0.05)
    f = beam_forces(ops, p, layout, length, q, v, a, jacobian=True)
    states = {"q": q, "v": v, "a": a}
    for name, jac in (("q", f.dq), ("v", f.dv), ("a", f.da)):
        fd = np.zeros_like(jac)
        for k in range(layout.size):
            h = 1e-6 * max(1.0, abs(states[name][k]))
            plus, minus = dict(states), dict(states)
            plus[name] = states[name].copy()
            minus[name] = states[name].copy()
            plus[name][k] += h
            minus[name][k] -= h
            rp = beam_forces(ops, p, layout, length, **plus).residual
            rm = beam_forces(ops, p, layout, length, **minus).residual
            fd[:, k] = (rp - rm) / (2 * h)
        # central differences: truncation O(h^2) plus round-off ~1e-16 |F| / h
        scale = np.max(np.abs(f.residual)) * 1e-16 / 1e-6 + 1e-9 * np.max(np.abs(jac))
        assert np.max(np.abs(jac - fd)) < 50 * scale, name
    assert np.allclose(f.da, f.da.T, atol=1e-13)
    assert np.all(np.linalg.eigvalsh(f.da) > 0)
    mass_only = beam_forces(ops, p, layout, length, q, v, a, jacobian="mass")
    assert np.array_equal(mass_only.da, f.da)


@pytest.mark.parametrize("tip_mass", [0.0, 1.5])
def test_rigid_limit_of_the_angle_equation(tip_mass):
    """e = 0: theta row is dH/dt - torque about the pin, H = (mL^3/3 + m_t L^2) thetadot."""
    ops, p, layout = _setup(4, tip_mass, gravity=(0.0, -9.81))
    q, v, a = np.zeros(layout.size), np.zeros(layout.size), np.zeros(layout.size)
    q[2], v[2], a[2] = -0.7, 0.4, 1.3
    L, Ld = 1.1, 0.1
    res = beam_forces(ops, p, layout, (L, Ld, 0.0), q, v, a).residual
    m, g = M_PER_L, 9.81
    dH = (m * L**3 / 3 + tip_mass * L**2) * a[2] + (m * L**2 + 2 * tip_mass * L) * Ld * v[2]
    torque = -(m * L * L / 2 + tip_mass * L) * g * np.cos(q[2])
    assert res[2] == pytest.approx(dH - torque, rel=1e-13)
