"""Scenario files: built-ins, round trip, and one-line errors for bad input."""

import math

import pytest

from varbeam.model import ConstantRate, HubSupport, PinSupport, SmoothRamp, Tabulated, TipBody
from varbeam.scenario import ScenarioError, builtin_names, load_scenario, parse_scenario

MINIMAL = """
[beam]
length = 1.0
density = 2000.0
youngs_modulus = 2.0e8
radius = 0.03
"""


def test_builtins_are_the_papers_cases():
    assert {"spaghetti", "reverse-spaghetti"} <= set(builtin_names())
    for name, rate in (("spaghetti", 0.1), ("reverse-spaghetti", -0.1)):
        sc = load_scenario(name)
        model = sc.to_model()
        assert isinstance(model.length, ConstantRate) and model.length.rate == rate
        assert model.initial.theta == pytest.approx(-5 * math.pi / 12)
        assert model.elements == 5 and sc.solver.t_end == 5.0
        assert model.beam.area == pytest.approx(math.pi * 0.03**2)
        assert model.beam.second_moment == pytest.approx(math.pi * 0.03**4 / 4)
        assert isinstance(model.support, PinSupport)


def test_toml_round_trip():
    sc = load_scenario("spaghetti")
    again = parse_scenario(sc.to_toml())
    assert again == sc


def test_defaults_and_alternatives():
    sc = parse_scenario(MINIMAL)
    assert sc.to_model().length.rate == 0.0
    assert sc.solver.max_wall == 7200.0  # two hours (a run estimated longer is refused)
    text = (
        MINIMAL.replace("radius = 0.03", "area = 1e-3\nsecond_moment = 2e-8")
        + """
[length_profile]
kind = "smooth_ramp"
target_length = 2.0
duration = 3.0
[support]
kind = "hub"
[support.angle]
kind = "spin_up"
final_rate = 4.0
duration = 10.0
[tip_body]
mass = 2.0
inertia = 0.01
offset = 0.1
"""
    )
    model = parse_scenario(text).to_model()
    assert isinstance(model.length, SmoothRamp) and model.beam.area == 1e-3
    assert isinstance(model.support, HubSupport) and isinstance(model.tip, TipBody)
    table = (
        MINIMAL.replace("length = 1.0\n", "")
        + """
[length_profile]
kind = "table"
times = [0.0, 1.0, 6.0]
lengths = [1.0, 1.2, 0.9]
"""
    )
    assert isinstance(parse_scenario(table).to_model().length, Tabulated)


@pytest.mark.parametrize(
    "edit, message",
    [
        (("density = 2000.0", "density = -5.0"), "beam.density: input should be greater than 0"),
        (("density = 2000.0", "density = nan"), "beam.density"),
        (("density = 2000.0", "densty = 2000.0"), "did you mean 'density'"),
        (("radius = 0.03", "radius = 0.03\narea = 1.0"), "either beam.radius or"),
        (("[beam]", "[mesh]\nelements = 0\n[beam]"), "mesh.elements"),
        (("[beam]", "[mesh]\nelements = 100000\n[beam]"), "less than or equal to 20000"),
        (
            ("[beam]", "[solver]\nt_end = 1.0\n[output]\nsnapshots = [2.0]\n[beam]"),
            "outside [0, 1.0] s",
        ),
        (("[beam]", '[length_profile]\nkind = "constant_rate"\n[beam]'), "rate is required"),
        (
            ("[beam]", "[length_profile]\nrate = 0.1\nduration = 3.0\n[beam]"),
            "duration is not used",
        ),
        (("[beam]", '[support]\nkind = "hub"\n[beam]'), "needs a [support.angle]"),
        (
            ("[beam]", "[tip_body]\nmass = 1.0\ninertia = -1.0\noffset = 0.1\n[beam]"),
            "tip_body.inertia",
        ),
        (("[beam]", "[loads]\ngravity = [0.0]\n[beam]"), "loads.gravity"),
        (
            (
                "[beam]",
                '[support]\nkind = "hub"\n[support.angle]\nkind = "constant_rate"\n'
                "rate = 1.0\n[initial]\ntheta = 0.5\n[beam]",
            ),
            "not used with a [support.angle]",
        ),
        (("[beam]", "[reduction]\ncutoff_frequency = 50.0\n[beam]"), "only used with method"),
        (("[beam]", "[solver]\nrtol = 1e-3\n[beam]"), "solver.rtol is not used with fixed steps"),
        (("[beam]", '[solver]\nmethod = "radau"\nstep = 0.5\n[beam]'), "not used with method"),
        (("[beam]", "[output]\nsnapshots = [0.5, 0.5]\n[beam]"), "more than once"),
        (("[beam]", "[solver]\nmax_wall = 0.0\n[beam]"), "solver.max_wall: input should be"),
        (("[beam]", '[solver]\nmax_wall = "1 h"\n[beam]'), "solver.max_wall"),
        (
            ("[beam]", '[solver]\nmethod = "radau"\nmax_wall = 60.0\n[beam]'),
            "solver.max_wall is not used with method = 'radau'",
        ),
        (
            (
                "[beam]",
                '[reduction]\nmethod = "craig-bampton"\nbending_modes = 3\n'
                "cutoff_frequency = 50.0\n[beam]",
            ),
            "not both",
        ),
    ],
)
def test_bad_input_gives_one_line_naming_the_field(edit, message):
    old, new = edit
    with pytest.raises(ScenarioError) as info:
        parse_scenario(MINIMAL.replace(old, new, 1), "case.toml")
    text = str(info.value)
    assert "\n" not in text and text.startswith("case.toml: ")
    assert message in text


def test_malformed_and_binary_files(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[beam\nlength = ")
    with pytest.raises(ScenarioError, match="malformed TOML"):
        load_scenario(bad)
    bad.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(ScenarioError, match="not a UTF-8"):
        load_scenario(bad)
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load_scenario(tmp_path / "missing.toml")
    with pytest.raises(ScenarioError, match="no built-in scenario 'spagetti'"):
        load_scenario("spagetti")


def test_modified_validates_every_change():
    """model_copy(update=...) skips validation; varbeam.modified goes through the schema."""
    import varbeam
    from varbeam.scenario import ScenarioError

    sc = varbeam.load_scenario("spaghetti")
    new = varbeam.modified(sc, {"solver.t_end": 10, "length_profile.rate": -0.05})
    assert new.solver.t_end == 10.0 and new.length_profile.rate == -0.05
    assert sc.solver.t_end == 5.0 and new.name == "spaghetti"  # the original is unchanged
    assert new.solver.step == sc.solver.step and new.beam == sc.beam
    import numpy as np

    assert varbeam.modified(sc, {"mesh.elements": np.int64(7)}).mesh.elements == 7
    hub = varbeam.modified(
        sc,
        {
            "support.kind": "hub",
            "support.angle": {"kind": "constant_rate", "rate": 1.0},
            "initial.theta": None,  # None removes a key
        },
    )
    assert hub.support.angle.rate == 1.0 and hub.initial.theta == 0.0
    for changes, message in [
        ({"solver.tend": 10}, "unknown key 'solver.tend'; did you mean 't_end'?"),
        ({"solver.t_end": "10"}, "solver.t_end: input should be a valid number, got '10'"),
        ({"mesh.elements": 50000}, "mesh.elements: input should be less than or equal to 20000"),
        ({"solvr.t_end": 1.0}, "unknown key 'solvr'; did you mean 'solver'?"),
        ({"solver.t_end.x": 1.0}, "solver.t_end is a value, not a section"),
        ({"": 1.0}, "is not a key path"),
    ]:
        with pytest.raises(ScenarioError) as info:
            varbeam.modified(sc, changes)
        assert str(info.value).startswith("spaghetti (modified): ")
        assert message in str(info.value) and "\n" not in str(info.value)


def test_with_modes_keeps_its_behaviour():
    from varbeam.run.simulation import with_modes

    sc = load_scenario("spaghetti-cms")
    full = with_modes(sc, 0)
    assert full.reduction.method == "none" and full.reduction.cutoff_frequency is None
    red = with_modes(load_scenario("spaghetti"), 2, 1)
    assert (red.reduction.method, red.reduction.bending_modes, red.reduction.axial_modes) == (
        "craig-bampton",
        2,
        1,
    )
    cut = parse_scenario(
        MINIMAL.replace("[beam]", '[beam]\nstrain = "linear"')
        + '[reduction]\nmethod = "craig-bampton"\ncutoff_frequency = 200.0\n'
    )
    assert with_modes(cut, 3).reduction.cutoff_frequency is None


def test_element_limit_is_enforced_in_the_model_layer():
    from varbeam.model import MAX_ELEMENTS, Beam, BeamModel, ConstantRate
    from varbeam.scenario import schema

    assert schema.MAX_ELEMENTS is MAX_ELEMENTS == 20000
    beam, length = Beam.circular(0.03, 2000.0, 2.0e8), ConstantRate(1.0, 0.0)
    for n in (0, 50000, 2.0, True):
        with pytest.raises(ValueError, match=r"mesh\.elements must be an integer in 1\.\.20000"):
            BeamModel(beam, length, elements=n)
    assert BeamModel(beam, length, elements=MAX_ELEMENTS).elements == 20000


@pytest.mark.parametrize(
    "extra, message",
    [
        ('[support]\nkind = "trolley"\n[support.x]\nkind = "constant"\nvalue = 0.0', "support.y"),
        (
            '[support]\nkind = "trolley"\n[support.x]\nkind = "constant"\n'
            '[support.y]\nkind = "constant"\nvalue = 0.0',
            "support.x.value is required",
        ),
        (
            '[support]\nkind = "trolley"\n[support.x]\nkind = "table"\ntimes = [0.0, 1.0]\n'
            'values = [0.0, 1.0]\n[support.y]\nkind = "constant"\nvalue = 0.0',
            "support.x.times ends at 1.0 s",
        ),
        ('[support]\nkind = "pin"\n[support.x]\nkind = "constant"\nvalue = 0.0', "trolley"),
        ('[tip_load]\nframe = "body"', "at least one of force_x"),
        ('[tip_load]\n[tip_load.torque]\nkind = "constant"\nrate = 1.0', "tip_load.torque"),
        ('[tip_load]\nframe = "beam"\n[tip_load.torque]\nkind = "constant"\nvalue = 1.0', "frame"),
    ],
)
def test_trolley_and_tip_load_sections_are_checked(extra, message):
    text = load_scenario("spaghetti").to_toml().replace("[beam]", extra + "\n[beam]", 1)
    text = text.replace('[support]\nkind = "pin"\n\n', "", 1) if "[support]" in extra else text
    with pytest.raises(ScenarioError, match=message) as info:
        parse_scenario(text, "case.toml")
    assert "\n" not in str(info.value)


def test_trolley_and_tip_load_reach_the_model():
    from varbeam.model import TrolleySupport

    model = load_scenario("crane-trolley").to_model()
    assert isinstance(model.support, TrolleySupport)
    assert model.support.x.evaluate(4.0)[0] == pytest.approx(2.0)
    text = load_scenario("spaghetti").to_toml() + (
        '\n[tip_load]\nframe = "body"\n[tip_load.force_y]\nkind = "constant_rate"\n'
        "initial = 1.0\nrate = 2.0\n"
    )
    load = parse_scenario(text).to_model().tip_load
    assert load.frame == "body" and load.force_x is None
    assert load.profiles()[1].evaluate(1.0) == (3.0, 2.0, 0.0)


# ---------------------------------------------------------------------------
# one profile section for every profile of time
# ---------------------------------------------------------------------------
# (support.x last: the lines a test appends are its keys)
TROLLEY = (
    '[support]\nkind = "trolley"\n[support.y]\nkind = "constant"\nvalue = 0.0\n[support.x]\n{x}\n'
)
DRAG = "[loads.drag]\nfluid_density = 1000.0\nnormal_coefficient = 1.0\n"
TABLE = 'kind = "table"\ntimes = [0.0, 2.0, 5.0]\n{values} = [0.0, 1.0, 1.0]\n'


def profile_of(model, path):
    """The model's profile of the scenario key ``path``."""
    return {
        "support.angle": lambda: model.support.angle,
        "support.x": lambda: model.support.x,
        "tip_load.force_x": lambda: model.tip_load.force_x,
        "tip_load.torque": lambda: model.tip_load.torque,
        "loads.drag.velocity.y": lambda: model.loads[0].velocity[1],
    }[path]()


# the trolley's and the tip load's tables were once always splines
PROFILE_TABLES = {
    "support.angle": '[support]\nkind = "hub"\n[support.angle]\n' + TABLE.format(values="angles"),
    "support.x": TROLLEY.format(x=TABLE.format(values="values")),
    "tip_load.force_x": "[tip_load]\n[tip_load.force_x]\n" + TABLE.format(values="values"),
    "tip_load.torque": "[tip_load]\n[tip_load.torque]\n" + TABLE.format(values="values"),
    "loads.drag.velocity.y": DRAG + "[loads.drag.velocity.y]\n" + TABLE.format(values="values"),
}


@pytest.mark.parametrize("path", list(PROFILE_TABLES))
@pytest.mark.parametrize("interpolation", ["spline", "pchip", "smooth-step"])
def test_every_table_takes_an_interpolation(path, interpolation):
    text = MINIMAL + PROFILE_TABLES[path] + f'interpolation = "{interpolation}"\n'
    sc = parse_scenario(text)
    profile = profile_of(sc.to_model(), path)
    assert isinstance(profile, Tabulated) and profile.interpolation == interpolation
    if interpolation != "spline":  # both hold the last two points' value
        assert profile.value(3.5) == pytest.approx(1.0, abs=1e-15)
    again = parse_scenario(sc.to_toml())  # and the provenance TOML keeps it
    assert profile_of(again.to_model(), path).interpolation == interpolation


def test_one_profile_section_class_serves_every_profile_of_time():
    from varbeam.scenario import schema

    sc = parse_scenario(
        MINIMAL.replace("[beam]", PROFILE_TABLES["support.x"] + "\n[beam]")
        + '[support.angle]\nkind = "constant_rate"\nrate = 1.0\n'
        + '[tip_load]\n[tip_load.force_y]\nkind = "constant"\nvalue = 1.0\n'
        + '[tip_load.torque]\nkind = "smooth_ramp"\ntarget = 2.0\nduration = 1.0\n'
        + DRAG
        + '[loads.drag.velocity.x]\nkind = "constant"\nvalue = 0.3\n'
    )
    sections = list(sc.profile_sections())
    paths = [s.spec.path for s in sections]
    assert paths == [
        "length_profile",
        "support.angle",
        "support.x",
        "support.y",
        "loads.drag.velocity.x",
        "tip_load.force_y",
        "tip_load.torque",
    ]
    for section in sections:
        assert isinstance(section, schema.ProfileSection)
        # each use is a module-level class (importable by name, as pickle needs)
        assert getattr(schema, type(section).__name__) is type(section)
    import pickle

    assert pickle.loads(pickle.dumps(sc)) == sc
    # the kinds each use allows, the default first
    assert schema.LengthProfileSection.spec.kinds[0] == "constant_rate"
    assert schema.AngleProfileSection.spec.kinds[0] == "spin_up"
    assert schema.TorqueSection.spec.kinds[0] == "constant"
    units = {s.spec.path: s.spec.quantity.unit for s in sections}
    assert units["tip_load.torque"] == "N m" and units["loads.drag.velocity.x"] == "m/s"


@pytest.mark.parametrize(
    "extra, message",
    [
        (
            "[tip_load]\n[tip_load.force_y]\nkind = 'smooth_ramp'\ntarget = 1.0\nduration = -1.0",
            "tip_load.force_y.duration: input should be greater than 0, got -1.0 "
            "(expected ramp duration, s, > 0)",
        ),
        (
            "[tip_load]\n[tip_load.torque]\nkind = 'constant_rate'",
            "tip_load.torque.rate is required with kind = 'constant_rate' (d(torque)/dt, N m/s)",
        ),
        (
            TROLLEY.format(x="kind = 'smooth_ramp'\ntarget = 1.0"),
            "support.x needs target and duration with kind = 'smooth_ramp' "
            "(target: trolley x after the ramp, m; duration: ramp duration, s, > 0)",
        ),
        (
            TROLLEY.format(x="kind = 'constant'\nvalue = 1.0\nrate = 2.0"),
            "support.x.rate is not used with kind = 'constant' (it uses value)",
        ),
        (
            DRAG + "[loads.drag.velocity.x]\nkind = 'constant'\nvalu = 1.0",
            "unknown key 'loads.drag.velocity.x.valu'; did you mean 'value'? "
            "(allowed in loads.drag.velocity.x: kind, value, initial, rate, target, duration, "
            "start, times, values, interpolation, smoothing)",
        ),
        (
            DRAG + "[loads.drag.velocity.y]\n" + TABLE.format(values="values") + "\nstart = 1.0",
            "loads.drag.velocity.y.start is not used with kind = 'table' "
            "(it uses times, values, interpolation, smoothing)",
        ),
        (
            DRAG + "velocity = [1.0]",
            "loads.drag.velocity: list should have at least 2 items",
        ),
        (
            "[tip_load]\n[tip_load.torque]\n" + TABLE.format(values="values"),
            "tip_load.torque.times ends at 5.0 s, before solver.t_end = 6.0 s",
        ),
        (
            "[length_profile]\nkind = 'table'\ntimes = [0.0, 6.0]\nlengths = [1.0, -1.0]",
            "length_profile.lengths.1: input should be greater than 0, got -1.0 "
            "(expected table lengths, m, > 0)",
        ),
        (
            '[support]\nkind = "hub"\n[support.angle]\nkind = "spin_up"\nduration = 1.0',
            "support.angle needs final_rate and duration with kind = 'spin_up' "
            "(final_rate: d(angle)/dt after the spin-up, rad/s; duration: spin-up or ramp "
            "duration, s, > 0)",
        ),
        (
            "[length_profile]\nkind = 'spin_up'",
            "length_profile.kind: input should be 'constant_rate', 'smooth_ramp' or 'table'",
        ),
    ],
)
def test_profile_messages_name_the_key_and_what_is_allowed(extra, message):
    text = MINIMAL + extra + "\n[solver]\nt_end = 6.0\n"
    if "lengths" in extra:
        text = text.replace("length = 1.0\n", "", 1)
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, "case.toml")
    assert str(info.value).startswith(f"case.toml: {message}")
    assert "\n" not in str(info.value)
