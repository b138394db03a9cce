"""Warnings about a valid scenario that probably does not say what its author meant.

The schema refuses what cannot be run; the checks here flag what can be run but
looks like a slip: an angle in degrees, a radius in millimetres, a modulus in MPa.
Each warning is one line naming the key and the value. A table interpolated by
a spline that leaves the range of its own points is flagged too, a table of the
length or the trolley's path implying more than 2 g, and an undeformed start under a
payload heavier than the beam. :func:`scenario_warnings`
is the one list the command line prints (``varbeam run``, ``validate``,
``compare``); ``--strict`` turns :func:`unit_warnings` into errors.
"""

from __future__ import annotations

import math

import numpy as np

from varbeam.scenario.schema import Scenario

__all__ = [
    "ACCELERATION_LIMIT",
    "STANDARD_GRAVITY",
    "acceleration_warnings",
    "scenario_warnings",
    "start_warnings",
    "table_warnings",
    "unit_warnings",
]

#: |angle| above this (rad) looks like degrees.
ANGLE_LIMIT = 2.0 * math.pi
#: radius / L0 above this looks like millimetres (a beam, not a disc).
RADIUS_TO_LENGTH = 0.2
#: a length above LONG_LENGTH (m) with a radius above THICK_RADIUS (m) looks like millimetres.
LONG_LENGTH = 100.0
THICK_RADIUS = 1.0
#: Young's moduli outside this range (Pa) look like another unit (soft rubber is ~1e6 Pa,
#: diamond ~1.2e12 Pa).
MODULUS_RANGE = (1e5, 1e13)


def _angle(key: str, value: float, out: list[str], where: str = "") -> None:
    if abs(value) > ANGLE_LIMIT:
        out.append(
            f"{key} = {value:g} rad{where} is beyond ±2π (one turn): did you give degrees? "
            f"({value:g} degrees would be {math.radians(value):.6g} rad)"
        )


def unit_warnings(scenario: Scenario) -> list[str]:
    """Likely unit mistakes in a validated scenario: one line per key, naming the value."""
    out: list[str] = []
    _angle("initial.theta", scenario.initial.theta, out)
    if scenario.tip_body is not None:
        _angle("tip_body.angle", scenario.tip_body.angle, out)
    hub = scenario.support.angle
    if hub is not None:
        if hub.kind == "table":
            # the first table value beyond one turn (a spinning hub passes it legitimately,
            # so one line is enough)
            for t, value in zip(hub.times, hub.angles, strict=True):
                if abs(value) > ANGLE_LIMIT:
                    _angle("support.angle.angles", value, out, f" (at t = {t:g} s)")
                    break
        else:
            _angle("support.angle.initial", hub.initial, out)
            if hub.kind == "smooth_ramp":
                _angle("support.angle.target", hub.target, out)

    beam = scenario.beam
    length = scenario.initial_length
    length_key = "length_profile.lengths[0]" if beam.length is None else "beam.length"
    if beam.radius is not None:
        radius, radius_key, radius_text = beam.radius, "beam.radius", f"{beam.radius:g} m"
    else:
        radius = math.sqrt(beam.area / math.pi)
        radius_key, radius_text = "beam.area", f"{beam.area:g} m^2 (radius {radius:.3g} m)"
    if length > LONG_LENGTH and radius > THICK_RADIUS:
        out.append(
            f"{length_key} = {length:g} m with {radius_key} = {radius_text}: "
            "did you give millimetres? (SI units: m)"
        )
    elif radius > RADIUS_TO_LENGTH * length:
        out.append(
            f"{radius_key} = {radius_text} is more than {RADIUS_TO_LENGTH:g} times "
            f"{length_key} = {length:g} m: did you give millimetres? (SI units: m)"
        )

    e = beam.youngs_modulus
    low, high = MODULUS_RANGE
    if e < low:
        out.append(
            f"beam.youngs_modulus = {e:g} Pa is below {low:g} Pa: did you give MPa or GPa? "
            "(SI units: Pa)"
        )
    elif e > high:
        out.append(
            f"beam.youngs_modulus = {e:g} Pa is above {high:g} Pa (diamond: 1.2e12 Pa): "
            "is it in another unit? (SI units: Pa)"
        )
    return out


#: A spline that passes the range of its points by more than this (relative) is flagged.
OVERSHOOT = 1e-9


def table_warnings(scenario: Scenario) -> list[str]:
    """Spline tables whose interpolant leaves the range of the points it passes through.

    Every table of the scenario is checked (its length, hub angle, trolley path, tip
    load, fluid velocity). A cubic spline through a hold (equal values) dips or bulges
    between the points and moves at the start: not what a winch log or a programme
    means.
    """
    out: list[str] = []
    for section in scenario.profile_sections():
        table = section.table()
        if table is None or section.interpolation != "spline":
            continue
        values = table[1]
        key, name = section.spec.path, section.spec.key("values")
        unit, rate_unit = section.spec.quantity.unit, section.spec.quantity.rate_unit
        profile = section.to_profile()
        (t_lo, f_lo), (t_hi, f_hi) = profile.extremes()
        v_lo, v_hi = min(values), max(values)
        tol = OVERSHOOT * max(v_hi - v_lo, abs(v_lo), abs(v_hi))
        if f_lo >= v_lo - tol and f_hi <= v_hi + tol:
            continue
        t, f = (t_lo, f_lo) if v_lo - f_lo >= f_hi - v_hi else (t_hi, f_hi)
        rate = profile.rate_at(profile.t_first)
        out.append(
            f"{key}: the spline through the table leaves the range of its {name} "
            f"[{v_lo:g}, {v_hi:g}] {unit}: {f:.4g} {unit} at t = {t:.4g} s (rate at t = 0: "
            f'{rate:.3g} {rate_unit}); for logged data use {key}.interpolation = "pchip" '
            '(or "smoothing" if it is noisy), for hold/move/hold programmes "smooth-step"'
        )
    return out


#: Standard gravity g (m/s^2).
STANDARD_GRAVITY = 9.80665
#: A table implying an acceleration above this (m/s^2), 2 g, is flagged: a winch or a
#: crane's trolley rarely does it, a log's noise or an interpolation's wiggle easily does.
ACCELERATION_LIMIT = 2.0 * STANDARD_GRAVITY


def _acceleration_hint(section) -> str:
    key = section.spec.path
    if section.interpolation == "smoothing":
        return f"raise {key}.smoothing if the log is noisy"
    if section.interpolation == "smooth-step":
        return "the programme itself moves that fast"
    return (
        f'for logged data use {key}.interpolation = "smoothing", for hold/move/hold '
        'programmes "smooth-step"'
    )


def acceleration_warnings(scenario: Scenario) -> list[str]:
    """Tables of the length or of the trolley's path implying more than 2 g.

    For each table of ``length_profile``, ``support.x`` and ``support.y``, the largest
    ``|f''|`` of its interpolant (exact:
    :meth:`~varbeam.model.profiles.Tabulated.acceleration_extreme`) and where it is
    (time, value); for a trolley, also the magnitude of its acceleration (x'', y'') at
    those times and at the tables' points, when neither component alone is above the
    limit.
    """
    out: list[str] = []
    g = STANDARD_GRAVITY
    support = scenario.support
    candidates: list[float] = []
    trolley_flagged = False
    for section in (scenario.length_profile, support.x, support.y):
        if section is None or section.kind != "table":
            continue
        key, quantity = section.spec.path, section.spec.quantity
        profile = section.to_profile(scenario.initial_length)
        t, acc = profile.acceleration_extreme()
        if section is not scenario.length_profile:
            candidates += [t, *profile.breakpoints.tolist()]
        if abs(acc) <= ACCELERATION_LIMIT:
            continue
        trolley_flagged = trolley_flagged or section is not scenario.length_profile
        out.append(
            f"{key}: the table implies an acceleration of {acc:.4g} m/s^2 ({abs(acc) / g:.3g} g) "
            f"at t = {t:.4g} s ({quantity.name} = {profile.value(t):.4g} {quantity.unit}), "
            f"above {ACCELERATION_LIMIT / g:g} g; {_acceleration_hint(section)}"
        )
    if candidates and not trolley_flagged and support.x is not None and support.y is not None:
        x, y = support.x.to_profile(), support.y.to_profile()
        times = np.unique(np.clip(candidates, 0.0, scenario.solver.t_end))
        magnitude = [math.hypot(x.acceleration_at(t), y.acceleration_at(t)) for t in times]
        k = int(np.argmax(magnitude))
        if magnitude[k] > ACCELERATION_LIMIT:
            t = float(times[k])
            out.append(
                f"support: the trolley's path implies an acceleration of {magnitude[k]:.4g} "
                f"m/s^2 ({magnitude[k] / g:.3g} g) at t = {t:.4g} s (x = {x.value(t):.4g} m, "
                f"y = {y.value(t):.4g} m), above {ACCELERATION_LIMIT / g:g} g"
            )
    return out


def start_warnings(scenario: Scenario) -> list[str]:
    """An undeformed start under a heavy payload: the loads will ring.

    "Heavy": a tip mass or tip body heavier than the beam (rho A L0). Started straight and
    unstretched, the beam takes its payload's weight (or a hub's or trolley's inertia
    load) as a step: the payload bounces on the beam's axial stiffness, and the pin force
    and the root loads overshoot their static values by up to as much again (a step
    response). The payload's share of the static load is then more than half, so the
    ringing is of the order of the load itself, and slow (the payload on the wire's
    spring, sqrt(EA / (m L))). A rigid model has nothing to ring.
    """
    if scenario.initial.state != "undeformed" or scenario.reduction.method == "rigid":
        return []
    beam = scenario.beam
    payload = scenario.tip_body.mass if scenario.tip_body is not None else scenario.loads.tip_mass
    area = beam.area if beam.area is not None else math.pi * beam.radius**2
    beam_mass = beam.density * area * scenario.initial_length
    loaded = any(g != 0.0 for g in scenario.loads.gravity) or scenario.support.kind != "pin"
    if payload <= beam_mass or not loaded:
        return []
    return [
        f"initial.state = 'undeformed' with a {payload:.4g} kg payload, {payload / beam_mass:.3g} "
        f"times the beam's {beam_mass:.3g} kg: the beam starts unstretched by its load, so the "
        "pin force and the root loads will ring about their static values (overshooting by "
        "up to as much again); set initial.state = 'static' to start in equilibrium"
    ]


def scenario_warnings(scenario: Scenario) -> list[str]:
    """Every warning about a validated scenario (before any model is built)."""
    return (
        unit_warnings(scenario)
        + table_warnings(scenario)
        + acceleration_warnings(scenario)
        + start_warnings(scenario)
    )
