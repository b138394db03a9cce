"""Scenario files: the TOML schema, its validation, and the mapping onto the model.

A scenario is what a user writes; :meth:`Scenario.to_model` turns it into the
:class:`~varbeam.model.BeamModel` that the formulation consumes. All quantities
are SI: m, kg, s, Pa, rad.

Every section rejects unknown keys and non-finite numbers; the ranges are in the
field descriptions, and :func:`varbeam.scenario.errors.format_validation_error`
turns a failure into one line that names the key path and the allowed range.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Annotated, Any, ClassVar, Literal

from pydantic import BaseModel, ConfigDict, Field, create_model, model_validator

from varbeam.model import (
    MAX_ELEMENTS,
    SMOOTHING_POINTS,
    Beam,
    BeamModel,
    ConstantRate,
    HubSupport,
    InitialState,
    PinSupport,
    Profile,
    RayleighDamping,
    SmoothRamp,
    SpinUp,
    Tabulated,
    TipBody,
    TipLoad,
    TipMass,
    TrolleySupport,
)
from varbeam.parts.drag import Drag

__all__ = [
    "MAX_ELEMENTS",
    "PROFILE_KINDS",
    "ProfileSection",
    "ProfileSpec",
    "Quantity",
    "Scenario",
    "key_quantity",
    "profile_section",
]

Positive = Annotated[float, Field(gt=0.0)]
# how a table is interpolated (see varbeam.model.profiles.Tabulated)
Interpolation = Literal["spline", "pchip", "smooth-step", "smoothing"]
NonNegative = Annotated[float, Field(ge=0.0)]


class Section(BaseModel):
    """Common settings: unknown keys, NaN and infinity are refused."""

    # strict: a boolean or a string is not a number, a float is not an element count
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)

    def _only(self, kind: str, allowed: set[str], prefix: str) -> None:
        """Refuse keys that the chosen ``kind`` does not use (they would be ignored).

        A key set to its default value is accepted: written-out defaults (as in
        the provenance TOML) change nothing.
        """
        for name in sorted(self.model_fields_set - allowed - {"kind"}):
            if getattr(self, name) != type(self).model_fields[name].default:
                used = [n for n in type(self).model_fields if n in allowed]
                raise ValueError(
                    f"{prefix}.{name} is not used with kind = '{kind}' "
                    f"(it uses {', '.join(used) or 'no other key'})"
                )

    def profile_sections(self) -> Iterator[ProfileSection]:
        """Every profile of time given in this section and the sections inside it."""
        for name in type(self).model_fields:
            value = getattr(self, name)
            if isinstance(value, ProfileSection):
                yield value
            elif isinstance(value, Section):
                yield from value.profile_sections()


class PartSection(Section):
    """The section of a part that the schema lists as a sub-table (``[loads.drag]``).

    It makes its model item (:meth:`to_item`) and refuses what is inconsistent with
    the rest of the file (:meth:`check`), so that the scenario handles it without
    knowing its kind. Its profiles of time are :class:`ProfileSection` fields, whose
    tables the scenario checks against ``solver.t_end`` itself.
    """

    def to_item(self, scenario: Scenario):
        """The model item of this section (``scenario``: the whole file, for defaults)."""
        raise NotImplementedError

    def check(self, scenario: Scenario, prefix: str) -> None:
        """Refuse what is inconsistent with the rest of the file (ValueError, one line)."""


class BeamSection(Section):
    """[beam]: material and cross-section (SI units)."""

    length: Positive | None = Field(None, description="initial length L0, m, > 0")
    density: Positive = Field(description="mass density, kg/m^3, > 0")
    youngs_modulus: Positive = Field(description="Young's modulus, Pa, > 0")
    radius: Positive | None = Field(None, description="radius of a solid circular section, m")
    area: Positive | None = Field(None, description="cross-section area, m^2")
    second_moment: Positive | None = Field(None, description="second moment of area, m^4")
    rayleigh_mass: NonNegative = Field(0.0, description="mass-proportional damping, 1/s, >= 0")
    rayleigh_stiffness: NonNegative = Field(
        0.0, description="stiffness-proportional damping, s, >= 0"
    )
    strain: Literal["linear", "quadratic"] = Field(
        "quadratic", description="axial strain u_X (the paper's) or u_X + w_X^2 / 2"
    )

    @model_validator(mode="after")
    def _section(self) -> BeamSection:
        if self.radius is not None:
            if self.area is not None or self.second_moment is not None:
                raise ValueError("give either beam.radius or beam.area and beam.second_moment")
        elif self.area is None or self.second_moment is None:
            raise ValueError("beam needs radius, or both area and second_moment")
        return self

    def to_beam(self) -> Beam:
        damping = RayleighDamping(self.rayleigh_mass, self.rayleigh_stiffness)
        if self.radius is not None:
            return Beam.circular(
                self.radius, self.density, self.youngs_modulus, damping, self.strain
            )
        return Beam(
            self.density, self.youngs_modulus, self.area, self.second_moment, damping, self.strain
        )


@dataclass(frozen=True)
class Quantity:
    """What a profile of time prescribes: its name in the key descriptions, its unit.

    ``positive``: its values must be > 0 (a length).
    """

    name: str
    unit: str
    positive: bool = False

    @property
    def rate_unit(self) -> str:
        """The unit of its rate: per second."""
        return f"{self.unit[:-2]}/s^2" if self.unit.endswith("/s") else f"{self.unit}/s"


#: The kinds of profile of time: the keys each reads and those it requires, by their
#: generic names (a section may rename them, as the length profile's ``lengths``).
PROFILE_KINDS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "constant": (("value",), ("value",)),
    "constant_rate": (("initial", "rate"), ("rate",)),
    "smooth_ramp": (("initial", "target", "duration", "start"), ("target", "duration")),
    "spin_up": (("initial", "final_rate", "duration"), ("final_rate", "duration")),
    "table": (("times", "values", "interpolation", "smoothing"), ("times", "values")),
}


@dataclass(frozen=True)
class ProfileSpec:
    """What differs between the profiles of time of a scenario (see :func:`profile_section`)."""

    path: str
    quantity: Quantity
    kinds: tuple[str, ...]
    rename: Mapping[str, str] = field(default_factory=dict)
    without: tuple[str, ...] = ()
    extra: tuple[str, ...] = ()

    def key(self, name: str) -> str:
        """The TOML key of the generic key ``name``."""
        return self.rename.get(name, name)


def _profile_fields(spec: ProfileSpec) -> dict[str, tuple[Any, Any]]:
    """The keys of a profile section, in the order the TOML lists them."""
    q = spec.quantity
    number = Positive if q.positive else float
    above = ", > 0" if q.positive else ""
    spin = "spin-up or ramp" if "spin_up" in spec.kinds else "ramp"
    keys = {
        "value": (number | None, None, f"constant {q.name}, {q.unit}{above}"),
        "initial": (float, 0.0, f"{q.name} at t = 0, {q.unit}"),
        "rate": (float | None, None, f"d({q.name})/dt, {q.rate_unit}"),
        "final_rate": (float | None, None, f"d({q.name})/dt after the spin-up, {q.rate_unit}"),
        "target": (number | None, None, f"{q.name} after the ramp, {q.unit}{above}"),
        "duration": (Positive | None, None, f"{spin} duration, s, > 0"),
        "start": (NonNegative, 0.0, "ramp start time, s, >= 0"),
        "times": (list[float] | None, None, "table times, s, strictly increasing, from 0"),
        "values": (list[number] | None, None, f"table {spec.key('values')}, {q.unit}{above}"),
        "interpolation": (
            Interpolation,
            "spline",
            "'spline' (C2 cubic), 'pchip' (monotone, C1), 'smooth-step' (C2) or 'smoothing' "
            "(a C2 smoothing spline for noisy logs, >= 5 points)",
        ),
        "smoothing": (
            NonNegative | None,
            None,
            "lam of interpolation = 'smoothing', s^3, >= 0 (default: chosen by GCV)",
        ),
    }
    fields: dict[str, tuple[Any, Any]] = {"kind": (Literal[spec.kinds], spec.kinds[0])}
    for name, (annotation, default, text) in keys.items():
        used = any(name in PROFILE_KINDS[k][0] for k in spec.kinds)
        if used and name not in spec.without:
            fields[spec.key(name)] = (annotation, Field(default, description=text))
    return fields


class ProfileSection(Section):
    """A prescribed scalar function of time f(t): every profile of a scenario.

    One class serves the length profile, the hub angle, the trolley's path, the tip
    load's components and the fluid velocity: one kind ladder (:data:`PROFILE_KINDS`,
    :meth:`to_profile`), one table check. Each use is a subclass made by
    :func:`profile_section`, whose :class:`ProfileSpec` says what differs: the key
    path and the quantity (name and unit) in messages and descriptions, the kinds
    allowed (the first is the default), keys renamed (``target_length``, ``lengths``,
    ``angles``), keys left out (the length profile has no ``initial``: it is L0) and
    keys of its own (``min_length``), used with every kind.
    """

    spec: ClassVar[ProfileSpec]
    kind: str

    def _key(self, name: str):
        """The value of the generic key ``name`` (None when the section has no such key)."""
        return getattr(self, self.spec.key(name), None)

    @model_validator(mode="after")
    def _kind(self) -> ProfileSection:
        spec, kind = self.spec, self.kind
        used, required = PROFILE_KINDS[kind]
        keys = {spec.key(n) for n in used if n not in spec.without}
        self._only(kind, keys | set(spec.extra), spec.path)
        if any(self._key(n) is None for n in required):
            names = [spec.key(n) for n in required]
            fields = type(self).model_fields
            if len(names) == 1:
                raise ValueError(
                    f"{spec.path}.{names[0]} is required with kind = '{kind}' "
                    f"({fields[names[0]].description})"
                )
            ranges = "; ".join(f"{n}: {fields[n].description}" for n in names)
            raise ValueError(
                f"{spec.path} needs {' and '.join(names)} with kind = '{kind}' ({ranges})"
            )
        if kind == "table":
            self._check_table()
        return self

    def _check_table(self) -> None:
        p, name = self.spec.path, self.spec.key("values")
        times, values = self.times, self._key("values")
        if len(times) < 2 or len(times) != len(values):
            raise ValueError(f"{p}.times and {p}.{name} must have the same length >= 2")
        increasing = all(b > a for a, b in itertools.pairwise(times))
        if any(not math.isfinite(t) for t in times) or not increasing:
            raise ValueError(f"{p}.times must be finite and strictly increasing")
        if times[0] != 0.0:
            raise ValueError(f"{p}.times must start at 0 s, got {times[0]}")
        if self.smoothing is not None and self.interpolation != "smoothing":
            raise ValueError(f"{p}.smoothing is only used with {p}.interpolation = 'smoothing'")
        if self.interpolation == "smoothing" and len(times) < SMOOTHING_POINTS:
            raise ValueError(
                f"{p}.interpolation = 'smoothing' needs at least {SMOOTHING_POINTS} points, "
                f"got {len(times)}"
            )

    def to_profile(self, initial: float | None = None) -> Profile:
        """The model's profile (``initial``: f(0) of a section without that key, as L0)."""
        get, kind = self._key, self.kind
        if kind == "constant":
            return ConstantRate(float(get("value")), 0.0)
        if kind == "table":
            return Tabulated(
                tuple(self.times), tuple(get("values")), get("interpolation"), get("smoothing")
            )
        f0 = float(initial if "initial" in self.spec.without else get("initial"))
        if kind == "constant_rate":
            return ConstantRate(f0, float(get("rate")))
        if kind == "smooth_ramp":
            return SmoothRamp(f0, float(get("target")), float(get("duration")), get("start"))
        return SpinUp(f0, float(get("final_rate")), float(get("duration")))

    def table(self) -> tuple[list[float], list[float]] | None:
        """(times in s, values in the quantity's unit) of a table, None for the other kinds."""
        return (self.times, self._key("values")) if self.kind == "table" else None

    def t_last(self) -> float | None:
        """End of a table (s), None for the other kinds."""
        return self.times[-1] if self.kind == "table" else None


def profile_section(
    name: str,
    path: str,
    quantity: Quantity,
    kinds: tuple[str, ...],
    *,
    rename: Mapping[str, str] | None = None,
    without: tuple[str, ...] = (),
    extra: Mapping[str, tuple[Any, Any]] | None = None,
    doc: str = "",
) -> type[ProfileSection]:
    """The :class:`ProfileSection` of the profile at ``path`` (a subclass named ``name``).

    ``quantity``: its name and unit; ``kinds``: those allowed, the default first;
    ``rename``: TOML keys for generic ones; ``without``: generic keys it does not
    have; ``extra``: keys of its own (``name: (annotation, Field(...))``), used with
    every kind. Assign the result to the module-level name ``name``.
    """
    extra = dict(extra or {})
    spec = ProfileSpec(path, quantity, kinds, dict(rename or {}), without, tuple(extra))
    cls = create_model(
        name,
        __base__=ProfileSection,
        __module__=__name__,
        __doc__=doc or f"[{path}]: {quantity.name} ({quantity.unit}), a profile of time.",
        **_profile_fields(spec),
        **extra,
    )
    cls.spec = spec
    return cls


MOTION_KINDS = ("constant", "constant_rate", "smooth_ramp", "table")

LengthProfileSection = profile_section(
    "LengthProfileSection",
    "length_profile",
    Quantity("length", "m", positive=True),
    ("constant_rate", "smooth_ramp", "table"),
    rename={"target": "target_length", "values": "lengths"},
    without=("initial",),  # L(0) is beam.length (or the table's first length)
    extra={
        "min_length": (
            Positive,
            Field(1e-3, description="smallest admissible length, m, > 0"),
        ),
        "on_min_length": (
            Literal["error", "stop"],
            Field(
                "error",
                description="refuse the run, or stop it cleanly when L reaches min_length",
            ),
        ),
    },
    doc="[length_profile]: the beam length L(t) (m).",
)
AngleProfileSection = profile_section(
    "AngleProfileSection",
    "support.angle",
    Quantity("angle", "rad"),
    ("spin_up", "constant_rate", "smooth_ramp", "table"),
    rename={"values": "angles"},
    doc="[support.angle]: the prescribed hub angle theta(t) (rad).",
)
TrolleyXSection = profile_section(
    "TrolleyXSection", "support.x", Quantity("trolley x", "m"), MOTION_KINDS
)
TrolleyYSection = profile_section(
    "TrolleyYSection", "support.y", Quantity("trolley y", "m"), MOTION_KINDS
)
ForceXSection = profile_section(
    "ForceXSection", "tip_load.force_x", Quantity("force x", "N"), MOTION_KINDS
)
ForceYSection = profile_section(
    "ForceYSection", "tip_load.force_y", Quantity("force y", "N"), MOTION_KINDS
)
TorqueSection = profile_section(
    "TorqueSection", "tip_load.torque", Quantity("torque", "N m"), MOTION_KINDS
)
FluidVelocityXSection = profile_section(
    "FluidVelocityXSection",
    "loads.drag.velocity.x",
    Quantity("fluid velocity x", "m/s"),
    MOTION_KINDS,
)
FluidVelocityYSection = profile_section(
    "FluidVelocityYSection",
    "loads.drag.velocity.y",
    Quantity("fluid velocity y", "m/s"),
    MOTION_KINDS,
)


class SupportSection(Section):
    """[support]: pin (theta free), hub (theta by [support.angle]) or trolley (the pin,
    or with [support.angle] a hub, moving along [support.x] and [support.y])."""

    kind: Literal["pin", "hub", "trolley"] = "pin"
    angle: AngleProfileSection | None = None
    x: TrolleyXSection | None = None
    y: TrolleyYSection | None = None

    @model_validator(mode="after")
    def _kind(self) -> SupportSection:
        if self.kind == "hub" and self.angle is None:
            raise ValueError("support.kind = 'hub' needs a [support.angle] table")
        if self.kind == "pin" and self.angle is not None:
            raise ValueError("support.angle is not used with support.kind = 'pin'")
        if self.kind == "trolley":
            if self.x is None or self.y is None:
                raise ValueError("support.kind = 'trolley' needs [support.x] and [support.y]")
        elif self.x is not None or self.y is not None:
            raise ValueError("support.x and support.y are only used with kind = 'trolley'")
        return self

    def prescribes_theta(self) -> bool:
        return self.angle is not None

    def to_support(self):
        if self.kind == "hub":
            return HubSupport(self.angle.to_profile())
        if self.kind == "trolley":
            angle = self.angle.to_profile() if self.angle is not None else None
            return TrolleySupport(self.x.to_profile(), self.y.to_profile(), angle)
        return PinSupport()


class InitialSection(Section):
    """[initial]: body angle and rate at t = 0, and how the beam starts."""

    theta: float = Field(0.0, description="theta(0), rad")
    theta_rate: float = Field(0.0, description="dtheta/dt at t = 0, rad/s")
    state: Literal["undeformed", "static"] = Field(
        "undeformed",
        description="'undeformed' (straight, the paper's) or 'static' (in equilibrium of its "
        "loads and of the initial motion, no elastic velocity nor acceleration)",
    )


class MeshSection(Section):
    """[mesh]: number of equal elements."""

    elements: int = Field(5, ge=1, le=MAX_ELEMENTS, description=f"element count, 1..{MAX_ELEMENTS}")


class FluidVelocitySection(Section):
    """[loads.drag.velocity]: the fluid's velocity components (m/s), profiles of time."""

    x: FluidVelocityXSection | None = None
    y: FluidVelocityYSection | None = None


class DragSection(PartSection):
    """[loads.drag]: Morison drag of a fluid on the beam, per unit length."""

    fluid_density: Positive = Field(description="fluid density, kg/m^3, > 0")
    normal_coefficient: NonNegative = Field(description="normal drag coefficient C_dn, >= 0")
    tangential_coefficient: NonNegative = Field(
        0.0, description="tangential drag coefficient C_dt, >= 0"
    )
    diameter: Positive | None = Field(
        None, description="reference diameter, m, > 0 (default: 2 beam.radius)"
    )
    velocity: Annotated[list[float], Field(min_length=2, max_length=2)] | FluidVelocitySection = (
        Field(
            default_factory=lambda: [0.0, 0.0],
            description="fluid velocity [U_x, U_y], m/s, or a [loads.drag.velocity] table",
        )
    )

    def check(self, scenario: Scenario, prefix: str) -> None:
        if self.diameter is None and scenario.beam.radius is None:
            raise ValueError(
                f"{prefix}.diameter is required (m, > 0) when the beam is given by area and "
                "second_moment"
            )

    def to_item(self, scenario: Scenario) -> Drag:
        if isinstance(self.velocity, FluidVelocitySection):
            zero = ConstantRate(0.0, 0.0)
            given = (self.velocity.x, self.velocity.y)
            velocity = tuple(zero if p is None else p.to_profile() for p in given)
        else:
            velocity = tuple(ConstantRate(float(u), 0.0) for u in self.velocity)
        diameter = self.diameter if self.diameter is not None else 2.0 * scenario.beam.radius
        return Drag(
            self.fluid_density,
            self.normal_coefficient,
            float(diameter),
            self.tangential_coefficient,
            velocity,
        )


class LoadsSection(Section):
    """[loads]: gravity and an optional tip point mass."""

    gravity: list[float] = Field(
        default_factory=lambda: [0.0, -9.81],
        min_length=2,
        max_length=2,
        description="gravity vector [g_x, g_y], m/s^2",
    )
    tip_mass: NonNegative = Field(0.0, description="point mass at the tip, kg, >= 0")
    drag: DragSection | None = Field(None, description="distributed fluid drag, [loads.drag]")

    def parts(self) -> dict[str, PartSection]:
        """The part sections given under [loads] (distributed loads), by key."""
        given = {name: getattr(self, name) for name in type(self).model_fields}
        return {name: x for name, x in given.items() if isinstance(x, PartSection)}


class TipBodySection(Section):
    """[tip_body]: a rigid body on a pin at the tip."""

    mass: Positive = Field(description="mass, kg, > 0")
    inertia: Positive = Field(description="inertia about the centre of mass, kg m^2, > 0")
    offset: NonNegative = Field(description="tip pin to centre of mass, m, >= 0")
    angle: float = Field(-math.pi / 2, description="initial angle of pin-to-centre line, rad")
    angular_velocity: float = Field(0.0, description="initial angular velocity, rad/s")


class TipLoadSection(Section):
    """[tip_load]: a force (N) and a torque (N m) at the tip, functions of time."""

    frame: Literal["inertial", "body"] = Field(
        "inertial", description="frame of the force components"
    )
    force_x: ForceXSection | None = None
    force_y: ForceYSection | None = None
    torque: TorqueSection | None = None

    @model_validator(mode="after")
    def _profiles(self) -> TipLoadSection:
        if self.force_x is None and self.force_y is None and self.torque is None:
            raise ValueError("tip_load needs at least one of force_x, force_y, torque")
        return self

    def to_load(self) -> TipLoad:
        def make(p: ProfileSection | None):
            return None if p is None else p.to_profile()

        return TipLoad(make(self.force_x), make(self.force_y), make(self.torque), self.frame)


class ReductionSection(Section):
    """[reduction]: none, Craig-Bampton with a number of modes per family, or rigid.

    ``rigid`` keeps no elastic coordinate: the beam is a rigid rod of length L(t)
    with the beam's mass (the limit EI, EA -> infinity), its payload and support as
    given. It is the rigid variable-length pendulum that the elastic runs are
    compared with.
    """

    method: Literal["none", "craig-bampton", "rigid"] = "none"
    bending_modes: int = Field(1, ge=0, description="fixed-interface bending modes, >= 0")
    axial_modes: int = Field(0, ge=0, description="fixed-interface axial modes, >= 0")
    cutoff_frequency: Positive | None = Field(
        None, description="keep the modes below this frequency at the initial length, rad/s"
    )

    @model_validator(mode="after")
    def _choice(self) -> ReductionSection:
        if self.cutoff_frequency is not None:
            if self.method == "none":
                raise ValueError(
                    "reduction.cutoff_frequency is only used with method = 'craig-bampton'"
                )
            # mode counts at their defaults are accepted (the provenance TOML writes them)
            if self.bending_modes != 1 or self.axial_modes != 0:
                raise ValueError(
                    "give either reduction.bending_modes / axial_modes or "
                    "reduction.cutoff_frequency, not both"
                )
        return self


class SolverSection(Section):
    """[solver]: time integration."""

    t_end: Positive = Field(5.0, description="end time, s, > 0")
    step: Positive = Field(1e-3, description="step (fixed) or first step (adaptive), s, > 0")
    method: Literal["generalized-alpha", "radau"] = "generalized-alpha"
    rho_inf: float = Field(0.9, ge=0.0, le=1.0, description="spectral radius, 0..1")
    adaptive: bool = False
    rtol: float = Field(
        1e-4,
        ge=0.0,
        description="relative tolerance: adaptive generalized-alpha, on the tip position "
        "and theta x L relative to L (>= 0); radau, per coordinate (> 0)",
    )
    atol: Positive = Field(
        1e-6,
        description="absolute tolerance: adaptive generalized-alpha, m, on the error the "
        "run accumulates; radau, m or rad per coordinate",
    )
    max_step: Positive = Field(0.05, description="largest step, s")
    newton_tol: Positive = Field(1e-10, description="Newton increment tolerance")
    max_wall: Positive = Field(
        7200.0,
        description="refuse a generalized-alpha run whose time loop is estimated to take "
        "longer, wall s, > 0 (estimated from its first steps; --max-wall overrides)",
    )
    tolerance: Positive | None = Field(
        None,
        description="error tolerance on the tip position, m: varbeam chooses solver.step "
        "and mesh.elements (or the modes) to meet it (leave those out)",
    )
    backend: Literal["compiled", "reference"] = Field(
        "compiled",
        description="kept for 0.1 files: there is one kernel source (NUMBA_DISABLE_JIT=1 "
        "interprets it)",
    )

    @model_validator(mode="after")
    def _used(self) -> SolverSection:
        # keys at their default value are accepted (the provenance TOML writes them)
        if self.method == "radau":
            unused = ("step", "rho_inf", "adaptive", "newton_tol", "max_wall")
            why = "with method = 'radau'"
        elif not self.adaptive:
            unused, why = ("rtol", "atol", "max_step"), "with fixed steps (adaptive = false)"
        else:
            unused, why = (), ""
        for name in unused:
            if getattr(self, name) != type(self).model_fields[name].default:
                raise ValueError(f"solver.{name} is not used {why}")
        if self.method == "radau" and self.rtol == 0.0:
            raise ValueError("solver.rtol must be > 0 with method = 'radau'")
        if self.tolerance is not None:
            if self.method != "generalized-alpha" or self.adaptive:
                raise ValueError(
                    "solver.tolerance chooses fixed generalized-alpha steps: it is not used "
                    "with method = 'radau' or adaptive = true"
                )
            if self.step != type(self).model_fields["step"].default:
                raise ValueError("solver.tolerance chooses solver.step: leave solver.step out")
        return self


class OutputSection(Section):
    """[output]: sampling of the results."""

    interval: Positive = Field(0.01, description="output interval, s, > 0")
    snapshots: list[float] = Field(default_factory=list, description="shape times, s")
    stations: int = Field(51, ge=2, le=10001, description="stations along the beam, 2..10001")
    loads: Literal["samples", "averaged"] = Field(
        "samples",
        description="pin force, root loads and tip deflection: exact samples, or their means "
        "over each output interval (no aliasing of the elastic vibration)",
    )


class Scenario(Section):
    """A complete scenario file."""

    name: str = ""
    description: str = ""
    beam: BeamSection
    length_profile: LengthProfileSection = Field(
        default_factory=lambda: LengthProfileSection(kind="constant_rate", rate=0.0)
    )
    support: SupportSection = Field(default_factory=SupportSection)
    initial: InitialSection = Field(default_factory=InitialSection)
    mesh: MeshSection = Field(default_factory=MeshSection)
    loads: LoadsSection = Field(default_factory=LoadsSection)
    tip_body: TipBodySection | None = None
    tip_load: TipLoadSection | None = None
    reduction: ReductionSection = Field(default_factory=ReductionSection)
    solver: SolverSection = Field(default_factory=SolverSection)
    output: OutputSection = Field(default_factory=OutputSection)

    @model_validator(mode="after")
    def _consistent(self) -> Scenario:
        lp, s, o = self.length_profile, self.solver, self.output
        if lp.kind == "table":
            if (
                self.beam.length is not None
                and abs(self.beam.length - lp.lengths[0]) > 1e-12 * (lp.lengths[0])
            ):
                raise ValueError(
                    f"beam.length ({self.beam.length} m) differs from the table's first length "
                    f"({lp.lengths[0]} m)"
                )
        elif self.beam.length is None:
            raise ValueError("beam.length is required (initial length L0, m, > 0)")
        for section in self.profile_sections():
            t_last = section.t_last()
            if t_last is not None and t_last < s.t_end:
                raise ValueError(
                    f"{section.spec.path}.times ends at {t_last} s, "
                    f"before solver.t_end = {s.t_end} s"
                )
        for name, section in self.loads.parts().items():
            section.check(self, f"loads.{name}")
        if s.step >= s.t_end:
            raise ValueError(f"solver.step must be < solver.t_end = {s.t_end} s, got {s.step}")
        if o.interval > s.t_end:
            raise ValueError(f"output.interval must be <= solver.t_end = {s.t_end} s")
        for t in o.snapshots:
            if not (0.0 <= t <= s.t_end):
                raise ValueError(f"output.snapshots: {t} s is outside [0, {s.t_end}] s")
        if len(set(o.snapshots)) != len(o.snapshots):
            raise ValueError("output.snapshots: a time appears more than once")
        if self.support.prescribes_theta() and (self.initial.theta or self.initial.theta_rate):
            raise ValueError(
                "initial.theta and initial.theta_rate are not used with a [support.angle] "
                "(the hub prescribes theta: set support.angle.initial)"
            )
        if (
            self.solver.tolerance is not None
            and self.mesh.elements != MeshSection.model_fields["elements"].default
        ):
            raise ValueError("solver.tolerance chooses mesh.elements: leave mesh.elements out")
        if self.tip_body is not None and self.loads.tip_mass > 0.0:
            raise ValueError("use either loads.tip_mass or [tip_body], not both")
        length0 = self.initial_length
        if lp.min_length >= length0:
            raise ValueError(
                f"length_profile.min_length ({lp.min_length} m) must be below the initial length "
                f"({length0} m)"
            )
        return self

    @property
    def initial_length(self) -> float:
        """L(0) (m): a smoothed table's value at t = 0, not its first point."""
        lp = self.length_profile
        if lp.kind != "table":
            return float(self.beam.length)
        if lp.interpolation == "smoothing":
            return float(lp.to_profile().value(0.0))
        return float(lp.lengths[0])

    def to_model(self) -> BeamModel:
        """The physical model this scenario describes."""
        support = self.support.to_support()
        tip = None
        if self.tip_body is not None:
            tb = self.tip_body
            tip = TipBody(tb.mass, tb.inertia, tb.offset, tb.angle, tb.angular_velocity)
        elif self.loads.tip_mass > 0.0:
            tip = TipMass(self.loads.tip_mass)
        return BeamModel(
            beam=self.beam.to_beam(),
            length=self.length_profile.to_profile(self.initial_length),
            support=support,
            elements=self.mesh.elements,
            gravity=tuple(self.loads.gravity),
            tip=tip,
            initial=InitialState(self.initial.theta, self.initial.theta_rate, self.initial.state),
            min_length=self.length_profile.min_length,
            tip_load=self.tip_load.to_load() if self.tip_load is not None else None,
            loads=tuple(section.to_item(self) for section in self.loads.parts().values()),
        )

    def to_toml(self) -> str:
        """The scenario as TOML text (defaults written out), for provenance."""
        import tomli_w

        data = self.model_dump(mode="json", exclude_none=True)
        return tomli_w.dumps(data)


#: What a unit in a key's description looks like: "m", "kg/m^3", "N m", "rad/s^2".
_UNIT = re.compile(r"[A-Za-z][A-Za-z0-9^/ ]{0,11}")


def key_quantity(path: str) -> tuple[str, str]:
    """(name, unit) of a scenario key path, from the schema's own description of it.

    Every numeric key is described as ``name, unit[, range]`` ("Young's modulus, Pa,
    > 0"); the unit is "" for a dimensionless key ("element count, 1..200") and the name
    is the key path itself for a key the schema does not describe. Figures label their
    axes with it (:func:`varbeam.studies.sweep.plots.axis_label`).
    """
    from varbeam.scenario.errors import describe_field

    text = describe_field(Scenario, tuple(path.split(".")))
    parts = [p.strip() for p in text.split(", ")] if text else []
    if not parts or not parts[0]:
        return path, ""
    unit = parts[1] if len(parts) > 1 and _UNIT.fullmatch(parts[1]) else ""
    return parts[0], unit
