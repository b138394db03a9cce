"""The membrane (quadratic) strain: its kernels against independent evaluations, and
the geometric stiffening it gives against known answers.

The kernels' constant data (a_e, G_e, their projections) are checked against the
strain field evaluated pointwise from the shape functions, the energy's length
derivative against finite differences, and the static correction columns against
the property they are built for: the foreshortened (inextensible) bending of the
retained modes lies in the reduced space and has zero strain.

Geometric stiffening, u_X + w_X^2 / 2 against known answers. Each known answer is
computed from the assembled equations (a static equilibrium by Newton on the free
coordinates, the linearisation about it from the components' analytic tangents) or
from a run:

* beam-column: a held cantilever in axial tension T with a transverse tip load P
  deflects w(L) = (P / (T k)) (k L - tanh k L), k^2 = T / EI;
* Southwell: a cantilever spinning about its root at Omega vibrates in its plane at
  omega^2 = omega_0^2 + (S - 1) Omega^2, S = 1.193, where the linear strain gives
  omega_0^2 - Omega^2;
* Greenhill: a column standing on a hub under its own weight buckles at
  rho A g L^3 / EI = 7.837;
* the hanging heavy beam's swing frequencies tend to the hanging chain's,
  (j_0k / 2) sqrt(g / L), as EI -> 0;
* energy: conserved at constant length, balanced by the root flux otherwise.
"""

import math

import numpy as np
import pytest
import scipy.linalg as sla

from tests.helpers import scenario
from varbeam.assembly.system import assemble
from varbeam.discretisation.reduction import craig_bampton_basis, reduce
from varbeam.discretisation.shape_functions import evaluate_fields, gauss_points
from varbeam.discretisation.shape_integrals import shape_integrals
from varbeam.model import (
    Beam,
    BeamModel,
    ConstantRate,
    HubSupport,
    InitialState,
    PinSupport,
    TipLoad,
)
from varbeam.parts.membrane import (
    membrane_energy,
    membrane_states,
    nodal_membrane,
    project_membrane,
    with_stiffening_columns,
)
from varbeam.run.simulation import simulate

EA = 3.0e6


def pointwise_mean_strain(e: np.ndarray, n: int, L: float) -> np.ndarray:
    """Mean over each element of u_X + w_X^2 / 2, from the shape functions."""
    eta, weight = gauss_points(6)
    xi = ((np.arange(n)[:, None] + eta[None, :]) / n).ravel()
    f = evaluate_fields(e[None, :], n, xi)
    eps = f["du"][0] / L + 0.5 * (f["dw"][0] / L) ** 2
    return eps.reshape(n, eta.size) @ weight


@pytest.mark.parametrize("n", [1, 4, 9])
def test_element_strain_is_the_mean_of_the_pointwise_strain(n, rng):
    e = 0.05 * rng.normal(size=3 * n)
    L = 1.7
    _, strains = membrane_states(n, EA, np.array([L]), e)
    assert np.allclose(strains[0], pointwise_mean_strain(e, n, L), rtol=1e-12, atol=1e-15)


def test_energy_and_its_length_derivative(rng):
    n, L = 6, 2.3
    e = 0.05 * rng.normal(size=3 * n)
    mem = nodal_membrane(n)
    strains = np.empty(n)

    def energy(length):
        return membrane_energy(mem, EA, length, np.concatenate(([length], e)), strains)

    U, dU = energy(L)
    assert U == pytest.approx(0.5 * EA * L * np.mean(pointwise_mean_strain(e, n, L) ** 2), 1e-12)
    h = 1e-5 * L
    assert dU == pytest.approx((energy(L + h)[0] - energy(L - h)[0]) / (2 * h), rel=1e-8)


def test_projected_strain_is_the_strain_of_the_expanded_state(rng):
    """n = 7 with m = 5 columns: more strain combinations (15) than elements, no compression."""
    n, m, L = 7, 5, 1.3
    basis = rng.normal(size=(3 * n, m))
    basis[:, 0] = 0.0
    basis[0::3, 0] = rng.normal(size=n)  # one column with no transverse part
    eta = 0.05 * rng.normal(size=m)
    reduced = project_membrane(n, basis)
    assert reduced.bend_index.shape[1] == m - 1
    s_red, s_nod = np.empty(n), np.empty(n)
    U_red = membrane_energy(reduced, EA, L, np.concatenate(([L], eta)), s_red)
    U_nod = membrane_energy(nodal_membrane(n), EA, L, np.concatenate(([L], basis @ eta)), s_nod)
    assert np.allclose(s_red, s_nod, rtol=1e-12, atol=1e-16)
    assert np.allclose(U_red, U_nod, rtol=1e-12)


@pytest.mark.parametrize("tip_boundary", [False, True])
def test_foreshortened_bending_is_in_the_reduced_space_and_strain_free(tip_boundary, rng):
    """u(X) = -int_0^X w_X^2 / 2 element by element, w from the bending columns."""
    n, L = 20, 1.0  # more axial coordinates (20) than columns asked for (13)
    full = shape_integrals(n)
    cb = craig_bampton_basis(full, 3, 0, tip_boundary=tip_boundary)
    basis = with_stiffening_columns(full, cb)
    # 3 load shapes (the tip force's, u = xi, is the boundary column already when the
    # tip is a boundary) and one derivative per pair of the 3 (+1 boundary) columns
    assert basis.n_static == {False: 3 + 6, True: 2 + 10}[tip_boundary]
    bending = [j for j, k in enumerate(cb.kinds) if k in ("bending", "boundary-transverse")]
    w_nodal = cb.matrix[:, bending] @ (0.2 * rng.normal(size=len(bending)))
    mem = nodal_membrane(n)
    padded = np.append(w_nodal, 0.0)
    wGw = np.einsum("ek,ekl,el->e", padded[mem.bend_index], mem.bend_matrix, padded[mem.bend_index])
    state = w_nodal.copy()
    state[0::3] = np.cumsum(-0.5 * wGw / n)
    _, strains = membrane_states(n, EA, np.array([L]), state)
    assert np.abs(strains).max() < 1e-14 * np.abs(wGw).max()
    coef, *_ = np.linalg.lstsq(basis.matrix, state, rcond=None)
    assert np.linalg.norm(basis.matrix @ coef - state) < 1e-12 * np.linalg.norm(state)
    # the Craig-Bampton basis alone cannot: its axial field is zero
    coef, *_ = np.linalg.lstsq(cb.matrix, state, rcond=None)
    assert np.linalg.norm(cb.matrix @ coef - state) > 0.01 * np.linalg.norm(state[0::3])


def test_compressed_membrane_has_the_energy_forces_and_tangent_of_the_elements(rng):
    """n = 40 elements, m = 4 columns (3 transverse): 10 combinations instead of 40."""
    from varbeam.parts.membrane import membrane_residual, membrane_tangent

    n, m, L = 40, 4, 1.9
    basis = rng.normal(size=(3 * n, m))
    basis[1::3, 0] = basis[2::3, 0] = 0.0
    eta = 0.05 * rng.normal(size=m)
    et = np.concatenate(([L], eta))
    full, small = project_membrane(n, basis, compress=False), project_membrane(n, basis)
    assert full.axial_index.shape[0] == n and small.axial_index.shape[0] == 4 + 6
    out = []
    for mem in (full, small):
        energy = membrane_energy(mem, EA, L, et, np.empty(n))
        res = np.zeros(m)
        membrane_residual(mem, EA, L, et, res, 0, np.empty(m))
        jee = np.zeros((m, 2 * m - 1))
        membrane_tangent(mem, EA, L, et, 1.0, jee, m - 1, np.empty(m))
        out.append((np.array(energy), res, jee))
    for a, b in zip(*out, strict=True):
        assert np.allclose(a, b, rtol=1e-11, atol=1e-12 * np.abs(a).max())


@pytest.mark.parametrize("reduced", [False, True], ids=["nodal", "projected"])
def test_forces_and_tangent_with_the_axial_stiffness_are_the_energy_derivatives(reduced, rng):
    """The kernels leave the part linear in e, (EA / L) K_a e, to the beam's band
    stiffness: with it added back they are the gradient and Hessian of U_a."""
    from varbeam.parts.membrane import membrane_residual, membrane_tangent

    n, L = 6, 1.7
    full = shape_integrals(n)
    if reduced:
        basis = with_stiffening_columns(full, craig_bampton_basis(full, 2, 0)).matrix
        mem = project_membrane(n, basis)
        axial = basis.T @ full.axial.matmat(basis)
    else:
        mem = nodal_membrane(n)
        axial = full.axial.toarray()
    m = axial.shape[0]
    e = 0.05 * rng.normal(size=m)
    strains = np.empty(n)

    def energy(x):
        return membrane_energy(mem, EA, L, np.concatenate(([L], x)), strains)[0]

    et = np.concatenate(([L], e))
    res = np.zeros(m)
    membrane_residual(mem, EA, L, et, res, 0, np.empty(m + 1))
    jee = np.zeros((m, 2 * m - 1))
    membrane_tangent(mem, EA, L, et, 1.0, jee, m - 1, np.empty(m + 1))
    hess = np.array([[jee[i, m - 1 + j - i] for j in range(m)] for i in range(m)])
    res += EA / L * axial @ e
    hess += EA / L * axial
    h = 1e-6
    eye = np.eye(m)
    grad = np.array([(energy(e + h * eye[k]) - energy(e - h * eye[k])) / (2 * h) for k in range(m)])
    assert np.allclose(res, grad, rtol=0.0, atol=1e-6 * np.abs(grad).max())
    for k in range(m):
        res_p, res_m = np.zeros(m), np.zeros(m)
        membrane_residual(
            mem, EA, L, np.concatenate(([L], e + h * eye[k])), res_p, 0, np.empty(m + 1)
        )
        membrane_residual(
            mem, EA, L, np.concatenate(([L], e - h * eye[k])), res_m, 0, np.empty(m + 1)
        )
        column = (res_p - res_m) / (2 * h) + EA / L * axial[:, k]
        assert np.allclose(hess[:, k], column, rtol=0.0, atol=1e-6 * np.abs(hess).max())


# -- geometric stiffening: the quadratic strain against known answers -------------

RHO, E, R = 2000.0, 2.0e8, 0.03
RHO_A = RHO * math.pi * R**2
EI = E * math.pi * R**4 / 4.0
G = 9.81


def seed_beam(stiffness: float = 1.0, strain: str = "quadratic") -> Beam:
    return Beam.circular(R, RHO, E * stiffness, strain=strain)


def equilibrium(system, theta_rate: float = 0.0, iterations: int = 30):
    """Static state of the free coordinates at rest in the frame (theta' prescribed)."""
    q, v = system.initial_state()
    ith = system.coordinates.index("frame.theta")
    v[ith] = theta_rate
    free = system.free
    a = np.zeros_like(q)
    for _ in range(iterations):
        f = system.forces(0.0, q, v, a, jacobian=True)
        step = np.linalg.solve(f.dq[np.ix_(free, free)], -f.residual[free])
        q[free] += step
        if np.max(np.abs(step)) < 1e-14 * (1.0 + np.max(np.abs(q))):
            break
    return q, v


def linear_frequencies(system, q, v) -> np.ndarray:
    """Frequencies (rad/s) of M x'' + C x' + K x = 0 about (q, v), free coordinates."""
    f = system.forces(0.0, q, v, np.zeros_like(q), jacobian=True)
    free = system.free
    M, C, K = (x[np.ix_(free, free)] for x in (f.da, f.dv, f.dq))
    nf = free.size
    companion = np.zeros((2 * nf, 2 * nf))
    companion[:nf, nf:] = np.eye(nf)
    companion[nf:, :nf] = -np.linalg.solve(M, K)
    companion[nf:, nf:] = -np.linalg.solve(M, C)
    lam = np.linalg.eigvals(companion)
    return np.sort(np.abs(lam.imag[lam.imag > 1e-9]))


def test_beam_column_in_tension_deflects_as_the_closed_form():
    """kL = 2 (T = 4 EI / L^2, 509 N): the deflection is 0.52 x the untensioned one.
    P = 1 mN keeps the nonlinear terms (O(w'^2), 8e-8 relative at P = 1 N) below the
    discretisation error, which falls as n^-4 (Hermite elements contain no cosh or
    sinh): measured 1.4e-5 at n = 5 and 8.8e-7 at n = 10, ratio 15.8."""
    L, T, P = 1.0, 4.0 * EI, 1e-3
    k = math.sqrt(T / EI)
    exact = P / (T * k) * (k * L - math.tanh(k * L))
    errors = []
    for n in (5, 10):
        load = TipLoad(ConstantRate(T, 0.0), ConstantRate(P, 0.0))
        model = BeamModel(
            seed_beam(),
            ConstantRate(L, 0.0),
            support=HubSupport(ConstantRate(0.0, 0.0)),
            elements=n,
            gravity=(0.0, 0.0),
            tip_load=load,
        )
        system = assemble(model)
        q, _ = equilibrium(system)
        w_tip = q[system.coordinates["beam.e"]][-2]
        errors.append(abs(w_tip / exact - 1.0))
    assert errors[1] < 1e-6
    assert 14.0 < errors[0] / errors[1] < 17.0
    # without the stiffening the tension changes nothing: P L^3 / 3 EI
    linear = BeamModel(
        seed_beam(strain="linear"),
        ConstantRate(L, 0.0),
        support=HubSupport(ConstantRate(0.0, 0.0)),
        elements=10,
        gravity=(0.0, 0.0),
        tip_load=TipLoad(ConstantRate(T, 0.0), ConstantRate(P, 0.0)),
    )
    system = assemble(linear)
    q, _ = equilibrium(system)
    assert q[system.coordinates["beam.e"]][-2] == pytest.approx(P / (3 * EI), rel=1e-9)


def spinning_cantilever(
    strain: str, omega: float, n: int = 10, modes: int | None = None, columns: bool = True
):
    """Chordwise frequencies (rad/s) about the steady spin; ``modes``: a Craig-Bampton
    model with that many bending modes, no axial mode, and (``columns``) the static
    correction columns of the quadratic strain."""
    model = BeamModel(
        seed_beam(strain=strain),
        ConstantRate(1.0, 0.0),
        support=HubSupport(ConstantRate(0.0, omega)),
        elements=n,
        gravity=(0.0, 0.0),
    )
    if modes is None:
        system = assemble(model)
    else:
        full = shape_integrals(n)
        basis = craig_bampton_basis(full, modes, 0)
        if columns:
            basis = with_stiffening_columns(full, basis)
        system = assemble(model, reduce(full, basis), label=basis.label)
    q, v = equilibrium(system, theta_rate=omega)
    return linear_frequencies(system, q, v)


@pytest.mark.parametrize("omega", [2.0, 4.0])
def test_spinning_cantilever_stiffens_as_southwell_says(omega):
    """Omega <= omega_0 / 4. Both closed forms neglect the Coriolis coupling of the
    chordwise mode to the axial ones, which lowers omega^2 by at most (2 Omega /
    omega_axial)^2 relative (6.5e-5 at 2 rad/s, 2.6e-4 at 4 rad/s; the modes' inertia
    coupling is below 1); measured: quadratic 2.3e-5 and 1.3e-4 below Southwell, linear
    6.0e-5 and 2.4e-4 below omega_0^2 - Omega^2. Beyond Southwell's range:
    test_beam.py (Chebyshev collocation)."""
    omega0 = spinning_cantilever("quadratic", 0.0)[0]
    assert omega0 == pytest.approx(16.678, rel=1e-4)
    quadratic = spinning_cantilever("quadratic", omega)[0]
    linear = spinning_cantilever("linear", omega)[0]
    coriolis = (2 * omega / 497.0) ** 2  # 497 rad/s: first axial mode
    assert quadratic**2 == pytest.approx(omega0**2 + 0.193 * omega**2, rel=coriolis)
    assert linear**2 == pytest.approx(omega0**2 - omega**2, rel=coriolis)
    assert quadratic > spinning_cantilever("quadratic", 0.0)[0] > linear


@pytest.mark.parametrize("omega", [4.0, 8.0])
def test_reduced_spinning_cantilever_stiffens_with_bending_modes_alone(omega):
    """Two bending modes and the static correction columns: the first chordwise
    frequency is the full model's to 5e-6 (4 rad/s) and 6e-5 (8 rad/s) relative
    (measured; a Ritz approximation of the geometric stiffness, from above). Projected
    onto the two modes alone the quadratic strain has no axial field to carry the
    centrifugal tension: the frequency is the linear model's omega_0^2 - Omega^2."""
    full = spinning_cantilever("quadratic", omega)[0]
    reduced = spinning_cantilever("quadratic", omega, modes=2)[0]
    assert 0.0 < reduced / full - 1.0 < {4.0: 1e-5, 8.0: 1e-4}[omega]
    one_mode = spinning_cantilever("quadratic", omega, modes=1)[0]
    assert reduced < one_mode < full * (1 + 1e-3)
    bare = spinning_cantilever("quadratic", omega, modes=2, columns=False)[0]
    linear = spinning_cantilever("linear", omega, modes=2, columns=False)[0]
    # the same matrices: with no axial coordinate the projected membrane terms are exact
    # zeros (measured: the frequencies equal bit for bit)
    assert bare == pytest.approx(linear, rel=1e-12)
    omega0 = spinning_cantilever("linear", 0.0, modes=2, columns=False)[0]
    assert bare**2 == pytest.approx(omega0**2 - omega**2, rel=1e-5)


def standing_column_is_stable(gamma: float, n: int = 10, strain: str = "quadratic") -> bool:
    """A hub holds the column vertical; stable when the stiffness about the loaded
    straight state is positive definite."""
    stiffness = RHO_A * G / (gamma * EI)  # L = 1 m: E scaled to the chosen gamma
    model = BeamModel(
        seed_beam(stiffness, strain),
        ConstantRate(1.0, 0.0),
        support=HubSupport(ConstantRate(math.pi / 2, 0.0)),
        elements=n,
    )
    system = assemble(model)
    q, v = equilibrium(system)
    f = system.forces(0.0, q, v, np.zeros_like(q), jacobian=True)
    free = system.free
    K = f.dq[np.ix_(free, free)]
    return bool(np.all(np.linalg.eigvalsh(0.5 * (K + K.T)) > 0.0))


def critical_gamma(n: int) -> float:
    lo, hi = 6.0, 10.0
    assert standing_column_is_stable(lo, n) and not standing_column_is_stable(hi, n)
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if standing_column_is_stable(mid, n) else (lo, mid)
    return 0.5 * (lo + hi)


def test_standing_column_buckles_at_greenhills_load():
    """Bisection on gamma = rho A g L^3 / EI. The linear axial elements carry the
    compression element-wise constant, an O(l^2) error: measured 7.805 (n = 10) and
    7.829 (n = 20), ratio 4.1; their Richardson extrapolation is 7.837 (Greenhill
    7.8373) to 1e-4. The linear strain never buckles (it has no geometric stiffness)."""
    coarse, fine = critical_gamma(10), critical_gamma(20)
    exact = 7.8373
    assert 3.5 < (exact - coarse) / (exact - fine) < 4.5
    assert (4 * fine - coarse) / 3 == pytest.approx(exact, rel=1e-4)
    assert standing_column_is_stable(20.0, strain="linear")


def hanging_frequencies(gamma: float, n: int) -> np.ndarray:
    """Only the bending stiffness is scaled (a rope is soft in bending, stiff in tension)."""
    area = math.pi * R**2
    beam = Beam(RHO, E, area, RHO_A * G / (gamma * E), strain="quadratic")
    model = BeamModel(
        beam,
        ConstantRate(1.0, 0.0),
        support=PinSupport(),
        elements=n,
        initial=InitialState(theta=-math.pi / 2),
    )
    system = assemble(model)
    q, v = equilibrium(system)
    f = system.forces(0.0, q, v, np.zeros_like(q), jacobian=True)
    free = system.free
    K, M = f.dq[np.ix_(free, free)], f.da[np.ix_(free, free)]
    lam = sla.eigh(0.5 * (K + K.T), M, eigvals_only=True)
    return np.sqrt(np.clip(lam, 0.0, None))


def test_hanging_beam_tends_to_the_chain_and_to_the_rigid_pendulum():
    """As EI -> 0 the two lowest swings tend to the hanging chain's (j_01/2, j_02/2)
    sqrt(g/L); what remains is the bending boundary layer of width sqrt(EI / T) at the
    clamped root. Measured at n = 40: relative errors 6.9e-4, 8.9e-5, 1.8e-5 (first) and
    3.8e-2, 6.9e-3, 2.2e-3 (second) for gamma = 1e3, 1e4, 1e5. A stiff rod
    (gamma = 1e-3) swings at the rigid pendulum's sqrt(3 g / 2 L) (2.9e-5)."""
    chain = np.array([2.404826, 5.520078]) / 2 * math.sqrt(G)
    errors = [np.abs(hanging_frequencies(gamma, 40)[:2] / chain - 1) for gamma in (1e3, 1e4, 1e5)]
    assert np.all(np.diff(errors, axis=0) < 0)  # closer to the chain as EI falls
    assert errors[-1][0] < 5e-5 and errors[-1][1] < 5e-3
    rod = hanging_frequencies(1e-3, 5)[0]
    assert rod == pytest.approx(math.sqrt(1.5 * G), rel=1e-4)


def total_energy(res):
    return (res["energy_kinetic"] + res["energy_strain"] + res["energy_gravity"]).values


@pytest.mark.parametrize("modes", [None, 2], ids=["full", "cms-2"])
def test_energy_is_conserved_and_balanced_with_the_quadratic_strain(modes):
    """A soft beam (E / 10: stretched and bent by its swing) at constant length with
    rho_inf = 1 conserves energy to the O(h^2) drift; paid out at 0.1 m/s the balance
    with the root flux (nonlinear strain energy carried through the root) closes to O(h^2).
    The same for the reduced model with its static correction columns."""
    drifts, mismatch = [], []
    reduction = (
        {}
        if modes is None
        else {"reduction": {"method": "craig-bampton", "bending_modes": modes, "axial_modes": 0}}
    )
    for h in (1e-3, 5e-4):
        common = {
            "beam": {"strain": "quadratic", "youngs_modulus": 2e7},
            "solver": {"step": h, "rho_inf": 1.0, "t_end": 1.0},
            "output": {"interval": h, "snapshots": []},
            **reduction,
        }
        still = simulate(scenario("spaghetti", length_profile={"rate": 0.0}, **common))
        e = total_energy(still)
        drifts.append(np.max(np.abs(e - e[0])) / np.max(still["energy_kinetic"].values))
        fed = simulate(scenario("spaghetti", **common))
        e = total_energy(fed)
        p = fed["power_feed"].values
        t = fed["time"].values
        work = np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(t))])
        mismatch.append(np.max(np.abs(e - e[0] - work)))
        assert np.max(np.abs(e - e[0])) > 1.0
    assert drifts[0] < 1e-5
    assert 3.0 < drifts[0] / drifts[1] < 5.0
    assert mismatch[0] < 3e-5
    assert 3.0 < mismatch[0] / mismatch[1] < 5.0


def test_crane_hoist_follows_the_rigid_variable_length_pendulum():
    """crane-hoist: a 10 mm wire hoists 200 kg from 5 m to 1 m in 8 s (default settings,
    started static). The wire is taut and nearly inextensible (stretch T L / EA =
    0.6 mm), so the line from the pin to the tip follows the rigid pendulum with a tip
    mass started at the chord's angle: measured within 6.1e-4 rad over the run, the
    swing growing from 10.05 to 34.03 degrees in both. The static start bends the wire
    under the released pendulum's transverse loads (its weight less its inertia, about
    rho A g sin(10 deg) L / 2T = 1.3e-3 rad of slope across a taut string): its chord
    starts 0.79 mrad from the root tangent theta(0) = -80 degrees; the root tangent then
    stays within 0.8 mrad of the rigid pendulum (4.7 mrad started undeformed, whose
    wire rings in its boundary layer sqrt(EI / T) = 0.23 m at the clamp). The linear
    strain cannot hang the hook at all (the tension does not stiffen it): that run is
    stopped at 0.16 s."""
    from tests.integrate.rigid_models import rigid_pendulum
    from varbeam import modified
    from varbeam.scenario import load_scenario

    sc = load_scenario("crane-hoist")
    res = simulate(sc)
    assert res.complete
    t, theta = res["time"].values, res["theta"].values
    model = sc.to_model()
    chord = np.arctan2(res["tip_y"].values, res["tip_x"].values)
    assert chord[0] - theta[0] == pytest.approx(7.9e-4, abs=0.1e-4)
    rigid = rigid_pendulum(chord[0], model.length.evaluate, t, model.beam.mass_per_length, G, 200)
    assert np.max(np.abs(chord - rigid["theta"])) < 1e-3
    assert np.max(np.abs(theta - rigid["theta"])) < 1e-3
    swing = np.degrees(np.max(np.abs(rigid["theta"] + np.pi / 2)))
    assert swing == pytest.approx(34.03, abs=0.01)
    assert np.degrees(np.max(np.abs(chord + np.pi / 2))) == pytest.approx(swing, abs=0.05)
    short = {"beam.strain": "linear", "solver.t_end": 1.0, "output.snapshots": [0.0]}
    linear = simulate(modified(sc, short))
    assert not linear.complete and "left the model's range" in linear.message


def test_the_linear_strain_says_before_the_run_what_it_cannot_do():
    """One warning line suggesting the quadratic strain: a hanging wire with a heavy hook
    (statically unstable in the linear model) and a hub faster than the first bending
    frequency (Kane-Ryan-Banerjee: 6 against 3.80 rad/s); none for the paper's cases."""
    from varbeam import modified
    from varbeam.run.simulation import preflight
    from varbeam.scenario import load_scenario, parse_scenario

    def notes(sc):
        return [n for n in preflight(sc, sc.to_model())[2] if "beam.strain = 'linear'" in n]

    hoist = modified(load_scenario("crane-hoist"), {"beam.strain": "linear"})
    assert any("statically unstable" in n and "'quadratic'" in n for n in notes(hoist))
    spin = parse_scenario(
        """
[beam]
length = 10.0
density = 3000.0
youngs_modulus = 7.0e10
area = 4.0e-4
second_moment = 2.0e-7
strain = "linear"
[support]
kind = "hub"
[support.angle]
kind = "spin_up"
final_rate = 6.0
duration = 15.0
[loads]
gravity = [0.0, 0.0]
[solver]
t_end = 20.0
""",
        "kane",
    )
    found = notes(spin)
    assert len(found) == 1 and "6 rad/s, above the first bending frequency 3.798" in found[0]
    assert notes(modified(spin, {"beam.strain": "quadratic"})) == []
    for name in ("spaghetti", "reverse-spaghetti", "crane-payload", "crane-trolley"):
        assert notes(load_scenario(name)) == [], name


def test_spin_up_with_two_modes_follows_the_full_model():
    """Kane, Ryan and Banerjee's spin-up (built-in ``spin-up``, 10 elements, h = 0.01 s).
    The linear strain diverges (6 rad/s is above the first bending frequency, 3.8 rad/s).
    Stiffened, the tip lags by 0.575 m at 6.8 s and settles to millimetres. Measured:
    2 modes (+ 6 static columns) within 0.16 % of the full model's peak and 3.3 mm over
    the 20 s; 1 mode within 0.8 % and 3.8 mm; the full model at 10 elements within
    0.1 % of 40 elements at h = 1e-3 s (the element-mean strain does not lock)."""
    from varbeam import modified
    from varbeam.run.simulation import with_modes
    from varbeam.scenario import load_scenario

    sc = load_scenario("spin-up")
    full = simulate(sc)
    w = full["tip_w"].values
    peak = np.abs(w).max()
    assert 0.57 < peak < 0.58 and 6.6 < full["time"].values[np.argmax(np.abs(w))] < 6.9
    assert np.abs(w[full["time"].values > 19.0]).max() < 5e-3
    fine = simulate(modified(sc, {"mesh.elements": 40, "solver.step": 1e-3}))
    assert np.abs(fine["tip_w"].values).max() == pytest.approx(peak, rel=1e-3)
    for modes, peak_tol, history_tol in ((2, 2e-3, 5e-3), (1, 1e-2, 6e-3)):
        reduced = simulate(with_modes(sc, modes, 0))
        wr = reduced["tip_w"].values
        assert reduced.dataset.attrs["model"].startswith(f"cms-{modes}-0+")
        assert np.abs(wr).max() == pytest.approx(peak, rel=peak_tol)
        assert np.abs(wr - w).max() < history_tol
