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
  difference d1 then, which the tests show to be honest. Adaptive steps: one
  companion at twice the tolerances (atol, rtol), estimate y_2tol - y_tol (the
  controller holds the accumulated error to its tolerance, order 1);
* mesh n: a companion at 2n elements, estimate d 2^p / (2^p - 1) with the orders the
  mesh studies measure: p = 2 for the tip position, theta and the tip deflection,
  p = 1 for the root moment and the support force (recovered from derivatives and
  multipliers). A coarser companion (n / 2) would be cheaper, but on the paper's
  5-element mesh it is outside the asymptotic range (its estimates were up to 1.6x
  and, for the root moment, 4x too large);
* modes m (reduced models): a companion with one more bending and one more axial
  mode, estimate max_t abs(y_m - y_(m+1)) (modal truncation converges fast, so the
  next modes' change bounds the rest; the axial one is needed because without axial
  modes the axial truncation dominates once a few bending modes are kept).

Each source's estimate is a signed time series (the differences scaled as above);
the total is the largest magnitude of their sum over the run, so partial
cancellation between the sources is accounted for. Estimates are max-over-time
values per output: the tip position (m,
the distance between the tip points), theta (rad), the tip deflection w (m), the
root moment (N m) and the support force (N, the distance between the force vectors).

:func:`simulate_to_tolerance` turns a tolerance on the tip position (m) into
settings: it starts from the scenario's spectrum, runs a cheap pilot with its
companions, sizes the step and the mesh (or the modes) from the measured error
constants, runs, checks the estimate against coarser companions of the run and
refines again (from the run's own estimate) while it fails.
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
#: Order range assumed for the time step (see the module docstring); without a 4h
#: companion (adaptive steps, or one the checks refuse) the order is its lower end, 1.
TIME_ORDER_RANGE = (1.0, 2.0)


def _series(result: SimulationResult, name: str) -> np.ndarray:
    ds = result.dataset
    if name == "tip_position":
        return np.stack([ds["tip_x"].values, ds["tip_y"].values], axis=-1)
    if name == "support_force":
        return np.stack([ds["pin_force_x"].values, ds["pin_force_y"].values], axis=-1)
    return ds[name].values


def _observed_order(fine: float, coarse: float, ratio: float, default: float) -> float:
    """The time order from the differences of three runs whose steps grow by ``ratio``:
    log_ratio(coarse / fine) clipped to :data:`TIME_ORDER_RANGE` (``fine`` = max|y_rh -
    y_h|, ``coarse`` = max|y_r2h - y_rh|); ``default`` where a difference is zero."""
    if not (fine > 0.0 and coarse > 0.0):
        return default
    lo, hi = TIME_ORDER_RANGE
    return min(max(math.log(coarse / fine) / math.log(ratio), lo), hi)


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

    step: float  #: fixed step (s); the first step of adaptive runs
    elements: int
    mesh_elements: int
    modes: int | None  #: bending modes of a reduced model (None: full)
    runs: dict[str, Scenario] = field(default_factory=dict)
    #: adaptive runs: (atol m, rtol) of the main run; its time-step companion has
    #: twice both (None: fixed steps, companions at 2h and 4h)
    adaptive_tolerance: tuple[float, float] | None = None

    def describe_time(self) -> str:
        """The time-step companions, for the result's attributes."""
        if self.adaptive_tolerance is None:
            return f"step {2 * self.step:g} and {4 * self.step:g} s"
        atol, rtol = self.adaptive_tolerance
        return f"adaptive steps at twice the tolerance: atol {2 * atol:g} m" + (
            f", rtol {2 * rtol:g}" if rtol else ""
        )


def _check_estimable(scenario: Scenario) -> None:
    if scenario.solver.method != "generalized-alpha":
        raise ScenarioError(
            "error estimates need generalized-alpha steps (fixed or adaptive): "
            "solver.method = 'generalized-alpha'"
        )


def companion_settings(scenario: Scenario) -> Companions:
    """The companion scenarios: ``step2``, ``step4``, ``mesh`` and (reduced) ``modes``.

    With adaptive steps the time-step companion ``step2`` is the same run at twice its
    tolerances (``atol`` and ``rtol``), and there is no ``step4``: the controller holds
    the accumulated error of the outputs to the tolerance, so the error of the time
    stepping is proportional to it, e_tol = y_2tol - y_tol (Richardson with order 1,
    the lower end of :data:`TIME_ORDER_RANGE`, which a run without ``step4`` takes).
    Measured from runs at 1, 2 and 4 times the tolerance the order came out at 0.5-1.0
    on the seed cases (their step sequences differ), and estimates with it were up to
    3.1 times the true error; with 1, 0.79-2.3 times.
    """
    _check_estimable(scenario)
    s = scenario.solver
    h = s.step
    n = scenario.mesh.elements
    finer = 2 * n
    reduced = scenario.reduction.method == "craig-bampton"
    modes = scenario.reduction.bending_modes if reduced else None
    quiet = {"output.snapshots": []}
    comp = Companions(h, n, finer, modes)
    if s.adaptive:
        comp.adaptive_tolerance = (s.atol, s.rtol)
        comp.runs["step2"] = modified(
            scenario, {"solver.atol": 2.0 * s.atol, "solver.rtol": 2.0 * s.rtol, **quiet}
        )
    else:
        comp.runs["step2"] = modified(scenario, {"solver.step": 2 * h, **quiet})
        comp.runs["step4"] = modified(scenario, {"solver.step": 4 * h, **quiet})
    comp.runs["mesh"] = modified(scenario, {"mesh.elements": finer, **quiet})
    if reduced and modes is not None:
        # one more bending mode and one more axial mode: with axial_modes = 0 the axial
        # truncation is most of the error once two or three bending modes are kept (on
        # spaghetti-cms with 6 elements and 4 bending modes the run is 2.4e-4 m from the
        # full model; a fifth bending mode changes it by 1.0e-5 m, a fifth bending and
        # a first axial mode by 2.5e-4 m)
        axial = scenario.reduction.axial_modes
        try:
            comp.runs["modes"] = modified(
                scenario,
                {"reduction.bending_modes": modes + 1, "reduction.axial_modes": axial + 1, **quiet},
            )
        except ScenarioError:
            pass  # no further mode on this mesh: the modes estimate stays nan
    return comp


def estimate_errors(
    main: SimulationResult, comp: Companions, results: dict[str, SimulationResult]
) -> list[ErrorEstimate]:
    """Error estimates of ``main`` from its companions' results (see the module docstring)."""
    out = []
    lo = TIME_ORDER_RANGE[0]
    ratio = comp.elements / comp.mesh_elements
    for name, (unit, _, mesh_order) in ESTIMATED.items():
        parts = []  # signed error series per source, for the total
        e_time = e_mesh = math.nan
        p = lo
        if "step2" in results:
            # y_h - y = C h^p gives y_2h - y_h = (2^p - 1) C h^p: the error of y_h, signed
            # like the mesh's and the modes' (so that the total adds them correctly)
            d1 = _signed_difference(results["step2"], main, name)
            if "step4" in results:
                m2 = _difference(results["step2"], results["step4"], name)
                p = _observed_order(_magnitude(d1), m2, 2.0, p)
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
        f"{comp.describe_time()}; {comp.mesh_elements} elements"
        + ("" if comp.modes is None else "; one more bending and one more axial mode")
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
MAX_SIZED_RUNS = 5
#: Largest refinement factor of one sizing step: the step, and the mesh (whose pilot
#: estimate, on a coarse step, is inflated by the modes that step does not resolve;
#: each sized run measures its own mesh error again).
MAX_REFINEMENT = 16.0
MAX_MESH_REFINEMENT = 4.0
#: A run on the previous run's mesh at least this many times finer in step gets its
#: time-step estimate from the previous run (Richardson with that ratio); closer, it
#: gets companions.
MIN_RICHARDSON_RATIO = 1.5
#: A further refinement on the same mesh and modes halves the step at least: Richardson
#: with a ratio r divides the difference by r^p - 1, so a small ratio turns the noise of
#: pre-asymptotic differences (the high modes the step starts to resolve) into a large
#: estimate (a new mesh or new modes get companions of their own).
REFINEMENT_RATIO = 2.0
#: Most bending modes one sizing step of a reduced model adds.
MAX_MODES_ADDED = 4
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
        Per run: step (s), elements, bending and axial modes (None for a full
        model), the estimate (m, the signed total) and its parts (``time_step``,
        ``mesh``, ``mode_error``), how it was estimated (``"companions"``: finer and
        coarser companions as :func:`simulate_with_error_estimate`; ``"richardson"``:
        coarser runs of its own, :func:`_sized_estimates`), completeness.
    met : bool
        The last run's parts add up to within the tolerance (:func:`_within`).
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


def _round_step(h: float, t_end: float, multiple: int = 1) -> float:
    """The largest step at most ``h`` that divides the run in a whole number of steps,
    a multiple of ``multiple`` (s); the relative margin keeps t_end / (t_end / N) at N."""
    steps = math.ceil(t_end / h * (1.0 - 1e-12))
    return t_end / (multiple * math.ceil(steps / multiple))


#: What the tolerance is measured on: output -> scale to metres (theta: x L_max).
def _tolerance_outputs(longest: float) -> dict[str, float]:
    return {"tip_position": 1.0, "theta": longest}


def _pilot_estimates(
    pilot: SimulationResult,
    comp: Companions,
    results: dict[str, SimulationResult],
) -> dict[str, dict[str, np.ndarray | float]]:
    """Signed error series of the pilot per output and source, with the time order."""
    out = {}
    for name, (_, _, mesh_order) in ESTIMATED.items():
        d1 = _signed_difference(results["step2"], pilot, name)  # (2^p - 1) e_h
        p = TIME_ORDER_RANGE[0]
        if "step4" in results:
            m2 = _difference(results["step2"], results["step4"], name)
            p = _observed_order(_magnitude(d1), m2, 2.0, p)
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
#: (theta converges at order 0.3 from 5 to 10 elements on the retracted pendulum, at 2
#: on the one paid out horizontally): :func:`simulate_to_tolerance` then takes the
#: finer 2n as the mesh partner.
ASYMPTOTIC_ELEMENTS = 10


def mesh_partner_elements(elements: int) -> int:
    """The mesh partner of a sized run on ``elements``: half of them, or twice them
    when half would be below :data:`ASYMPTOTIC_ELEMENTS` (5 against 10 elements put the
    mesh error of 10 on the horizontal release paid out at 4.5 times the true one)."""
    half = max(elements // 2, 1)
    return half if half >= ASYMPTOTIC_ELEMENTS else 2 * elements


def _sized_estimates(
    final: SimulationResult,
    step_partner: SimulationResult,
    step_ratio: float,
    errors: dict,
    mesh_partner: SimulationResult | None = None,
    mesh_elements: tuple[int, int] = (2 * ASYMPTOTIC_ELEMENTS, ASYMPTOTIC_ELEMENTS),
    step_partner_coarser: SimulationResult | None = None,
    mesh_reference: SimulationResult | None = None,
) -> tuple[list[ErrorEstimate], dict]:
    """Error estimates of a sized run from coarser-step runs of it.

    The time-step error is Richardson's from ``step_partner``, the same mesh at a step
    ``step_ratio`` times larger: (y_partner - y_final) / (r^p - 1). The order p is
    measured here when ``step_partner_coarser`` (a step ``step_ratio`` times larger
    again) is given, log_r(max|y_coarser - y_partner| / max|y_partner - y_final|)
    clipped to :data:`TIME_ORDER_RANGE`; else it is that of ``errors``
    (:func:`_pilot_estimates`). The mesh error is Richardson's from ``mesh_partner``
    against ``mesh_reference``, the run on the final mesh at the partner's step
    (default: ``final`` itself), with ``mesh_elements`` = (the final's, the partner's)
    elements, r their ratio: e_n = (y_partner - y_reference) / (r^-q - 1), for a
    coarser partner (r < 1) or a finer one (r > 1), with the order q of
    :data:`ESTIMATED` (the caller keeps pairs in the asymptotic range, see
    ``ASYMPTOTIC_ELEMENTS``). Without a partner it is the mesh series of ``errors``
    (the run's mesh is that of those errors). Returns the estimates and the run's
    error series (in the form of :func:`_pilot_estimates`).
    """
    out, series_out = [], {}
    for name, (unit, _, mesh_order) in ESTIMATED.items():
        entry = errors[name]
        p = float(entry["order"])
        diff = _signed_difference(step_partner, final, name)
        if step_partner_coarser is not None:
            m2 = _difference(step_partner_coarser, step_partner, name)
            p = _observed_order(_magnitude(diff), m2, step_ratio, p)
        lengths = [diff.shape[0]]
        if mesh_partner is not None:
            reference = final if mesh_reference is None else mesh_reference
            dm = _signed_difference(mesh_partner, reference, name)
            lengths.append(dm.shape[0])
        else:
            lengths.append(np.asarray(entry["mesh"]).shape[0])
        if "modes" in entry:
            lengths.append(np.asarray(entry["modes"]).shape[0])
        k = min(lengths)  # every part over the same samples
        time1 = diff[:k] / (step_ratio**p - 1.0)
        if mesh_partner is not None:
            n_final, n_partner = mesh_elements
            q = mesh_order
            mesh1 = dm[:k] / ((n_partner / n_final) ** -q - 1.0)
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


def _within(estimate: dict[str, float], tol: float) -> bool:
    """The tolerance is met when the sources' estimates add up to within it.

    The signed total can be smaller (the step's and the mesh's errors cancel in part),
    but it relies on the signs of estimates taken from different companions: on the
    seed pendulum at 1e-4 m (h = 4.7e-5 s, n = 26) the time step's and the mesh's
    estimates, 9.3e-5 and 7.1e-5 m, each within a factor 1.6 of the true 6.0e-5 and
    8.5e-5 m, summed to 6.9e-5 m, while the run was 1.05e-4 m from a converged one.
    """
    # (the signed total is at most this sum; a nan part is inf here: not met)
    return estimate["time_step"] + estimate["mesh"] + estimate["modes"] <= tol


def _more_modes(
    modes: tuple[int, int], history: list[tuple[tuple[int, int], float]], share: float
) -> tuple[int, int]:
    """The (bending, axial) modes of a reduced model's next sized run.

    ``history``: the modes and the modes estimate (m) of the runs so far, the current
    one last. The truncation error falls about geometrically with the bending modes
    kept, so bending modes are added as many as the cut per mode measured between
    the last two bending counts predicts for the estimate to reach ``share`` (m), at
    most :data:`MAX_MODES_ADDED` (one without a measurement). When the last bending
    modes added cut the estimate by less than a fifth, or by less than half the cut
    the measured rate predicted, the axial truncation dominates (without axial modes
    it is most of the error once a few bending modes are kept): an axial mode is
    added instead.
    """
    bending, axial = modes
    now = history[-1][1]
    before = [(m, e) for m, e in history[:-1] if m[1] == axial and m[0] < bending]
    if not before:
        return bending + 1, axial
    (b0, _), e0 = before[-1]
    k = bending - b0
    cut = (now / e0) ** (1.0 / k) if e0 > 0.0 else 1.0
    stalled = now > 0.8 * e0
    earlier = [(m, e) for m, e in before[:-1] if m[0] < b0]
    if earlier and not stalled:
        (b1, _), e1 = earlier[-1]
        rate = (e0 / e1) ** (1.0 / (b0 - b1)) if e1 > 0.0 else 1.0
        stalled = now > 2.0 * e0 * rate**k  # far short of the measured rate's prediction
    if stalled:
        return bending, axial + 1
    more = 1
    if 0.0 < cut < 1.0 and now > share:
        more = min(max(math.ceil(math.log(share / now) / math.log(cut)), 1), MAX_MODES_ADDED)
    return bending + more, axial


def simulate_to_tolerance(
    scenario: Scenario, progress: Callable[[str], None] | None = None
) -> tuple[SimulationResult, ToleranceReport]:
    """Choose the step and the mesh (or modes) so that the tip position error is below
    ``scenario.solver.tolerance`` (m); theta is held to tolerance / L_max (rad).

    1. Pilot: settings from the scenario's spectrum (:func:`_initial_settings`), run
       with its companions (2h, 4h, 2n; a reduced model also one more bending and
       axial mode), which measure the error series of each source and the time order.
       A pilot within the tolerance is the answer.
    2. Sizing: the mesh (or modes) is refined only if its error takes more than a
       quarter of the target ``SAFETY * tolerance`` (and then to at least
       2 x ``ASYMPTOTIC_ELEMENTS``, whose mesh partner is half of them, the cheap
       one; see :func:`mesh_partner_elements`); the step gets the rest, with the
       measured order (at least ``SIZING_ORDER``). Settings beyond the run-size limits
       are refused here, before the sized run, with one line. A further refinement on
       the same mesh is a power of 2 of the last step (at least 2). A reduced
       model's modes: :func:`_more_modes`.
    3. The sized run and its estimate from coarser-step runs of it
       (:func:`_sized_estimates`). On the last run's mesh: Richardson with the last
       run (and the order measured if the run a step ratio coarser again was made,
       as after a halving), the last run's mesh estimate. On a new mesh (a multiple
       of 4 steps): runs at 2 h1 and 4 h1 (time error and its order) and, at 2 h1,
       one on n1 / 2 elements (2 n1 below 2 x ``ASYMPTOTIC_ELEMENTS``) against the
       2 h1 run (mesh error). Runs already made are reused. A mode added, or a
       companion refused or stopped early, gets the full companions.
    4. Accepted if the parts add up to within the tolerance (:func:`_within`);
       otherwise again from step 2, sized from the last run's own estimate (at most
       ``MAX_SIZED_RUNS`` sized runs).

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
    # a reduced model's modes: (bending, axial)
    modes = (scenario.reduction.bending_modes, scenario.reduction.axial_modes) if reduced else None
    target = SAFETY * tol

    def settings(h: float, n: int, modes: tuple[int, int] | None) -> Scenario:
        changes: dict = {"solver.step": h, "mesh.elements": n}
        if modes is not None:
            changes["reduction.bending_modes"], changes["reduction.axial_modes"] = modes
        return modified(base, changes)

    def describe(h: float, n: int, modes: tuple[int, int] | None) -> str:
        return f"step {h:.4g} s, {n} elements" + (
            "" if modes is None else f", {modes[0]} bending and {modes[1]} axial modes"
        )

    def say(what: str, h: float, n: int, modes: tuple[int, int] | None) -> None:
        if progress:
            progress(f"{what}: {describe(h, n, modes)}")

    def record(h, n, modes, estimate: dict[str, float], how: str, result) -> None:
        report.rounds.append(
            {
                "step": h,
                "elements": n,
                "modes": None if modes is None else modes[0],
                "axial_modes": None if modes is None else modes[1],
                "estimate": estimate["total"],
                "time_step": estimate["time_step"],
                "mesh": estimate["mesh"],
                "mode_error": estimate["modes"] if reduced else 0.0,
                "estimated_by": how,
                "complete": result.complete,
            }
        )

    made: dict[tuple, SimulationResult] = {}  # runs by (steps, elements, modes)

    def key(h: float, n: int, modes: tuple[int, int] | None) -> tuple:
        steps = t_end / h
        # a whole number of steps is the run's identity; any other step, its value
        whole = abs(steps - round(steps)) < 1e-6 * steps
        return (round(steps) if whole else h, n, modes)

    def with_companions(sc: Scenario, h: float, n: int, modes, result: SimulationResult):
        comp = companion_settings(sc)
        results = _run_companions(comp, simulate, result)
        report.runs += len(comp.runs)
        for name, settings_of in (
            ("step2", (2 * h, n, modes)),
            ("step4", (4 * h, n, modes)),
            ("mesh", (h, comp.mesh_elements, modes)),
        ):
            if name in results:  # later rounds may reuse them (see lean)
                made[key(*settings_of)] = results[name]
        estimates = estimate_errors(result, comp, results)
        _attach(result, estimates, comp, summary_line(estimates))
        return comp, results, estimates

    def cached(h: float, n: int, modes: tuple[int, int] | None) -> SimulationResult | None:
        """The complete run already made with these settings, or None."""
        run = made.get(key(h, n, modes))
        return run if run is not None and run.complete else None

    def lean(h: float, n: int, modes: tuple[int, int] | None) -> SimulationResult | None:
        """A complete companion run (the time series the estimates need), the same
        settings' run already made, or None if the checks refuse it or it stops early."""
        k = key(h, n, modes)
        if k not in made:
            try:
                made[k] = _not_interrupted(simulate(settings(h, n, modes), series=COMPANION_SERIES))
            except ScenarioError:
                return None
            finally:
                report.runs += 1
        return cached(h, n, modes)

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
        made[key(h, n, modes)] = pilot
        comp, results, estimates = with_companions(pilot_sc, h, n, modes, pilot)
        est = _scaled(estimates, scales)
        record(h, n, modes, est, "companions", pilot)
        result, met = pilot, pilot.complete and _within(est, tol)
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
                    if n1 > n:
                        # a refined mesh of at least 20: its mesh partner is then n1 / 2
                        # (a quarter of the run's cost) instead of 2 n1 (the run's cost)
                        n1 = max(n1, 2 * ASYMPTOTIC_ELEMENTS)
                if reduced and math.isfinite(est["modes"]) and est["modes"] > 0.25 * target:
                    # (a nan/inf modes estimate: no further mode on this mesh to compare)
                    # (rounds on other meshes too: the low modes' truncation is the
                    # beam's, not the mesh's; a nan or inf estimate measures nothing)
                    history = [
                        ((r["modes"], r["axial_modes"]), r["mode_error"])
                        for r in report.rounds
                        if math.isfinite(r["mode_error"])
                    ]
                    modes1 = _more_modes(modes, history, 0.25 * target)
                kept_modes = est["modes"] if reduced and modes1 == modes else 0.0
                share_time = max(target - mesh_left - kept_modes, 0.25 * target)
                factor = optimistic = 1.0
                for k, s in scales.items():
                    e_t = _magnitude(np.asarray(errors[k]["time"])) * s
                    order = max(float(errors[k]["order"]), SIZING_ORDER)
                    factor = max(factor, (e_t / share_time) ** (1.0 / order))
                    # with the scheme's order 2: a refusal must not be the sizing's caution
                    optimistic = max(optimistic, (e_t / share_time) ** 0.5)
                same_mesh = n1 == n and modes1 == modes
                if round_ > 0 and same_mesh:
                    # a further refinement on the same mesh must be one Richardson can
                    # measure: a power of 2 of the last step, so that the last run and
                    # its 2h companion are the new run's 2h and 4h companions (a new
                    # mesh or new modes get companions of their own, and the step
                    # only what its share asks)
                    factor = max(factor, REFINEMENT_RATIO)
                    factor = 2.0 ** math.ceil(math.log2(factor) * (1.0 - 1e-12))
                refuse_if_too_big(h / optimistic, n * max(mesh_factor, 1.0), est["total"])
                # on a new mesh, a multiple of 4 steps: the companions at 2 h1 and 4 h1
                # then divide the run too
                h1 = _round_step(h / min(factor, MAX_REFINEMENT), t_end, 1 if same_mesh else 4)
                refuse_if_too_big(h1, n1, est["total"])  # the settings actually run
                # 3. the sized run
                # (more bending modes than the mesh has are refused: then one more, and
                # if that is refused too, the last run stands)
                tried = [modes1]
                if modes1 != modes and modes1[0] > modes[0] + 1:
                    tried.append((modes[0] + 1, modes1[1]))
                result = None
                for modes1 in tried:
                    sized_sc = settings(h1, n1, modes1)
                    say("sized run" if round_ == 0 else "refined run", h1, n1, modes1)
                    try:
                        result = _not_interrupted(simulate(sized_sc))
                        break
                    except ScenarioError:
                        if modes1 == modes:
                            raise
                if result is None:
                    result = previous
                    break
                report.runs += 1
                made[key(h1, n1, modes1)] = result
                ratio = h / h1
                partner = mesh_partner = coarser = mesh_reference = None
                n_mesh = n1
                if modes1 == modes and result.complete:
                    if n1 == n and ratio >= MIN_RICHARDSON_RATIO:
                        # the same mesh: the previous run is the step companion, and the
                        # previous run's mesh estimate is this mesh's
                        partner, partner_h = previous, h
                        # the order is measured if the run a step ratio coarser again
                        # was made (the last run's 2h companion, after a halving)
                        coarser = cached(h * ratio, n1, modes1)
                    else:
                        # a new mesh: its own coarser companions at 2 h1 and 4 h1 (the
                        # time error and its order depend on the mesh, through the modes
                        # the step resolves) and a mesh of n1 / 2 at 2 h1, compared with
                        # the 2 h1 run (the last run's mesh estimate is too far from the
                        # asymptotic range to be scaled to n1; the mesh error barely
                        # depends on the step, and at 2 h1 the pair costs half as much;
                        # the partner's size: mesh_partner_elements)
                        partner_h = 2.0 * h1
                        n_mesh = mesh_partner_elements(n1)
                        partner = lean(partner_h, n1, modes1)
                        coarser = lean(2.0 * partner_h, n1, modes1)
                        mesh_partner = lean(partner_h, n_mesh, modes1)
                        mesh_reference = partner
                # (partner: the complete previous run or a complete companion; a new
                # mesh needs its mesh partner too; without ``coarser`` the order is
                # that of ``errors``)
                if partner is not None and (mesh_partner is not None or mesh_reference is None):
                    step_ratio = partner_h / h1
                    final_estimates, errors = _sized_estimates(
                        result,
                        partner,
                        step_ratio,
                        errors,
                        mesh_partner,
                        (n1, n_mesh),
                        step_partner_coarser=coarser,
                        mesh_reference=mesh_reference,
                    )
                    mesh_note = "the last run's estimate, same mesh"
                    if mesh_partner is not None:
                        mesh_note = f"a run on {n_mesh} elements at {partner_h:.4g} s"
                    order_note = "" if coarser is None else f" and {partner_h * step_ratio:.4g} s"
                    note = (
                        summary_line(final_estimates)
                        + f" (time step: Richardson with the runs at {partner_h:.4g} s"
                        f"{order_note}; mesh: Richardson with {mesh_note})"
                    )
                    _attach(result, final_estimates, comp, note)
                    result.dataset.attrs["error_estimate_companions"] = (
                        f"step {partner_h:g} s{order_note} on the same mesh; mesh: {mesh_note}"
                    )
                    how = "richardson"
                else:
                    comp, results, final_estimates = with_companions(
                        sized_sc, h1, n1, modes1, result
                    )
                    how = "companions"
                    if {"step2", "mesh"} <= set(results):
                        errors = _pilot_estimates(result, comp, results)
                est = _scaled(final_estimates, scales)
                record(h1, n1, modes1, est, how, result)
                h, n, modes = h1, n1, modes1
                previous = result
                met = result.complete and _within(est, tol)
                if met or not result.complete:
                    break
    report.met = bool(met)
    report.wall_s = _time.perf_counter() - start
    result.dataset.attrs["tolerance_m"] = tol
    result.dataset.attrs["tolerance_met"] = int(report.met)
    result.dataset.attrs["tolerance_choice"] = (
        describe(h, n, modes)
        + f" after {len(report.rounds)} run(s) with estimates ({report.runs} simulations)"
    )
    return result, report
