"""Likely unit mistakes: one warning line per key, naming the value; --strict refuses them."""

import math

import pytest
from typer.testing import CliRunner

from varbeam.presentation.cli import app
from varbeam.scenario import parse_scenario, unit_warnings

BEAM = """
[beam]
length = {length}
density = 2000.0
youngs_modulus = {e}
radius = {radius}
"""


def make(length=1.0, e=2.0e8, radius=0.03, extra=""):
    return parse_scenario(BEAM.format(length=length, e=e, radius=radius) + extra)


def test_the_papers_scenarios_raise_no_warning():
    from varbeam.scenario import builtin_names, load_scenario

    for name in builtin_names():
        assert unit_warnings(load_scenario(name)) == [], name


@pytest.mark.parametrize(
    "kw, key, value",
    [
        ({"extra": "[initial]\ntheta = -75.0\n"}, "initial.theta", "-75 rad"),
        (
            {"extra": "[tip_body]\nmass = 1.0\ninertia = 0.1\noffset = 0.1\nangle = -90.0\n"},
            "tip_body.angle",
            "-90 rad",
        ),
        (
            {
                "extra": '[support]\nkind = "hub"\n[support.angle]\nkind = "constant_rate"\n'
                "initial = 30.0\nrate = 1.0\n"
            },
            "support.angle.initial",
            "30 rad",
        ),
        (
            {
                "extra": '[support]\nkind = "hub"\n[support.angle]\nkind = "smooth_ramp"\n'
                "target = 90.0\nduration = 1.0\n"
            },
            "support.angle.target",
            "90 rad",
        ),
        (
            {
                "extra": '[support]\nkind = "hub"\n[support.angle]\nkind = "table"\n'
                "times = [0.0, 1.0, 5.0]\nangles = [0.0, 45.0, 90.0]\n"
            },
            "support.angle.angles",
            "45 rad (at t = 1 s)",
        ),
        ({"radius": 30.0}, "beam.radius", "30 m"),
        ({"length": 1000.0, "radius": 30.0}, "beam.length", "1000 m with beam.radius = 30 m"),
        ({"e": 200.0}, "beam.youngs_modulus", "200 Pa"),
        ({"e": 2.0e14}, "beam.youngs_modulus", "2e+14 Pa"),
    ],
)
def test_likely_unit_mistakes_are_flagged(kw, key, value):
    found = unit_warnings(make(**kw))
    assert len(found) == 1, found
    assert found[0].startswith(f"{key} = {value}") and "\n" not in found[0]


def test_values_within_the_limits_are_not_flagged():
    assert unit_warnings(make(extra=f"[initial]\ntheta = {-2 * math.pi}\n")) == []
    assert unit_warnings(make(radius=0.19)) == []  # 0.19 L0: a stubby beam, not millimetres
    assert unit_warnings(make(length=200.0, radius=0.5)) == []  # a long, thick cable
    assert unit_warnings(make(e=1e5)) == [] and unit_warnings(make(e=1e13)) == []
    area = parse_scenario(
        "[beam]\nlength = 1.0\ndensity = 1.0\nyoungs_modulus = 1e9\narea = 3.0\n"
        "second_moment = 1.0\n"
    )
    assert unit_warnings(area)[0].startswith("beam.area = 3 m^2 (radius 0.977 m)")


runner = CliRunner()


def test_cli_warns_once_per_key_and_strict_refuses(tmp_path):
    path = tmp_path / "deg.toml"
    path.write_text(
        BEAM.format(length=1.0, e=2.0e8, radius=0.03)
        + "[initial]\ntheta = -75.0\n[solver]\nt_end = 0.1\n"
    )
    res = runner.invoke(app, ["validate", str(path)])
    assert res.exit_code == 0
    assert [ln for ln in res.stderr.splitlines() if ln.startswith("warning:")] == [
        "warning: initial.theta = -75 rad is beyond ±2π (one turn): did you give degrees? "
        "(-75 degrees would be -1.309 rad)"
    ]
    res = runner.invoke(app, ["run", str(path)])
    assert res.exit_code == 0, res.output
    assert res.stderr.count("warning: initial.theta = -75 rad") == 1
    for command in ("validate", "run"):
        res = runner.invoke(app, [command, str(path), "--strict"])
        assert res.exit_code == 2, res.output
        err = res.stderr.strip()
        assert err.count("\n") == 0 and err.startswith(f"error: {path}: initial.theta = -75 rad")
        assert "--strict" in err and "steps" not in res.stderr


def test_compare_prints_the_warning_once(tmp_path):
    path = tmp_path / "soft.toml"
    path.write_text(
        # Craig-Bampton models need the linear strain (the quadratic one is full-model only)
        BEAM.format(length=1.0, e=2.0e8, radius=0.3)
        + 'strain = "linear"\n[solver]\nt_end = 0.05\nstep = 1e-3\n'
    )
    res = runner.invoke(
        app,
        ["compare", str(path), "--modes", "1,2", "--output-dir", str(tmp_path), "--repeats", "2"],
    )
    assert res.exit_code == 0, res.output
    assert res.stderr.count("warning: beam.radius = 0.3 m") == 1


WINCH = """
[beam]
density = 2000.0
youngs_modulus = 2.0e8
radius = 0.03
[length_profile]
kind = "table"
times = [0.0, 1.0, 2.0, 3.0, 5.0]
lengths = [1.0, 1.0, 1.5, 1.5, 1.5]
{extra}
[solver]
t_end = {t_end}
"""


def test_a_spline_that_leaves_its_points_is_flagged():
    from varbeam.scenario.checks import scenario_warnings, table_warnings

    found = table_warnings(parse_scenario(WINCH.format(extra="", t_end=5.0)))
    assert len(found) == 1
    assert found[0].startswith(
        "length_profile: the spline through the table leaves the range of its lengths "
        "[1, 1.5] m: 0.8535 m at t = 0.4538 s (rate at t = 0: -0.691 m/s)"
    )
    assert 'length_profile.interpolation = "pchip"' in found[0] and "\n" not in found[0]
    for interpolation in ("pchip", "smooth-step"):
        sc = parse_scenario(WINCH.format(extra=f'interpolation = "{interpolation}"', t_end=5.0))
        assert table_warnings(sc) == [] and scenario_warnings(sc) == []
        assert sc.to_model().length.interpolation == interpolation
    # data a spline follows without overshoot: no warning
    linear = WINCH.replace("[1.0, 1.0, 1.5, 1.5, 1.5]", "[1.0, 1.1, 1.2, 1.3, 1.5]")
    assert table_warnings(parse_scenario(linear.format(extra="", t_end=5.0))) == []
    hub = parse_scenario(
        BEAM.format(length=1.0, e=2.0e8, radius=0.03)
        + '[support]\nkind = "hub"\n[support.angle]\nkind = "table"\n'
        "times = [0.0, 1.0, 2.0, 3.0]\nangles = [0.0, 0.0, 1.0, 1.0]\n[solver]\nt_end = 3.0\n"
    )
    (line,) = table_warnings(hub)
    assert line.startswith("support.angle: the spline through the table leaves the range")
    assert 'support.angle.interpolation = "pchip"' in line
    # every table is checked, in its own unit: a fluid velocity's log
    drag = parse_scenario(
        BEAM.format(length=1.0, e=2.0e8, radius=0.03)
        + "[loads.drag]\nfluid_density = 1000.0\nnormal_coefficient = 1.0\n"
        '[loads.drag.velocity.x]\nkind = "table"\n'
        "times = [0.0, 1.0, 2.0, 3.0]\nvalues = [0.0, 0.0, 1.0, 1.0]\n[solver]\nt_end = 3.0\n"
    )
    (line,) = table_warnings(drag)
    assert line.startswith(
        "loads.drag.velocity.x: the spline through the table leaves the range of its values "
        "[0, 1] m/s:"
    )
    assert "m/s^2); for logged data use loads.drag.velocity.x.interpolation" in line


def test_interpolation_is_a_table_key():
    from typing import get_args

    from varbeam.model.profiles import INTERPOLATIONS
    from varbeam.scenario import ScenarioError
    from varbeam.scenario.schema import Interpolation

    assert get_args(Interpolation) == INTERPOLATIONS
    with pytest.raises(ScenarioError, match=r"length_profile\.interpolation is not used with kind"):
        parse_scenario(
            BEAM.format(length=1.0, e=2.0e8, radius=0.03)
            + '[length_profile]\nrate = 0.1\ninterpolation = "pchip"\n'
        )
    with pytest.raises(
        ScenarioError, match="input should be 'spline', 'pchip', 'smooth-step' or 'smoothing'"
    ):
        parse_scenario(WINCH.format(extra='interpolation = "cubic"', t_end=5.0))
    # the provenance TOML of a table run reads back to the same interpolation
    sc = parse_scenario(WINCH.format(extra='interpolation = "smooth-step"', t_end=5.0))
    assert parse_scenario(sc.to_toml()).length_profile.interpolation == "smooth-step"


def test_a_smooth_step_table_runs_through_the_kernels():
    """The quintic PPoly (6 coefficient rows) is what the kernels evaluate during the run."""
    import numpy as np

    from varbeam.assembly.system import assemble
    from varbeam.parts.profiles import profile_eval
    from varbeam.run.simulation import simulate

    sc = parse_scenario(WINCH.format(extra='interpolation = "smooth-step"', t_end=1.5))
    result = simulate(sc)
    assert result.complete
    length = assemble(sc.to_model()).compiled.length
    t = result["time"].values
    in_kernels = [profile_eval(length, 0, float(s))[0] for s in t]
    assert np.array_equal(result["length"].values, in_kernels)


# ---------------------------------------------------------------------------
# every table's interpolation, smoothing logged data, the 2 g warning, the start
# ---------------------------------------------------------------------------

TROLLEY = """
[beam]
length = 1.0
density = 7850.0
youngs_modulus = 2.1e11
radius = 0.012
[support]
kind = "trolley"
[support.x]
kind = "table"
times = {times}
values = {values}
{extra}
[support.y]
kind = "constant"
value = 0.0
[initial]
theta = -1.5707963267948966
[solver]
t_end = 6.0
"""
HOLD_MOVE_HOLD = ([0.0, 1.0, 2.0, 4.0, 5.0, 6.0], [0.0, 0.0, 0.0, 3.0, 3.0, 3.0])


def trolley(times=HOLD_MOVE_HOLD[0], values=HOLD_MOVE_HOLD[1], extra=""):
    return parse_scenario(TROLLEY.format(times=times, values=values, extra=extra))


def test_every_table_takes_the_interpolation_choices():
    """The trolley's hold / move / hold path (0 m to 3 m between 2 and 4 s): a spline
    backs to -0.144 m in the first hold and overshoots to 3.144 m (the overshoot
    warning says so); with support.x.interpolation = "smooth-step" the path stays in
    [0, 3] m and holds still. A 0 / -50 / 0 N tip-force pulse: the spline swings
    between -322 N and +325 N, the smooth-step stays in [-50, 0] N."""
    from varbeam.scenario.checks import table_warnings

    (line,) = table_warnings(trolley())
    assert line.startswith("support.x: the spline through the table leaves the range of its")
    assert "3.144 m at t = 4.423 s" in line
    step = trolley(extra='interpolation = "smooth-step"')
    assert table_warnings(step) == []
    path = step.support.x.to_profile()
    (_, low), (_, high) = path.extremes()
    assert (low, high) == (0.0, 3.0) and path.rate_at(1.5) == 0.0
    pulse = BEAM.format(length=1.0, e=2.0e8, radius=0.03) + (
        '[tip_load.force_y]\nkind = "table"\ntimes = [0.0, 0.5, 0.6, 0.7, 1.0, 2.0]\n'
        "values = [0.0, 0.0, -50.0, 0.0, 0.0, 0.0]\n{extra}\n[solver]\nt_end = 2.0\n"
    )
    force = parse_scenario(pulse.format(extra="")).tip_load.force_y.to_profile()
    (_, low), (_, high) = force.extremes()
    assert low < -300.0 and high > 300.0
    force = parse_scenario(pulse.format(extra='interpolation = "smooth-step"'))
    (_, low), (_, high) = force.tip_load.force_y.to_profile().extremes()
    assert (low, high) == (-50.0, 0.0)


def _noisy_winch(interpolation: str, extra: str = "") -> str:
    """crane-hoist's 5 m -> 1 m in 8 s logged every 0.05 s with 5 mm of noise."""
    import numpy as np

    t = np.arange(161) * 0.05
    tau = t / 8.0
    length = 5.0 - 4.0 * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
    noisy = length + np.random.default_rng(23).normal(0.0, 0.005, t.size)
    return (
        "[beam]\ndensity = 7850.0\nyoungs_modulus = 2.1e11\nradius = 0.005\n"
        f'[length_profile]\nkind = "table"\ntimes = {t.tolist()}\nlengths = {noisy.tolist()}\n'
        f'interpolation = "{interpolation}"\n{extra}\n[loads]\ntip_mass = 200.0\n'
        '[initial]\nstate = "static"\n[solver]\nt_end = 8.0\n'
    )


def test_a_table_implying_more_than_2_g_is_flagged_and_smoothing_is_not():
    """The noisy winch log: a spline through it implies |L''| = 29.6 m/s^2 (3.02 g) at
    t = 0.2 s, PCHIP 59.8 m/s^2 (6.1 g); its smoothing spline (GCV) peaks at 0.40 m/s^2,
    near the logged ramp's own (10 / sqrt(3)) 4 m / (8 s)^2 = 0.36 m/s^2. A trolley
    table stepping 3 m in 0.5 s by "smooth-step" implies (10 / sqrt(3)) 3 m / (0.5 s)^2
    = 69.3 m/s^2 and is flagged too; the built-in scenarios are not."""
    from varbeam.scenario import builtin_names, load_scenario
    from varbeam.scenario.checks import acceleration_warnings, scenario_warnings

    (line,) = acceleration_warnings(parse_scenario(_noisy_winch("spline")))
    assert line.startswith(
        "length_profile: the table implies an acceleration of -29.61 m/s^2 (3.02 g) at "
        "t = 0.2 s (length = 5.002 m), above 2 g"
    )
    assert 'length_profile.interpolation = "smoothing"' in line and "\n" not in line
    (line,) = acceleration_warnings(parse_scenario(_noisy_winch("pchip")))
    assert "(6.1 g) at t = 1.45 s" in line
    smooth = parse_scenario(_noisy_winch("smoothing"))
    assert scenario_warnings(smooth) == []
    _, acc = smooth.to_model().length.acceleration_extreme()
    assert abs(acc) < 2.0 * 10.0 / 3.0**0.5 * 4.0 / 8.0**2
    # L(0) of a smoothed table is the curve's, not the first logged point's
    assert smooth.initial_length == pytest.approx(5.0, abs=0.005)
    assert smooth.initial_length == smooth.to_model().initial_length
    # a given smoothing parameter, read back from the provenance TOML
    given = parse_scenario(_noisy_winch("smoothing", "smoothing = 0.0"))
    assert parse_scenario(given.to_toml()).length_profile.smoothing == 0.0
    assert acceleration_warnings(given)  # lam = 0 interpolates the noise
    fast = trolley([0.0, 1.0, 1.5, 6.0], [0.0, 0.0, 3.0, 3.0], 'interpolation = "smooth-step"')
    (line,) = acceleration_warnings(fast)
    assert (
        line.startswith("support.x: the table implies an acceleration of")
        and "69.28 m/s^2 (7.06 g) at t = 1.106 s" in line
    )
    assert "the programme itself moves that fast" in line
    for name in builtin_names():
        assert acceleration_warnings(load_scenario(name)) == [], name


def test_smoothing_is_refused_where_it_does_not_apply():
    from varbeam.scenario import ScenarioError

    with pytest.raises(ScenarioError, match=r"support\.x\.smoothing is only used with support"):
        trolley(extra='interpolation = "pchip"\nsmoothing = 1.0')
    with pytest.raises(ScenarioError, match="needs at least 5 points, got 4"):
        trolley([0.0, 1.0, 2.0, 6.0], [0.0, 0.0, 3.0, 3.0], 'interpolation = "smoothing"')
    with pytest.raises(ScenarioError, match=r"support\.x\.smoothing: input should be greater"):
        trolley(extra='interpolation = "smoothing"\nsmoothing = -1.0')


def test_an_undeformed_start_under_a_heavy_payload_is_flagged():
    """ "Heavy": a payload heavier than the beam. crane-hoist's 200 kg hook on its 3.08 kg
    wire, started undeformed, is flagged; started static (the built-in), not; nor the
    seed pendulum without a payload, a 2 kg hook on a 5.65 kg beam (crane-payload),
    a rigid model, or a heavy payload without gravity on a pin (nothing loads it)."""
    from varbeam import modified
    from varbeam.scenario import load_scenario
    from varbeam.scenario.checks import start_warnings

    hoist = load_scenario("crane-hoist")
    assert start_warnings(hoist) == []  # the built-in starts static
    undeformed = modified(hoist, {"initial.state": "undeformed"})
    (line,) = start_warnings(undeformed)
    assert line.startswith(
        "initial.state = 'undeformed' with a 200 kg payload, 64.9 times the beam's 3.08 kg"
    )
    assert "will ring" in line and "initial.state = 'static'" in line
    trolley_crane = modified(load_scenario("crane-trolley"), {"initial.state": "undeformed"})
    assert len(start_warnings(trolley_crane)) == 1  # a 20 kg tip body on a 3.55 kg rod
    assert start_warnings(load_scenario("spaghetti")) == []
    assert start_warnings(load_scenario("crane-payload")) == []
    assert start_warnings(modified(undeformed, {"reduction.method": "rigid"})) == []
    assert start_warnings(modified(undeformed, {"loads.gravity": [0.0, 0.0]})) == []
