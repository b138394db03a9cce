"""Results that state their own accuracy: error estimates, and runs to a tolerance.

A run's discretisation error has three sources: the time step, the mesh and, for a
Craig-Bampton model, the modes kept. Each is estimated a posteriori from companion
runs of the same scenario that change that one setting (varbeam runs are cheap):

* time step h: companions at 2h and 4h (same mesh). With d1 = max_t abs(y_h - y_2h) and
  d2 = max_t abs(y_2h - y_4h) the observed order is p = log2(d2 / d1), and Richardson's
  estimate of the error of y_h is d1 / (2^p - 1). The order is clipped to [1, 2]:
  generalized-alpha is second order, but the elastic vibration of the high modes that
  it damps by design converges only once the step resolves them, and there the
  differences stagnate (on the seed pendulum theta changes by 7e-4 rad at every
  halving from 4e-3 s to 2.5e-4 s); clipping at p = 1 makes the estimate the whole
  difference d1 then, which the tests show to be honest;
* mesh n: a companion at 2n elements, estimate d 2^p / (2^p - 1) with the orders the
  mesh studies measure: p = 2 for the tip position, theta and the tip deflection,
  p = 1 for the root moment and the support force (recovered from derivatives and
  multipliers). A coarser companion (n / 2) would be cheaper, but on the paper's
  5-element mesh it is outside the asymptotic range (its estimates were up to 1.6x
  and, for the root moment, 4x too large);
* modes m (reduced models): a companion with one more bending mode, estimate
  max_t abs(y_m - y_(m+1)) (modal truncation converges fast, so the next mode's change
  bounds the rest).

Each source's estimate is a signed time series (the differences scaled as above);
the total is the largest magnitude of their sum over the run, so partial
cancellation between the sources is accounted for. Estimates are max-over-time
values per output: the tip position (m,
the distance between the tip points), theta (rad), the tip deflection w (m), the
root moment (N m) and the support force (N, the distance between the force vectors).

:func:`simulate_to_tolerance` turns a tolerance on the tip position (m) into
settings: it starts from the scenario's spectrum, runs a cheap pilot with its
companions, sizes the step and the mesh (or the modes) from the measured error
constants, runs, checks the estimate and refines once more if it fails.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .results.result import SimulationResult
from .scenario import Scenario, ScenarioError, modified

__all__ = [
    "ESTIMATED",
    "ErrorEstimate",
    "companion_settings",
    "estimate_errors",
    "simulate_to_tolerance",
    "simulate_with_error_estimate",
]

#: Estimated outputs: name -> (unit, description, mesh order).
ESTIMATED: dict[str, tuple[str, str, float]] = {
    "tip_position": ("m", "inertial tip position (distance between the tip points)", 2.0),
    "theta": ("rad", "body frame angle", 2.0),
    "tip_w": ("m", "transverse elastic tip deflection, body frame", 2.0),
    "root_moment": ("N m", "bending moment at the root", 1.0),
    "support_force": ("N", "force of the support on the beam (distance between the vectors)", 1.0),
}
SOURCES = ("time_step", "mesh", "modes", "total")
#: The time series a companion run computes (those of :data:`ESTIMATED`).
COMPANION_SERIES = ("tip_x", "tip_y", "theta", "tip_w", "root_moment", "pin_force_x", "pin_force_y")
#: Order range assumed for the time step (see the module docstring).
TIME_ORDER_RANGE = (1.0, 2.0)


def _series(result: SimulationResult, name: str) -> np.ndarray:
    ds = result.dataset
    if name == "tip_position":
        return np.stack([ds["tip_x"].values, ds["tip_y"].values], axis=-1)
    if name == "support_force":
        return np.stack([ds["pin_force_x"].values, ds["pin_force_y"].values], axis=-1)
    return ds[name].values


def _signed_difference(a: SimulationResult, b: SimulationResult, name: str) -> np.ndarray:
    """a - b over the common output times, shape (k,) or (k, 2) (2-vectors)."""
    ta, tb = a.dataset["time"].values, b.dataset["time"].values
    n = min(ta.size, tb.size)
    if n and not np.allclose(ta[:n], tb[:n], rtol=0.0, atol=1e-9 * max(1.0, abs(ta[n - 1]))):
        raise ValueError("companion runs must share the output grid")
    return _series(a, name)[:n] - _series(b, name)[:n]


def _magnitude(d: np.ndarray) -> float:
    """max over time of |d| (the vector length for 2-vectors); nan for no samples."""
    if d.shape[0] == 0:
        return math.nan
    return float(np.max(np.abs(d) if d.ndim == 1 else np.hypot(d[:, 0], d[:, 1])))


def _difference(a: SimulationResult, b: SimulationResult, name: str) -> float:
    """max over the common output times of |a - b| (a vector distance for 2-vectors)."""
    return _magnitude(_signed_difference(a, b, name))


@dataclass(frozen=True)
class ErrorEstimate:
    """Estimated discretisation error of one output (max over the run).

    Attributes
    ----------
    output : str
        One of :data:`ESTIMATED`.
    unit : str
    time_step, mesh, modes : float
        Estimated contributions (in ``unit``; modes is 0 for a full model, nan when
        a companion could not be run).
    time_order : float
        The observed time order used (1..2).
    total : float
        max over time of the magnitude of the sum of the sources' estimated error
        series: the sources' errors are estimated as signed time series, so where
        they cancel the total says so; it is at most the sum of the parts.
    """

    output: str
    unit: str
    time_step: float
    mesh: float
    modes: float
    time_order: float
    total: float


@dataclass
class Companions:
    """The settings of the companion runs of a scenario (see the module docstring)."""

    step: float
    elements: int
    mesh_elements: int
    modes: int | None  #: bending modes of a reduced model (None: full)
    runs: dict[str, Scenario] = field(default_factory=dict)


def _check_estimable(scenario: Scenario) -> None:
    s = scenario.solver
    if s.method != "generalized-alpha" or s.adaptive:
        raise ScenarioError(
            "error estimates need fixed generalized-alpha steps: solver.method = "
            "'generalized-alpha' and solver.adaptive = false"
        )


def companion_settings(scenario: Scenario) -> Companions:
    """The companion scenarios: ``step2``, ``step4``, ``mesh`` and (reduced) ``modes``."""
    _check_estimable(scenario)
    h = scenario.solver.step
    n = scenario.mesh.elements
    finer = 2 * n
    reduced = scenario.reduction.method == "craig-bampton"
    modes = scenario.reduction.bending_modes if reduced else None
    quiet = {"output.snapshots": []}
    comp = Companions(h, n, finer, modes)
    comp.runs["step2"] = modified(scenario, {"solver.step": 2 * h, **quiet})
    comp.runs["step4"] = modified(scenario, {"solver.step": 4 * h, **quiet})
    comp.runs["mesh"] = modified(scenario, {"mesh.elements": finer, **quiet})
    if reduced and modes is not None:
        try:
            comp.runs["modes"] = modified(scenario, {"reduction.bending_modes": modes + 1, **quiet})
        except ScenarioError:
            pass  # no further mode on this mesh: the modes estimate stays nan
    return comp


def estimate_errors(
    main: SimulationResult, comp: Companions, results: dict[str, SimulationResult]
) -> list[ErrorEstimate]:
    """Error estimates of ``main`` from its companions' results (see the module docstring)."""
    out = []
    lo, hi = TIME_ORDER_RANGE
    ratio = comp.elements / comp.mesh_elements
    for name, (unit, _, mesh_order) in ESTIMATED.items():
        parts = []  # signed error series per source, for the total
        e_time = e_mesh = math.nan
        p = lo
        if "step2" in results:
            # y_h - y = C h^p gives y_2h - y_h = (2^p - 1) C h^p: the error of y_h, signed
            # like the mesh's and the modes' (so that the total adds them correctly)
            d1 = _signed_difference(results["step2"], main, name)
            m1 = _magnitude(d1)
            if "step4" in results:
                m2 = _difference(results["step2"], results["step4"], name)
                if m1 > 0.0 and m2 > 0.0:
                    p = min(max(math.log2(m2 / m1), lo), hi)
            series = d1 / (2.0**p - 1.0)
            e_time = _magnitude(series)
            parts.append(series)
        if "mesh" in results:
            dm = _signed_difference(main, results["mesh"], name)
            # the companion is the finer run: e_n ~ (y_n - y_2n) r^p / (r^p - 1), r = 2
            r = 1.0 / ratio
            series = dm * r**mesh_order / (r**mesh_order - 1.0)
            e_mesh = _magnitude(series)
            parts.append(series)
        if comp.modes is None:
            e_modes = 0.0
        elif "modes" in results:
            series = _signed_difference(main, results["modes"], name)
            e_modes = _magnitude(series)
            parts.append(series)
        else:
            e_modes = math.nan
        k = min(x.shape[0] for x in parts) if parts else 0
        total = _magnitude(sum(x[:k] for x in parts)) if parts else math.nan
        if any(math.isnan(x) for x in (e_time, e_mesh, e_modes)):
            total = math.nan
        out.append(ErrorEstimate(name, unit, e_time, e_mesh, e_modes, p, total))
    return out


def _attach(main: SimulationResult, estimates: list[ErrorEstimate], comp: Companions, note: str):
    import xarray as xr

    ds = main.dataset
    for est in estimates:
        unit, description, _ = ESTIMATED[est.output]
        ds[f"error_{est.output}"] = xr.DataArray(
            np.array([est.time_step, est.mesh, est.modes, est.total]),
            dims=("error_source",),
            attrs={
                "units": unit,
                "long_name": f"estimated discretisation error of the {description}",
                "time_order": est.time_order,
            },
        )
    ds.coords["error_source"] = list(SOURCES)
    ds.attrs["error_estimate"] = note
    ds.attrs["error_estimate_companions"] = (
        f"step {2 * comp.step:g} and {4 * comp.step:g} s; {comp.mesh_elements} elements"
        + ("" if comp.modes is None else f"; {comp.modes + 1} bending modes")
    )


def summary_line(estimates: list[ErrorEstimate]) -> str:
    """One line: the total and its parts for the tip position, then the other totals."""
    by = {e.output: e for e in estimates}
    tip = by["tip_position"]
    parts = f"step {tip.time_step:.2g}, mesh {tip.mesh:.2g}"
    if tip.modes:
        parts += f", modes {tip.modes:.2g}"
    others = ", ".join(
        f"{e.output} {e.total:.2g} {e.unit}" for e in estimates if e.output != "tip_position"
    )
    return f"estimated error: tip position {tip.total:.2g} m ({parts}); {others}"


def _not_interrupted(result: SimulationResult) -> SimulationResult:
    """``result``, or KeyboardInterrupt again if Ctrl-C (or SIGTERM) stopped its run.

    A run keeps what it computed when interrupted; a sequence of runs (companions,
    the sizing of a tolerance) must stop there instead of going on with the next.
    """
    if str(result.dataset.attrs.get("stop_reason", "")).startswith("interrupted"):
        raise KeyboardInterrupt
    return result


def _reached(result: SimulationResult) -> float:
    t = result.dataset["time"].values
    return float(t[-1]) if t.size else -math.inf


def _run_companions(
    comp: Companions, simulate: Callable[..., SimulationResult], main: SimulationResult
) -> dict[str, SimulationResult]:
    """The companions' results; one the checks refuse (e.g. a step too coarse), or one
    that stops before ``main`` does, is left out (its source's estimate is then nan,
    rather than an estimate over part of the run)."""
    results = {}
    for key, sc in comp.runs.items():
        try:
            res = _not_interrupted(simulate(sc, series=COMPANION_SERIES))
        except ScenarioError:
            continue
        if _reached(res) >= _reached(main) - 1e-9 * max(1.0, abs(_reached(main))):
            results[key] = res
    return results


def simulate_with_error_estimate(
    scenario: Scenario, main: SimulationResult | None = None, **kwargs
) -> SimulationResult:
    """Run ``scenario`` (unless ``main`` is given) and its companions; attach the estimates.

    The result gains variables ``error_<output>`` over ``error_source`` = (time_step,
    mesh, modes, total) with their units, and the attribute ``error_estimate`` (the
    summary line). Companion runs keep no files and issue no warnings.
    """
    import warnings

    from .simulation import simulate

    comp = companion_settings(scenario)
    if main is None:
        main = simulate(scenario, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        results = _run_companions(comp, simulate, main)
    estimates = estimate_errors(main, comp, results)
    _attach(main, estimates, comp, summary_line(estimates))
    return main


# --------------------------------------------------------------------------
# a tolerance instead of a step
# --------------------------------------------------------------------------
#: The estimate the sizing aims at, as a share of the tolerance.
SAFETY = 0.7
#: Sized runs after the pilot at most (each sized from the last one's estimate).
MAX_SIZED_RUNS = 3
#: Largest refinement factor of one sizing step: the step, and the mesh (whose pilot
#: estimate, on a coarse step, is inflated by the modes that step does not resolve;
#: each sized run measures its own mesh error again).
MAX_REFINEMENT = 16.0
MAX_MESH_REFINEMENT = 4.0
#: A final run at least this many times finer in step than the pilot gets its time-step
#: estimate from the pilot (Richardson with that ratio); closer, it gets companions.
MIN_RICHARDSON_RATIO = 1.5
#: A further refinement halves the step at least: Richardson with a ratio r divides the
#: difference by r^p - 1, so a small ratio turns the noise of pre-asymptotic differences
#: (the high modes the step starts to resolve) into a large estimate.
REFINEMENT_RATIO = 2.0
#: Largest predicted work (steps x elements) a tolerance may ask for: about an hour of
#: computing on one core (a full-model step costs about 1 us per element).
MAX_ELEMENT_STEPS = 3e9
#: Smallest time order the sizing assumes: the observed order of the pilot is often
#: below the scheme's 2 (pre-asymptotic high modes), and sizing with it would refine
#: the step far more than needed; the sized run's estimate checks the choice.
SIZING_ORDER = 1.5
#: Smallest tolerance per metre of beam: Newton's increment tolerance (1e-10) and
#: round-off make differences below it noise.
ROUND_OFF_FLOOR = 1e-9


@dataclass
class ToleranceReport:
    """What :func:`simulate_to_tolerance` chose and found.

    Attributes
    ----------
    tolerance : float
        The tolerance on the tip position (m).
    rounds : list of dict
        Per run: step (s), elements, modes, the estimate (m) and its parts, how it
        was estimated (``"companions"`` or ``"pilot"``), completeness.
    met : bool
        The last run's estimate is within the tolerance.
    wall_s : float
        Wall time of everything, pilot and companions included (s).
    runs : int
        Simulations made (pilots, companions, sized runs).
    """

    tolerance: float
    rounds: list[dict] = field(default_factory=list)
    met: bool = False
    wall_s: float = 0.0
    runs: int = 0


def _initial_settings(scenario: Scenario) -> tuple[float, int]:
    """A pilot's step (s) and elements from the scenario's spectrum."""
    from .simulation import build_system, run_length_range, step_limits

    sc = scenario
    model = sc.to_model()
    shortest, longest = run_length_range(model, sc.solver.t_end)
    system = build_system(sc, model).system
    (w_p, _), (w_e, _) = step_limits(system, shortest, longest)
    # resolve the first elastic mode (20 steps a period) and the pendulum (80 a period):
    # close enough to the asymptotic range for the companions' orders to be measured
    candidates = [sc.solver.t_end / 100.0]
    if w_e > 0.0:
        candidates.append(2.0 * math.pi / w_e / 20.0)
    if w_p > 0.0:
        candidates.append(2.0 * math.pi / w_p / 80.0)
    return min(candidates), max(sc.mesh.elements, 4)


def _round_step(h: float, t_end: float) -> float:
    """A step that divides the run in a whole number of steps (s)."""
    return t_end / math.ceil(t_end / h)


#: What the tolerance is measured on: output -> scale to metres (theta: x L_max).
def _tolerance_outputs(longest: float) -> dict[str, float]:
    return {"tip_position": 1.0, "theta": longest}


def _pilot_estimates(
    pilot: SimulationResult,
    comp: Companions,
    results: dict[str, SimulationResult],
) -> dict[str, dict[str, np.ndarray | float]]:
    """Signed error series of the pilot per output and source, with the time order."""
    lo, hi = TIME_ORDER_RANGE
    out = {}
    for name, (_, _, mesh_order) in ESTIMATED.items():
        d1 = _signed_difference(results["step2"], pilot, name)  # (2^p - 1) e_h
        m1, p = _magnitude(d1), lo
        if "step4" in results:
            m2 = _difference(results["step2"], results["step4"], name)
            if m1 > 0.0 and m2 > 0.0:
                p = min(max(math.log2(m2 / m1), lo), hi)
        entry: dict[str, np.ndarray | float] = {"time": d1 / (2.0**p - 1.0), "order": p}
        dm = _signed_difference(pilot, results["mesh"], name)
        r = comp.mesh_elements / comp.elements
        entry["mesh"] = dm * r**mesh_order / (r**mesh_order - 1.0)
        entry["mesh_order"] = mesh_order
        if comp.modes is not None and "modes" in results:
            entry["modes"] = _signed_difference(pilot, results["modes"], name)
        out[name] = entry
    return out


#: A coarser mesh companion below this many elements is outside the asymptotic range
#: (theta converges at order 0.3 from 5 to 10 elements on the paper's beam): its
#: difference is then taken whole (order 1), not divided by 2^q - 1.
ASYMPTOTIC_ELEMENTS = 10


def _sized_estimates(
    final: SimulationResult,
    step_partner: SimulationResult,
    step_ratio: float,
    errors: dict,
    mesh_partner: SimulationResult | None = None,
    coarse_elements: int = ASYMPTOTIC_ELEMENTS,
    mesh_ratio: float = 2.0,
) -> tuple[list[ErrorEstimate], dict]:
    """Error estimates of a sized run from coarser runs of it (no finer companions).

    The time-step error is Richardson's from ``step_partner``, the same mesh at a step
    ``step_ratio`` times larger: (y_partner - y_final) / (r^p - 1), with the time order
    p of ``errors`` (:func:`_pilot_estimates`). The mesh error is Richardson's from
    ``mesh_partner`` (the same step on ``coarse_elements``, ``mesh_ratio`` times fewer;
    order q of :data:`ESTIMATED`, 1 below ``ASYMPTOTIC_ELEMENTS``), or, without one, the mesh
    series of ``errors`` (the run's mesh is that of those errors). Returns the
    estimates and the run's error series (in the form of :func:`_pilot_estimates`).
    """
    out, series_out = [], {}
    for name, (unit, _, mesh_order) in ESTIMATED.items():
        entry = errors[name]
        p = float(entry["order"])
        diff = _signed_difference(step_partner, final, name)
        lengths = [diff.shape[0]]
        if mesh_partner is not None:
            dm = _signed_difference(mesh_partner, final, name)
            lengths.append(dm.shape[0])
        else:
            lengths.append(np.asarray(entry["mesh"]).shape[0])
        if "modes" in entry:
            lengths.append(np.asarray(entry["modes"]).shape[0])
        k = min(lengths)  # every part over the same samples
        time1 = diff[:k] / (step_ratio**p - 1.0)
        if mesh_partner is not None:
            q = mesh_order if coarse_elements >= ASYMPTOTIC_ELEMENTS else 1.0
            mesh1 = dm[:k] / (mesh_ratio**q - 1.0)
        else:
            q = float(entry["mesh_order"])
            mesh1 = np.asarray(entry["mesh"])[:k]
        parts = [time1, mesh1]
        modes = 0.0
        refined = {"time": time1, "order": p, "mesh": mesh1, "mesh_order": float(q)}
        if "modes" in entry:
            series = np.asarray(entry["modes"])[:k]
            parts.append(series)
            modes = _magnitude(series)
            refined["modes"] = series
        total = _magnitude(sum(parts))
        out.append(ErrorEstimate(name, unit, _magnitude(time1), _magnitude(mesh1), modes, p, total))
        series_out[name] = refined
    return out, series_out


def _scaled(estimates: list[ErrorEstimate], scales: dict[str, float]) -> dict[str, float]:
    """The largest time, mesh, modes and total estimates in metres (see the scales)."""
    by = {e.output: e for e in estimates}

    def worst(attr: str) -> float:
        values = [getattr(by[name], attr) * s for name, s in scales.items()]
        return max(math.inf if math.isnan(v) else v for v in values)

    return {key: worst(key) for key in ("time_step", "mesh", "modes", "total")}


def simulate_to_tolerance(
    scenario: Scenario, progress: Callable[[str], None] | None = None
) -> tuple[SimulationResult, ToleranceReport]:
    """Choose the step and the mesh (or modes) so that the tip position error is below
    ``scenario.solver.tolerance`` (m); theta is held to tolerance / L_max (rad).

    1. Pilot: settings from the scenario's spectrum (:func:`_initial_settings`), run
       with its companions (2h, 4h, 2n; a reduced model also m + 1 modes), which
       measure the error series of each source and the time order. A pilot within the
       tolerance is the answer.
    2. Sizing: the mesh (or modes) is refined only if its error takes more than a
       quarter of the target ``SAFETY * tolerance``; the step gets the rest, with the
       measured order (at least ``SIZING_ORDER``). Settings beyond the run-size limits
       are refused here, before the sized run, with one line.
    3. The sized run. Its time-step error is Richardson's estimate from itself and a
       run on the same mesh at a coarser step: the previous run if the mesh was kept
       (step ratio >= 1.5, no extra run), else one companion at twice the step (the
       time error depends on the mesh, through the modes the step resolves). Its mesh
       error is the pilot's scaled by the mesh order. A mode added gets the full
       companions.
    4. If the estimate exceeds the tolerance: again from step 2, sized from the last
       run's own estimate (at most ``MAX_SIZED_RUNS`` sized runs).

    Returns the last run (with its ``error_<output>`` estimates and the attributes
    ``tolerance_m``, ``tolerance_met``, ``tolerance_choice``) and a report.
    """
    import warnings

    from .model.system_model import MAX_ELEMENTS
    from .simulation import MAX_FIXED_STEPS, run_length_range, simulate

    tol = scenario.solver.tolerance
    if tol is None:
        raise ScenarioError("solver.tolerance is not set")
    start = _time.perf_counter()
    report = ToleranceReport(tol)
    t_end = scenario.solver.t_end
    longest = run_length_range(scenario.to_model(), t_end)[1]
    if tol < ROUND_OFF_FLOOR * longest:
        raise ScenarioError(
            f"solver.tolerance = {tol:g} m is below what the solver's round-off and Newton "
            f"tolerance allow (about {ROUND_OFF_FLOOR * longest:.1g} m for this "
            f"{longest:g} m beam); ask for at least that"
        )
    scales = _tolerance_outputs(longest)
    reduced = scenario.reduction.method == "craig-bampton"
    base = modified(scenario, {"solver.tolerance": None})
    h, n = _initial_settings(base)
    h = _round_step(h, t_end)
    modes = scenario.reduction.bending_modes if reduced else None
    target = SAFETY * tol

    def settings(h: float, n: int, modes: int | None) -> Scenario:
        changes: dict = {"solver.step": h, "mesh.elements": n}
        if reduced:
            changes["reduction.bending_modes"] = modes
        return modified(base, changes)

    def say(what: str, h: float, n: int, modes: int | None) -> None:
        if progress:
            progress(
                f"{what}: step {h:.3g} s, {n} elements" + (f", {modes} modes" if reduced else "")
            )

    def record(h, n, modes, estimate: dict[str, float], how: str, result) -> None:
        report.rounds.append(
            {
                "step": h,
                "elements": n,
                "modes": modes,
                "estimate": estimate["total"],
                "time_step": estimate["time_step"],
                "mesh": estimate["mesh"],
                "mode_error": estimate["modes"] if reduced else 0.0,
                "estimated_by": how,
                "complete": result.complete,
            }
        )

    def with_companions(sc: Scenario, result: SimulationResult):
        comp = companion_settings(sc)
        results = _run_companions(comp, simulate, result)
        report.runs += len(comp.runs)
        estimates = estimate_errors(result, comp, results)
        _attach(result, estimates, comp, summary_line(estimates))
        return comp, results, estimates

    def refuse_if_too_big(h: float, n: float, reached: float) -> None:
        """Refuse settings beyond the run-size limits (h, n: the uncapped prediction)."""
        steps = t_end / h
        work = steps * (n if not reduced else 1.0)
        if steps > MAX_FIXED_STEPS or n > MAX_ELEMENTS or work > MAX_ELEMENT_STEPS:
            raise ScenarioError(
                f"solver.tolerance = {tol:g} m would need about {steps:.2g} steps with "
                f"{math.ceil(n)} elements (limits {MAX_FIXED_STEPS:.0e} steps, "
                f"{MAX_ELEMENTS} elements, {MAX_ELEMENT_STEPS:.0e} element-steps; the "
                f"{report.runs} runs so far reached {reached:.2g} m): raise the tolerance"
            )

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        # 1. the pilot and its companions
        pilot_sc = settings(h, n, modes)
        say("pilot", h, n, modes)
        pilot = _not_interrupted(simulate(pilot_sc))
        report.runs += 1
        comp, results, estimates = with_companions(pilot_sc, pilot)
        est = _scaled(estimates, scales)
        record(h, n, modes, est, "companions", pilot)
        result, met = pilot, pilot.complete and est["total"] <= tol
        if not met and pilot.complete and {"step2", "mesh"} <= set(results):
            errors = _pilot_estimates(pilot, comp, results)
            previous = pilot
            for round_ in range(MAX_SIZED_RUNS):
                # 2. sizing: the mesh only if it takes more than a quarter of the target
                n1, modes1 = n, modes
                mesh_left = est["mesh"]
                mesh_factor = 1.0
                if est["mesh"] > 0.25 * target:
                    mesh_left = 0.5 * target
                    mesh_factor = max(
                        (_magnitude(np.asarray(errors[k]["mesh"])) * s / mesh_left)
                        ** (1.0 / float(errors[k]["mesh_order"]))
                        for k, s in scales.items()
                    )
                    n1 = math.ceil(n * min(max(mesh_factor, 1.0), MAX_MESH_REFINEMENT))
                if reduced and math.isfinite(est["modes"]) and est["modes"] > 0.25 * target:
                    # (a nan/inf modes estimate: no further mode on this mesh to compare)
                    modes1 = modes + 1
                kept_modes = est["modes"] if reduced and modes1 == modes else 0.0
                share_time = max(target - mesh_left - kept_modes, 0.25 * target)
                factor = optimistic = 1.0
                for k, s in scales.items():
                    e_t = _magnitude(np.asarray(errors[k]["time"])) * s
                    order = max(float(errors[k]["order"]), SIZING_ORDER)
                    factor = max(factor, (e_t / share_time) ** (1.0 / order))
                    # with the scheme's order 2: a refusal must not be the sizing's caution
                    optimistic = max(optimistic, (e_t / share_time) ** 0.5)
                if round_ > 0:
                    # a second refinement must be one Richardson can measure
                    factor = max(factor, REFINEMENT_RATIO)
                refuse_if_too_big(h / optimistic, n * max(mesh_factor, 1.0), est["total"])
                h1 = _round_step(h / min(factor, MAX_REFINEMENT), t_end)
                # 3. the sized run
                sized_sc = settings(h1, n1, modes1)
                say("sized run" if round_ == 0 else "refined run", h1, n1, modes1)
                try:
                    result = _not_interrupted(simulate(sized_sc))
                except ScenarioError:
                    if modes1 == modes:
                        raise
                    break  # one more mode than this mesh has: stop with the last run
                report.runs += 1
                ratio = h / h1
                partner = mesh_partner = None
                if modes1 == modes and result.complete:
                    if n1 == n and ratio >= MIN_RICHARDSON_RATIO:
                        # the same mesh: the previous run is the step companion, and the
                        # pilot's mesh estimate is this mesh's
                        partner, partner_h = previous, h
                    else:
                        # a new mesh: its own coarser companions, a step at 2 h1 (the
                        # time error depends on the mesh, through the modes the step
                        # resolves) and a mesh of n1 / 2 (the pilot's mesh estimate is
                        # too far from the asymptotic range to be scaled to n1)
                        partner_h = 2.0 * h1
                        partner = _not_interrupted(
                            simulate(settings(partner_h, n1, modes1), series=COMPANION_SERIES)
                        )
                        n_half = max(n1 // 2, 1)
                        mesh_partner = _not_interrupted(
                            simulate(settings(h1, n_half, modes1), series=COMPANION_SERIES)
                        )
                        report.runs += 2
                if (
                    partner is not None
                    and partner.complete
                    and (mesh_partner is None or mesh_partner.complete)
                ):
                    final_estimates, errors = _sized_estimates(
                        result,
                        partner,
                        partner_h / h1,
                        errors,
                        mesh_partner,
                        max(n1 // 2, 1),
                        n1 / max(n1 // 2, 1),
                    )
                    mesh_note = "the pilot's"
                    if mesh_partner is not None:
                        mesh_note = f"a run on {max(n1 // 2, 1)} elements"
                    note = (
                        summary_line(final_estimates)
                        + f" (time step: Richardson with the run at {partner_h:.4g} s; mesh: "
                        f"Richardson with {mesh_note})"
                    )
                    _attach(result, final_estimates, comp, note)
                    result.dataset.attrs["error_estimate_companions"] = (
                        f"step {partner_h:g} s on the same mesh; mesh: {mesh_note}"
                    )
                    how = "richardson"
                else:
                    comp, results, final_estimates = with_companions(sized_sc, result)
                    how = "companions"
                    if {"step2", "mesh"} <= set(results):
                        errors = _pilot_estimates(result, comp, results)
                est = _scaled(final_estimates, scales)
                record(h1, n1, modes1, est, how, result)
                h, n, modes = h1, n1, modes1
                previous = result
                met = result.complete and est["total"] <= tol
                if met or not result.complete:
                    break
    report.met = bool(met)
    report.wall_s = _time.perf_counter() - start
    result.dataset.attrs["tolerance_m"] = tol
    result.dataset.attrs["tolerance_met"] = int(report.met)
    result.dataset.attrs["tolerance_choice"] = (
        f"step {h:.4g} s, {n} elements"
        + (f", {modes} bending modes" if reduced else "")
        + f" after {len(report.rounds)} run(s) with estimates ({report.runs} simulations)"
    )
    return result, report
