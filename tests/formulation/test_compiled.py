"""The compiled kernels against the NumPy reference (residual, Jacobians, solvers, profiles)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from varbeam.formulation import compiled as cf
from varbeam.formulation.ffrf_body import beam_forces
from varbeam.formulation.shape_integrals import project, shape_integrals
from varbeam.formulation.system import AssembledSystem, assemble
from varbeam.model import (
    Beam,
    BeamModel,
    ConstantRate,
    HubSupport,
    RayleighDamping,
    SmoothRamp,
    SpinUp,
    Tabulated,
    TipBody,
    TipMass,
    UserFunction,
)

# Round-off of the reference itself is ~1e-16 relative; 1e-12 leaves room for the
# different summation order without hiding a wrong term.
RTOL = 1e-12

# A soft beam: inertia, gyroscopic, transport and stiffness entries all O(1), so
# that a wrong inertial term cannot hide under the stiffness in a norm.
SOFT = Beam(
    density=1.0,
    youngs_modulus=1e-3,
    area=1.3,
    second_moment=0.7,
    damping=RayleighDamping(0.3, 0.2),
)
SEED = Beam.circular(0.03, 2000.0, 2e8)
RAMP = SmoothRamp(1.0, 1.6, 1.0)  # at t = 0.4: Ldot and Lddot both nonzero
T_EVAL = 0.4


@pytest.fixture(scope="module", autouse=True)
def _compiled() -> None:
    cf.warm_up()  # compile (or load from the disk cache) outside the timed tests


def _assert_close(compiled: np.ndarray, reference: np.ndarray, what: str) -> None:
    """Normwise per matrix and per row (rows differ by orders of magnitude)."""
    scale = max(float(np.abs(reference).max()), 1e-300)
    err = float(np.abs(compiled - reference).max())
    assert err <= RTOL * scale, f"{what}: max error {err:.3e} vs scale {scale:.3e}"
    ref2 = np.atleast_2d(reference)
    diff2 = np.abs(np.atleast_2d(compiled) - ref2)
    row_scale = np.maximum(np.abs(ref2).max(axis=1), 1e-14 * scale)
    worst = float((diff2.max(axis=1) / row_scale).max())
    assert worst <= 1e-11, f"{what}: worst row-relative error {worst:.3e}"


def _random_state(system: AssembledSystem, rng: np.random.Generator):
    nq = system.n_coordinates
    q = rng.normal(scale=0.3, size=nq)
    v = rng.normal(size=nq)
    a = rng.normal(size=nq)
    return q, v, a


def _check_forces(system: AssembledSystem, rng: np.random.Generator, t: float = T_EVAL) -> None:
    cm = cf.pack(system)
    L, Ld, Ldd = system.length_state(t)
    assert Ld != 0.0 and Ldd != 0.0
    for _ in range(2):
        q, v, a = _random_state(system, rng)
        ref = beam_forces(
            system.operators, system.parameters, system.layout, (L, Ld, Ldd), q, v, a, True
        )
        res, dq, dv, da = cf.compiled_forces(cm, t, q, v, a)
        _assert_close(res, ref.residual, "residual")
        _assert_close(dq, ref.dq, "dF/dq")
        _assert_close(dv, ref.dv, "dF/dv")
        _assert_close(da, ref.da, "dF/da")


TIPS = {
    "none": None,
    "tip-mass": TipMass(0.7),
    "tip-body": TipBody(mass=0.7, inertia=0.2, offset=0.3, angle=-1.0, angular_velocity=0.4),
}


@pytest.mark.parametrize("n", [1, 3, 7])
@pytest.mark.parametrize("tip", list(TIPS))
@pytest.mark.parametrize("support", ["pin", "hub"])
def test_forces_match_reference(n: int, tip: str, support: str) -> None:
    rng = np.random.default_rng(1000 * n + len(tip) + len(support))
    kwargs = {"support": HubSupport(SpinUp(0.2, 3.0, 1.0))} if support == "hub" else {}
    model = BeamModel(beam=SOFT, length=RAMP, elements=n, tip=TIPS[tip], **kwargs)
    _check_forces(assemble(model), rng)


@pytest.mark.parametrize("tip", list(TIPS))
def test_forces_match_reference_seed_beam(tip: str) -> None:
    """The paper's (stiff) beam: stiffness dominates dF/dq by 10 orders of magnitude."""
    model = BeamModel(beam=SEED, length=RAMP, elements=5, tip=TIPS[tip])
    _check_forces(assemble(model), np.random.default_rng(7))


@pytest.mark.parametrize("n", [1, 3, 7])
@pytest.mark.parametrize("tip", list(TIPS))
def test_forces_match_reference_reduced(n: int, tip: str) -> None:
    rng = np.random.default_rng(n)
    full = shape_integrals(n)
    basis, _ = np.linalg.qr(rng.normal(size=(3 * n, min(3, 3 * n))))
    reduced = project(full, basis)
    system = assemble(BeamModel(beam=SOFT, length=RAMP, elements=n, tip=TIPS[tip]), reduced)
    cm = cf.pack(system)
    assert not cm.banded
    _check_forces(system, rng)


def test_full_model_is_banded() -> None:
    """Full models keep the elastic block in band storage (half bandwidth 5, 3 dofs/node)."""
    for n in (3, 40):
        system = assemble(BeamModel(beam=SEED, length=RAMP, elements=n, tip=TIPS["tip-body"]))
        cm = cf.pack(system)
        assert cm.banded
        assert cm.half_bandwidth == 5
        assert cm.band.shape == (6, 3 * n, 11)
        assert list(cm.tip_index) == [3 * n - 3, 3 * n - 2]


def test_iteration_solve_matches_numpy() -> None:
    """The bordered (full) and dense (reduced) paths solve [[J, Cq^T], [Cq, 0]] x = r."""
    rng = np.random.default_rng(3)
    n = 4
    basis, _ = np.linalg.qr(rng.normal(size=(3 * n, 3)))
    systems = [
        assemble(BeamModel(beam=SEED, length=RAMP, elements=n, tip=TIPS["tip-body"])),
        assemble(
            BeamModel(
                beam=SEED,
                length=RAMP,
                elements=n,
                support=HubSupport(SpinUp(0.0, 2.0, 1.0)),
                tip=TIPS["tip-mass"],
            )
        ),
        assemble(
            BeamModel(beam=SEED, length=RAMP, elements=n, tip=TIPS["tip-body"]),
            project(shape_integrals(n), basis),
        ),
    ]
    h = 1e-3
    cq, cv = 0.25 * h * h, 0.5 * h  # about 1/beta' and gamma'/beta'
    for system in systems:
        cm = cf.pack(system)
        w = cf.workspace(cm)
        q, v, a = _random_state(system, rng)
        q[3 : 3 + cm.n_elastic] *= 1e-3  # small deformation: the elastic block is definite
        L, Ld, Ldd = system.length_state(T_EVAL)
        cf.residual(cm, L, Ld, Ldd, q, v, a, w)
        cf.jacobian(cm, L, Ld, Ldd, q, v, a, cq, cv, 1.0, w)
        length = (L, Ld, Ldd)
        f = beam_forces(system.operators, system.parameters, system.layout, length, q, v, a, True)
        nq, nc = system.n_coordinates, system.n_multipliers
        mat = np.zeros((nq + nc, nq + nc))
        mat[:nq, :nq] = f.da + cv * f.dv + cq * f.dq
        Cq = system.constraint_jacobian(T_EVAL, q)
        mat[:nq, nq:] = Cq.T
        mat[nq:, :nq] = Cq
        rhs = rng.normal(size=nq + nc)
        w.rhs[:] = rhs
        assert cf.solve_iteration(cm, w) == cf.SOLVE_OK
        expected = np.linalg.solve(mat, rhs)
        np.testing.assert_allclose(w.sol, expected, rtol=1e-9, atol=1e-12 * np.abs(expected).max())


def _bordered_problem(rng: np.random.Generator, ne: int, kb: int, nb: int, nbt: int):
    """A random matrix [[B, Eb, 0], [Ec, Ecc]] with B banded, definite symmetric part."""
    B = np.zeros((ne, ne))
    for i in range(ne):
        for j in range(max(0, i - kb), min(ne, i + kb + 1)):
            B[i, j] = rng.normal()
    sym = 0.5 * (B + B.T)
    shift = max(0.0, -np.linalg.eigvalsh(sym).min()) + 1.0
    B = B + shift * np.eye(ne)
    B[np.abs(np.subtract.outer(np.arange(ne), np.arange(ne))) > kb] = 0.0
    eb = rng.normal(size=(ne, nb))
    ec = rng.normal(size=(nb, ne))
    ecc = rng.normal(size=(nbt, nbt))
    dense = np.zeros((ne + nbt, ne + nbt))
    dense[:ne, :ne] = B
    dense[:ne, ne : ne + nb] = eb
    dense[ne : ne + nb, :ne] = ec
    dense[ne:, ne:] = ecc
    band = np.zeros((ne, 2 * kb + 1))
    for i in range(ne):
        for j in range(max(0, i - kb), min(ne, i + kb + 1)):
            band[i, kb + j - i] = B[i, j]
    return band, eb, ec, ecc, dense


@pytest.mark.parametrize(("ne", "kb", "nb", "nbt"), [(15, 5, 3, 5), (40, 5, 4, 7), (6, 2, 3, 3)])
def test_bordered_solver_matches_numpy(ne: int, kb: int, nb: int, nbt: int) -> None:
    rng = np.random.default_rng(ne + nbt)
    band, eb, ec, ecc, dense = _bordered_problem(rng, ne, kb, nb, nbt)
    rhs = rng.normal(size=ne + nbt)
    x, status = cf.solve_bordered(band, kb, eb, ec, ecc, rhs)
    assert status == cf.SOLVE_OK
    np.testing.assert_allclose(x, np.linalg.solve(dense, rhs), rtol=1e-10, atol=1e-12)


def test_bordered_solver_reports_bad_pivots() -> None:
    rng = np.random.default_rng(5)
    band, eb, ec, ecc, _ = _bordered_problem(rng, 10, 5, 3, 5)
    rhs = rng.normal(size=15)
    indefinite = band.copy()
    indefinite[4, 5] = -indefinite[4, 5] - 10.0  # negative diagonal entry
    assert cf.solve_bordered(indefinite, 5, eb, ec, ecc, rhs)[1] == cf.SOLVE_SINGULAR
    nonfinite = band.copy()
    nonfinite[2, 5] = math.nan
    assert cf.solve_bordered(nonfinite, 5, eb, ec, ecc, rhs)[1] == cf.SOLVE_NONFINITE
    singular_border = np.zeros_like(ecc)
    no_coupling = (np.zeros_like(eb), np.zeros_like(ec))
    _, status = cf.solve_bordered(band, 5, *no_coupling, singular_border, rhs)
    assert status == cf.SOLVE_SINGULAR


PROFILES = [
    ConstantRate(1.0, -0.1),
    SmoothRamp(1.0, 1.6, 2.0, start=0.5),
    SpinUp(0.3, 4.0, 1.5),
    Tabulated((0.0, 0.5, 1.2, 2.0, 3.0), (1.0, 1.1, 0.9, 1.3, 1.2)),  # not-a-knot
    Tabulated((0.0, 1.0, 3.0), (1.0, 1.5, 1.2)),  # natural
]


@pytest.mark.parametrize("profile", PROFILES, ids=lambda p: type(p).__name__)
def test_profiles_match_python(profile) -> None:
    kind, par, x, c = cf.encode_profile(profile)
    times = np.concatenate([np.linspace(0.0, 3.0, 61), [0.5, 2.0, 1e-9, 3.0 - 1e-13]])
    for t in times:
        expected = profile.evaluate(float(t))
        got = cf.profile_eval(kind, par, x, c, float(t))
        assert got[3]
        for g, e in zip(got[:3], expected, strict=True):
            assert g == pytest.approx(e, rel=1e-15, abs=1e-15), (t, got, expected)
        if isinstance(profile, Tabulated):
            assert got[:3] == expected  # same algorithm as SciPy: bit for bit


def test_tabulated_outside_table_is_flagged() -> None:
    profile = PROFILES[3]
    kind, par, x, c = cf.encode_profile(profile)
    for t in (-1e-6, 3.0 + 1e-6):
        with pytest.raises(ValueError):
            profile.evaluate(t)
        assert not cf.profile_eval(kind, par, x, c, t)[3]


def test_user_function_is_not_compiled() -> None:
    user = UserFunction(lambda t: 1.0 + 0.1 * t)
    with pytest.raises(NotImplementedError, match="UserFunction"):
        cf.pack(assemble(BeamModel(beam=SEED, length=user, elements=2)))
    hub = HubSupport(UserFunction(lambda t: 0.5 * t))
    with pytest.raises(NotImplementedError, match="UserFunction"):
        cf.pack(assemble(BeamModel(beam=SEED, length=RAMP, elements=2, support=hub)))
