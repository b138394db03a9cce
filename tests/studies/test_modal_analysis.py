"""``varbeam modes``: natural frequencies and mode shapes against length and hub rate.

The known answers are those the suite already checks the linearisation against
(tests/formulation/test_frequencies.py, tests/results/test_system_frequency.py,
tests/parts/test_membrane.py): the clamped-free and pinned-free
Euler-Bernoulli beam, Southwell's spinning cantilever, and the Rayleigh-Ritz bound of a
reduced model.
"""

import csv
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from tests.helpers import paper_beam, scenario
from varbeam.assembly.modes import system_frequencies
from varbeam.presentation.cli import app
from varbeam.presentation.cli.common import parse_range
from varbeam.run.simulation import build_system
from varbeam.studies.modal_analysis import modal_survey

runner = CliRunner()
CLAMPED_FREE = (1.8751040687, 4.6940911330, 7.8547574382)  # cos(bL) cosh(bL) = -1
PINNED_FREE = (3.9266023120479, 7.0685827456)  # tan(bL) = tanh(bL)


def cantilever(elements: int = 10, strain: str = "linear"):
    """The seed beam on a hub at rest, no gravity."""
    return scenario(
        "spaghetti",
        support={"kind": "hub", "angle": {"kind": "constant_rate", "rate": 0.0}},
        loads={"gravity": [0.0, 0.0]},
        length_profile={"rate": 0.0},
        mesh={"elements": elements},
        beam={"strain": strain},
        solver={"t_end": 1.0},
    )


def euler_bernoulli_scale(length: float) -> float:
    beam = paper_beam()
    return math.sqrt(beam.bending_stiffness / (beam.mass_per_length * length**4))


def test_cantilever_frequencies_and_first_shape():
    """n = 10: the bending frequencies are (beta_k L)^2 sqrt(EI / rho A L^4) from above
    (measured 8.6e-7, 5.0e-5, 4.8e-4 relative at both lengths: the L^-2 scaling is exact
    in mapped coordinates); the first shape is the clamped-free one to 1e-4 of its peak;
    and the frequencies are the step checks' own (system_frequencies), since the beam has
    no load to deflect it."""
    survey = modal_survey(cantilever(), lengths=[1.0, 2.0], count=3)
    assert survey.labels == ["full"]
    for i, length in enumerate((1.0, 2.0)):
        modes = survey.at("full", i)
        assert modes.rigid == 0 and modes.kinds[:3] == ("bending",) * 3
        exact = np.array(CLAMPED_FREE) ** 2 * euler_bernoulli_scale(length)
        error = modes.omega[:3] / exact - 1.0
        assert np.all(error > 0.0) and np.all(error < (2e-6, 1e-4, 1e-3)), error
        own = system_frequencies(build_system(cantilever()).system, length)
        # two eigensolvers (scipy's eigh, Cholesky + eigvalsh), each within
        # eps lambda_max / lambda_k of the exact value: 8.2e-12 in omega_1 (measured 2e-11
        # apart)
        assert np.allclose(modes.elastic, own.elastic, rtol=1e-10)
    bl = CLAMPED_FREE[0]
    x = survey.at("full", 0).xi * bl
    sigma = (math.cosh(bl) + math.cos(bl)) / (math.sinh(bl) + math.sin(bl))
    shape = np.cosh(x) - np.cos(x) - sigma * (np.sinh(x) - np.sin(x))
    shape /= shape[-1]
    assert np.max(np.abs(survey.at("full", 0).shapes[0, :, 1] - shape)) < 1e-4


def test_pinned_free_frequencies_without_gravity():
    """The pinned seed beam without gravity, n = 16: one free rotation (frequency 0, its
    shape the straight line L xi), then the pinned-free beam within the errors measured
    by tests/results/test_system_frequency.py (2.5e-6 and 4e-5, from above)."""
    sc = scenario("spaghetti", loads={"gravity": [0.0, 0.0]}, mesh={"elements": 16})
    survey = modal_survey(sc, lengths=[1.0, 1.5])
    for i, length in enumerate((1.0, 1.5)):
        modes = survey.at("full", i)
        assert modes.rigid == 1 and modes.kinds[0] == "pendulum"
        assert modes.omega[0] == pytest.approx(0.0, abs=1e-4) and modes.unstable == 0
        # exact, not to eps lambda_max / gap (1e-6 here): without gravity the theta row
        # and column of the stiffness are zero, which the Cholesky reduction and the
        # tridiagonalisation keep, so the rotation is an exact eigenvector (measured 1e-16)
        assert np.allclose(modes.shapes[0, :, 1], modes.xi, atol=1e-9)
        exact = np.array(PINNED_FREE) ** 2 * euler_bernoulli_scale(length)
        error = modes.elastic[:2] / exact - 1.0
        assert np.all(error > 0.0) and np.all(error < (5e-6, 5e-5)), error


@pytest.mark.parametrize("omega", [2.0, 4.0])
def test_spinning_cantilever_stiffens_as_southwell_says(omega):
    """About the steady spin the quadratic strain's first chordwise frequency is
    omega^2 = omega_0^2 + (1.193 - 1) Omega^2, the linear strain's omega_0^2 - Omega^2,
    within the Coriolis coupling to the axial modes that both closed forms neglect
    ((2 Omega / 497)^2 relative), as in tests/parts/test_membrane.py."""
    coriolis = (2.0 * omega / 497.0) ** 2
    quadratic = modal_survey(cantilever(strain="quadratic"), [1.0], [0.0, omega])
    linear = modal_survey(cantilever(strain="linear"), [1.0], [0.0, omega])
    w0 = quadratic.at("full", 0, 0).omega[0]
    assert w0 == pytest.approx(16.678, rel=1e-4)
    wq = quadratic.at("full", 0, 1).omega[0]
    wl = linear.at("full", 0, 1).omega[0]
    assert wq**2 == pytest.approx(w0**2 + 0.193 * omega**2, rel=coriolis)
    assert wl**2 == pytest.approx(w0**2 - omega**2, rel=coriolis)
    assert wq > w0 > wl


def test_reduced_frequencies_bound_the_full_ones_from_above():
    """Rayleigh-Ritz: the Craig-Bampton space is a subspace of the nodal one, so the k-th
    frequency of a reduced model is at least the full model's, exactly when both are
    linearised about the same state (the pinned beam without gravity: e = 0). With
    gravity each is linearised about its own sag, which the reduced basis represents
    differently: the pendulum frequency of cms-4-1 is then 4.5e-7 below the full one
    (measured), the elastic ones stay above. Keeping every mode (10 bending, 5 axial on
    5 elements) is the full model.

    Round-off, eps lambda_max / lambda_k relative in omega_k (Weyl): the pendulum mode
    3.8e-10, the first elastic one 1.4e-12, 2.3e-14 and less for the modes a reduced
    basis holds exactly (their margin is zero: measured 1.7e-14 and -6.7e-16 for the
    fourth and fifth of cms-4-1); the other modes are above the full model's by 9e-6 or
    more. Hence the slack 1e-12 (no gravity; the free rotation is exactly 0 in both),
    and 1e-8 for all modes against the full model."""
    for gravity, slack in (([0.0, 0.0], 1e-12), ([0.0, -9.81], 1e-6)):
        sc = scenario("spaghetti", loads={"gravity": gravity})
        for kept in ((1, 0), (2, 0), (4, 1)):
            survey = modal_survey(sc, [1.0, 1.5], modes=kept)
            reduced = survey.labels[1]
            assert reduced.startswith(f"cms-{kept[0]}-{kept[1]}")
            for i in range(2):
                full, red = survey.at("full", i).omega, survey.at(reduced, i).omega
                assert np.all(red >= full[: red.size] * (1.0 - slack)), (kept, red, full)
                assert np.all(red[1:] >= full[1 : red.size] * (1.0 - 1e-12))
            ratios = [r["ratio_to_full"] for r in survey.rows() if r["model"] == reduced]
            assert all(r is None or r >= 1.0 - slack for r in ratios)
    every = modal_survey(sc, [1.0], modes=(10, 5))
    assert np.allclose(every.at(every.labels[1], 0).omega, every.at("full", 0).omega, rtol=1e-8)


def test_the_scenarios_reduction_and_steps_per_period():
    """spaghetti-cms compares its own one-mode model; the step (1 ms) gives 2 pi / (omega h)
    steps a period, and a mode counts as resolved at 4 (elastic) or 20 (pendulum)."""
    survey = modal_survey(scenario("spaghetti-cms"), count=2)
    assert survey.labels == ["full", "cms-1-0"]
    assert survey.lengths.tolist() == [1.0, 1.5]  # the run's shortest and longest
    for row in survey.rows():
        steps = 2.0 * math.pi / (row["omega_rad_s"] * 1e-3)
        assert row["steps_per_period"] == pytest.approx(steps)
        assert row["resolved"] is (steps >= (20 if row["kind"] == "pendulum" else 4))
    coarse = modal_survey(scenario("spaghetti", solver={"step": 0.02}), [1.0], count=3)
    steps = [r["steps_per_period"] for r in coarse.rows()]
    assert steps == pytest.approx([81.9, 4.34, 1.33], rel=2e-3)
    assert [r["resolved"] for r in coarse.rows()] == [True, True, False]


def test_parse_range():
    assert parse_range("1:2:3", "--lengths", positive=True).tolist() == [1.0, 1.5, 2.0]
    assert parse_range("2.5", "--lengths", positive=True).tolist() == [2.5]
    assert parse_range("1:1:4", "--lengths", positive=True).tolist() == [1.0]
    assert parse_range("-2:2:3", "--hub-rates", positive=False).tolist() == [-2.0, 0.0, 2.0]


def invoke(*args):
    return runner.invoke(app, ["modes", *(str(a) for a in args)])


def test_cli_table_csv_and_figures(tmp_path):
    """The Campbell survey of the spin-up with a two-mode reduction: the table on stdout,
    the CSV with one row per model, grid point and mode, every figure written."""
    table, figures = tmp_path / "modes.csv", tmp_path / "figs"
    res = invoke(
        "spin-up", "--hub-rates", "0:6:4", "--lengths", "8:10:2", "--modes", "2",
        "--count", "3", "--csv", table, "--plot", figures,
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "spin-up: natural frequencies (h = 0.01 s)" in res.stdout
    assert "cms-2-0+5" in res.stdout and "Ω (rad/s)" in res.stdout
    with table.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == [
        "model", "length_m", "hub_rate_rad_s", "mode", "kind", "omega_rad_s",
        "frequency_hz", "steps_per_period", "resolved", "ratio_to_full", "unstable", "branch",
    ]  # fmt: skip
    assert len(rows) == 2 * 2 * 4 * 3  # models x lengths x rates x modes
    survey = modal_survey(scenario("spin-up"), [8.0, 10.0], [0.0, 2.0, 4.0, 6.0], (2, 0), 3)
    for row, expected in zip(rows, survey.rows(), strict=True):
        assert row["model"] == expected["model"] and row["kind"] == expected["kind"]
        # the same eigensolutions again (deterministic) through the CSV's repr digits
        assert float(row["omega_rad_s"]) == pytest.approx(expected["omega_rad_s"], rel=1e-12)
        assert float(row["frequency_hz"]) == pytest.approx(
            float(row["omega_rad_s"]) / (2 * math.pi), rel=1e-12
        )
        assert (row["ratio_to_full"] == "") is (row["model"] == "full")
    # the first bending frequency rises with the spin (quadratic strain) and falls as L^-2
    first = [r for r in rows if r["model"] == "full" and r["mode"] == "1"]
    at10 = [float(r["omega_rad_s"]) for r in first if r["length_m"] == "10.0"]
    assert np.all(np.diff(at10) > 0.0)
    names = sorted(p.name for p in figures.iterdir())
    assert names == [
        "spin-up_campbell.png",
        "spin-up_campbell_L10.png",
        "spin-up_mode_shapes.png",
        "spin-up_mode_shapes_L10.png",
        "spin-up_modes_vs_length.png",
    ]
    assert all((figures / n).stat().st_size > 10_000 for n in names)


def test_cli_default_lengths_are_the_runs_extremes():
    res = invoke("crane-hoist", "--count", "2")
    assert res.exit_code == 0, res.output
    lines = [line for line in res.stdout.splitlines() if "full" in line]
    assert [line.split("│")[2].strip() for line in lines] == ["1", "1", "5", "5"]
    assert "pendulum" in res.stdout and "unstable" not in res.stdout


@pytest.mark.parametrize(
    "args, message",
    [
        (["spaghetti", "--lengths", "2:1:0"], "--lengths takes A:B:N"),
        (["spaghetti", "--lengths", "-1"], "0 < A <= B"),
        (["spaghetti", "--lengths", "0:1:3"], "0 < A <= B"),
        (["spaghetti", "--lengths", "1:2"], "--lengths takes A:B:N"),
        (["spaghetti", "--lengths", "1:2:1"], "N = 1 only when A = B"),
        (["spaghetti", "--lengths", "1:2:x"], "N >= 1 an integer"),
        (["spin-up", "--hub-rates", "6:0:3"], "--hub-rates takes A:B:N"),
        (["spin-up", "--hub-rates", "0:nan:3"], "--hub-rates takes A:B:N"),
        (["spin-up", "--hub-rate", "1", "--hub-rates", "0:1:2"], "not both"),
        (["spaghetti", "--hub-rate", "2"], "--hub-rate needs a hub support"),
        (["spaghetti", "--count", "0"], "--count must be an integer >= 1"),
        (["spaghetti", "--modes", "x"], "--modes takes B or B,A"),
        (["spaghetti", "--modes", "11"], "reduction.bending_modes must be in 0..10"),
        (["no-such-scenario"], "no built-in scenario"),
    ],
)
def test_cli_refuses_bad_arguments_in_one_line(args, message):
    res = invoke(*args)
    assert res.exit_code == 2, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and message in lines[0], res.output


def test_hanging_wire_is_stiffened_by_the_tension_of_its_load():
    """crane-hoist (quadratic strain): linearised about its hanging equilibrium, the wire
    carries the hook's weight, T = (200 kg + rho A L / 2) g at mid-length, and vibrates
    laterally as a beam under tension, omega_n^2 = (n pi / L)^2 T / rho A
    + (n pi / L)^4 EI / rho A, within 0.6 % at 5 m and 0.2 % at 2 m (measured; the
    formula's ends are pinned and its tension uniform); the swing is the pendulum's
    sqrt(g / L) of the heavy hook, within 0.13 %."""
    survey = modal_survey(scenario("crane-hoist"), [5.0, 2.0])
    rho_a = 7850.0 * math.pi * 0.005**2
    ei = 2.1e11 * math.pi * 0.005**4 / 4.0
    for i, length in enumerate((5.0, 2.0)):
        modes = survey.at("full", i)
        assert modes.kinds[0] == "pendulum" and modes.unstable == 0
        assert modes.omega[0] == pytest.approx(math.sqrt(9.81 / length), rel=1.3e-3)
        tension = (200.0 + rho_a * length / 2.0) * 9.81
        bending = [w for w, k in zip(modes.omega, modes.kinds, strict=True) if k == "bending"]
        for n, omega in zip((1, 2), bending, strict=False):
            k = n * math.pi / length
            exact = math.sqrt((k**2 * tension + k**4 * ei) / rho_a)
            assert omega == pytest.approx(exact, rel=6e-3), (length, n)


def test_modes_are_followed_by_their_shapes_where_they_cross(tmp_path, monkeypatch):
    """crane-hoist from 1 m to 5 m (9 lengths): the hook bouncing on the wire (axial,
    287 rad/s at 1 m, falling as L^-1/2) is crossed by the wire's second and third
    string modes (falling as L^-1): sorted by frequency, "mode 3" is axial up to 2 m and
    bending beyond. Followed by the MAC of the shapes, each branch keeps its kind at
    every length, the axial one moving from third to fifth place, consecutive shapes
    alike (MAC > 0.9), and the figure draws the branches, not the ranks."""
    from varbeam.presentation.plotting import modes as figures
    from varbeam.studies.modal_analysis import modal_assurance

    lengths = np.linspace(1.0, 5.0, 9)
    survey = modal_survey(scenario("crane-hoist"), lengths)
    by_rank = [survey.at("full", i).kinds[2] for i in range(lengths.size)]
    assert by_rank[0] == "axial" and by_rank[-1] == "bending"  # sorting swaps the kinds
    tracked = survey.branches("full")
    assert tracked.shown == [0, 1, 2, 3, 4]  # the fifth enters the lowest four at 4.5 m
    for b in tracked.shown:
        assert len(set(tracked.kinds[b])) == 1, (b, tracked.kinds[b])
    assert tracked.kind(2) == "axial" and tracked.number[:, 2].tolist() == [
        3,
        3,
        3,
        4,
        4,
        4,
        4,
        5,
        5,
    ]
    axial = [
        next(w for w, k in zip(m.omega, m.kinds, strict=True) if k == "axial")
        for m in (survey.at("full", i) for i in range(lengths.size))
    ]
    assert np.array_equal(tracked.omega[:, 2], axial)
    for i in range(1, lengths.size):
        before = survey.at("full", i - 1).shapes[tracked.number[i - 1] - 1]
        after = survey.at("full", i).shapes[tracked.number[i] - 1]
        assert np.all(np.diag(modal_assurance(before, after))[tracked.shown] > 0.9)
    # the table's branch column and the figure's lines follow the branches
    rows = [r for r in survey.rows() if r["kind"] == "axial"]
    assert {r["branch"] for r in rows} == {3}
    drawn = {}
    real = figures._save

    def keep(fig, path):
        drawn.update({line.get_label(): line.get_ydata() for line in fig.axes[0].get_lines()})
        return real(fig, path)

    monkeypatch.setattr(figures, "_save", keep)
    figures.plot_frequencies(survey, tmp_path / "f.png")
    assert np.array_equal(drawn["full: mode 3 (axial)"], axial)
