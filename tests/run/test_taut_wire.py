"""A payload dropped on a taut wire (issue 23, item 4).

``data/taut-wire.toml``: a 200 kg hook hoisted at 0.5 m/s on a 10 mm steel wire (EA =
16.5 MN, EI = 103 N m^2) from 5 m to 1 m, pin, n = 10, h = 1e-3 s, no damping, the
quadratic strain, started undeformed. It ran 4 minutes, halved its step 9,271 times
and stopped at 7.91 s ("elastic displacement 0.242 m"); the step check said nothing.

Started undeformed, the wire carries no force while the hook hangs on it: the hook
falls through the static stretch and its axial force rings between 0 and 2 T
(128 rad/s at 5 m, 287 rad/s at 1 m), undamped; hoisting amplifies the ringing as
omega^(3/2) (adiabatic invariance), so that the wire is compressed once a period,
by 3.7 kN in the last second of a 6.25e-5 s run (its "string vibration" of 0.05-0.08
rad at the root is that buckling). Generalized-alpha diverges on it at 1e-3 s for
rho_inf >= 0.6 (docs/reliability.md, "A payload dropped on a taut wire"). Started
static, the same hoist runs at 1e-3 s without a rejected step.
"""

import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from varbeam.integrate import integrate
from varbeam.parts.membrane import membrane_states
from varbeam.run.simulation import (
    DivergenceGuard,
    build_system,
    drop_ringing,
    make_stepper,
    output_times,
    preflight,
    simulate,
)
from varbeam.scenario import ScenarioError, load_scenario, modified

TAUT_WIRE = Path(__file__).parent / "data" / "taut-wire.toml"
EA = 2.1e11 * math.pi * 0.005**2  # N
EI = 2.1e11 * math.pi * 0.005**4 / 4.0  # N m^2
WIRE = 7850.0 * math.pi * 0.005**2  # kg/m


def taut_wire(**changes):
    return modified(load_scenario(TAUT_WIRE), changes)


def axial_frequency(length: float) -> float:
    """The hook on the wire's axial stiffness, Rayleigh's estimate (a third of the wire's
    mass at the tip): sqrt(EA / (L (m + rho A L / 3))) (rad/s)."""
    return math.sqrt(EA / (length * (200.0 + WIRE * length / 3.0)))


def test_the_dropped_hook_is_refused_before_the_run_in_one_line():
    sc = taut_wire()
    with pytest.raises(ScenarioError) as info:
        preflight(sc, sc.to_model())
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith("initial.state = 'undeformed' drops the 200 kg payload")
    assert message.endswith(
        "start from initial.state = 'static' (the payload hanging at "
        "rest on the stretched beam) or damp the axial mode "
        "(beam.rayleigh_stiffness)"
    )
    # the initial load, gravity along the wire released 10 degrees off the vertical
    load = 200.0 * 9.81 * math.cos(math.radians(10.0))
    assert f"rings by ±{load / 1e3:.3g} kN" in message
    # the system's own axial mode is Rayleigh's estimate to 1e-6 (the hook outweighs the
    # 3 kg wire 65 times)
    assert f"{axial_frequency(5.0):.4g} rad/s at L = 5 m" in message
    # undamped, hoisting amplifies it as omega^(3/2) to L = 1 m
    peak = load * (axial_frequency(1.0) / axial_frequency(5.0)) ** 1.5
    assert f"up to ±{peak / 1e3:.3g} kN at L = 1 m" in message
    ringing = drop_ringing(build_system(sc).system, 8.0)
    k = ringing.first_buckling()
    L = ringing.lengths[k]
    assert 4.8 < L < 4.9  # 2 % of amplification already compresses a 5 m wire by 43 N
    assert ringing.buckling[k] == pytest.approx(math.pi**2 * EI / L**2)
    assert f"buckling load ({math.pi**2 * EI / L**2:.3g} N)" in message


@pytest.mark.parametrize(
    "changes",
    [
        {"initial.state": "static"},  # the hook hanging at rest on the stretched wire
        {"length_profile.rate": 0.0},  # the ringing touches zero tension, no more
        {"length_profile.rate": 0.5},  # paid out, the ringing decays as L^(-3/4)
        {"beam.rayleigh_stiffness": 1e-4},  # crane-hoist's damping: 0.6 % at 128 rad/s
        {"reduction.method": "rigid"},  # no elastic coordinate
        {"beam.strain": "linear"},  # no geometric coupling (refused for other reasons)
    ],
)
def test_starts_that_keep_the_wire_taut_are_not_refused(changes):
    sc = taut_wire(**changes)
    preflight(sc, sc.to_model())


def test_the_check_is_the_models_not_the_integrators():
    for changes in (
        {"reduction.method": "craig-bampton", "reduction.bending_modes": 2},
        {"solver.method": "radau"},
    ):
        sc = taut_wire(**changes)
        with pytest.raises(ScenarioError, match="drops the 200 kg payload"):
            preflight(sc, sc.to_model())


def _chord_tip_energy(res):
    chord = np.arctan2(res["tip_y"].values, res["tip_x"].values)
    tip = np.stack([res["tip_x"].values, res["tip_y"].values], axis=1)
    energy = (res["energy_kinetic"] + res["energy_strain"] + res["energy_gravity"]).values
    return chord, tip, energy


def test_started_static_the_hoist_runs_at_the_users_step_and_matches_a_fine_step():
    """The last 2 s of the hoist (2 m to 1 m), started static, at h = 1e-3 s and at
    2.5e-4 s (itself within 4e-8 rad of 1.25e-4 s). At 1e-3 s every step is taken at
    once (no halving, 2 Newton iterations a step; the undeformed start took 7 and halved
    9,271 times). Measured against the fine step: chord angle 8.5e-7 rad, tip 9.5e-7 m,
    energy 0.012 J (of 2,000 J of hoisting work): generalized-alpha's O(h^2) error of
    the swing (omega = 3.1 rad/s at 1 m). The bounds are ten times that; a run that
    the wire's stiff modes destabilise is off by 1e-3 rad (rho_inf = 0.7 finished at
    1.75e-3 rad)."""
    runs = {}
    for h in (1e-3, 2.5e-4):
        sc = taut_wire(
            **{
                "beam.length": 2.0,
                "solver.t_end": 2.0,
                "solver.step": h,
                "initial.state": "static",
            }
        )
        runs[h] = simulate(sc)
        assert runs[h].complete
    coarse = runs[1e-3]
    assert coarse.dataset.attrs["rejected_steps"] == 0
    assert coarse.dataset.attrs["newton_iterations"] <= 2.5 * coarse.dataset.attrs["steps"]
    (c1, t1, e1), (c2, t2, e2) = (_chord_tip_energy(runs[h]) for h in (1e-3, 2.5e-4))
    assert np.max(np.abs(c1 - c2)) < 1e-5
    assert np.max(np.linalg.norm(t1 - t2, axis=1)) < 1e-5
    assert np.max(np.abs(e1 - e2)) < 0.12
    # taut throughout: the root's axial force stays within 10 % of the hook's weight
    force = coarse["root_axial_force"].values
    assert np.all(np.abs(force - 200.0 * 9.81) < 0.1 * 200.0 * 9.81)


@pytest.mark.slow
def test_the_ringing_estimate_is_the_fine_step_runs_peak_tension():
    """The dropped hook, 2 m to 1 m in 2 s, integrated at 1.25e-4 s past the check: the
    largest element tension of each half second against the estimate T + F (the
    initial load plus the ringing's amplitude): measured 4000, 4147, 4325, 5232 N,
    estimated 4067, 4329, 4680, 5181 N, within 9 %. (Its minimum is not the estimate's
    T - F: in compression the bowed wire is soft, as a slack rope, and the tension
    stops near zero; the refusal is about the compression the ringing would need.)"""
    sc = taut_wire(
        **{
            "beam.length": 2.0,
            "solver.t_end": 2.0,
            "solver.step": 1.25e-4,
            "output.interval": 5e-4,
        }
    )
    system = build_system(sc).system
    raw = integrate(make_stepper(system, sc, 2.0), 2.0, output_times(sc, 2.0))
    assert raw.complete
    lengths = np.array([system.model.length.value(float(t)) for t in raw.time])
    _, strains = membrane_states(10, EA, lengths, raw.q[:, system.coordinates["beam.e"]])
    tension = EA * strains
    ringing = drop_ringing(system, 2.0)
    edges = np.linspace(0.0, 2.0, 5)
    for a, b in itertools.pairwise(edges):
        measured = tension[(raw.time >= a) & (raw.time < b)].max()
        window = (ringing.times >= a) & (ringing.times < b)
        estimated = (ringing.tension + ringing.amplitude)[window].max()
        assert measured == pytest.approx(estimated, rel=0.09)


@pytest.mark.slow
def test_past_the_check_the_dropped_hook_diverges_and_the_static_one_does_not():
    """The whole hoist at the user's step: started undeformed (past the check) the run
    leaves the model's range before 8 s; started static it runs, without a halving, to
    within 1e-5 rad (chord) and 1e-5 m (tip) of a 1.25e-4 s run (measured 2.7e-6 rad and
    3.0e-6 m with the 6.25e-5 s one)."""
    sc = taut_wire()
    system = build_system(sc).system
    raw = integrate(
        make_stepper(system, sc, 8.0),
        8.0,
        output_times(sc, 8.0),
        observers=[DivergenceGuard(system, 8.0)],
    )
    assert not raw.complete and raw.time[-1] < 7.95
    runs = [
        simulate(taut_wire(**{"initial.state": "static", "solver.step": h}))
        for h in (1e-3, 1.25e-4)
    ]
    assert all(r.complete for r in runs)
    assert runs[0].dataset.attrs["rejected_steps"] == 0
    (c1, t1, _), (c2, t2, _) = (_chord_tip_energy(r) for r in runs)
    assert np.max(np.abs(c1 - c2)) < 1e-5
    assert np.max(np.linalg.norm(t1 - t2, axis=1)) < 1e-5
