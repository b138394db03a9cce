"""Peer benchmark: constant-length elastic pendulum simulated with Exudyn.

The reference problem is a straight elastic beam pinned at the origin (position
fixed, rotation free) that is released from rest under gravity.  It is modelled
with Exudyn's planar ANCF cable element (``ObjectANCFCable2D``, nodes of type
``NodePoint2DSlope1``) and integrated with Exudyn's implicit generalized-alpha
solver.  The module provides

* :func:`simulate_exudyn_pendulum` -- one Exudyn run, tip position history and
  the wall time of the ``SolveDynamic`` call;
* :func:`converged_reference` -- Exudyn's own converged tip history, found by
  refining steps and elements until the tip X position changes by less than a
  tolerance;
* :func:`cheapest_settings` -- the cheapest (elements, steps) pair whose tip X
  error against the converged history stays below a tolerance;
* :func:`rigid_pendulum_check` -- sanity check of the set-up against the rigid
  pendulum ODE (stiffness multiplied by a large factor).

Exudyn is an optional dependency (``pip install -e .[peer]``); it is imported
lazily so that this module can be imported without it.

Run ``python benchmarks/peer_exudyn.py --help`` for the command-line study.
"""

from __future__ import annotations

import argparse
import functools
import math
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import NDArray

# --------------------------------------------------------------------------
# problem data
# --------------------------------------------------------------------------
LENGTH = 1.0  #: beam length [m]
RADIUS = 0.03  #: radius of the circular cross-section [m]
AREA = math.pi * RADIUS**2  #: cross-section area [m^2]
SECOND_MOMENT = math.pi * RADIUS**4 / 4.0  #: second moment of area [m^4]
DENSITY = 2000.0  #: mass density [kg/m^3]
YOUNGS_MODULUS = 2.0e8  #: Young's modulus [Pa]
GRAVITY = 9.81  #: gravitational acceleration along -Y [m/s^2]
T_END = 5.0  #: simulated time span [s]

#: The two initial angles of the benchmark (from +X, counter-clockwise).
THETA0_CASES: tuple[float, ...] = (-5.0 * math.pi / 12.0, 0.0)

_INSTALL_HINT = (
    "Exudyn is required for the peer benchmark; install the optional "
    "dependency group: pip install -e .[peer]"
)

FloatArray = NDArray[np.float64]


# --------------------------------------------------------------------------
# Exudyn import
# --------------------------------------------------------------------------
@functools.cache
def _exudyn(prefer_fast: bool = True) -> ModuleType:
    """Import Exudyn lazily.

    Parameters
    ----------
    prefer_fast : bool, optional
        Ask Exudyn to load its ``exudynCPPfast`` module (no range checks,
        AVX2; roughly 10 % faster here).  This only has an effect if Exudyn
        has not been imported yet in this process; Exudyn falls back to the
        regular module on CPUs without AVX2.

    Returns
    -------
    module
        The ``exudyn`` package.

    Raises
    ------
    ImportError
        If Exudyn is not installed.
    """
    if prefer_fast and "exudyn" not in sys.modules and not hasattr(sys, "exudynFast"):
        sys.exudynFast = True  # type: ignore[attr-defined]
    try:
        import exudyn
    except ImportError as err:  # pragma: no cover - depends on environment
        raise ImportError(_INSTALL_HINT) from err
    return exudyn


def _exudyn_module_name(exu: ModuleType) -> str:
    """Return the name of the compiled Exudyn module that was loaded."""
    return str(getattr(exu, "_compiledModuleName", "unknown"))


def _exudyn_version(exu: ModuleType) -> str:
    """Return the Exudyn version string."""
    config = getattr(exu, "config", None)
    if config is not None and hasattr(config, "Version"):
        return str(config.Version())
    return str(getattr(exu, "__version__", "unknown"))


# --------------------------------------------------------------------------
# single simulation
# --------------------------------------------------------------------------
_DEFAULT_OPTIONS: dict[str, Any] = {
    "stiffness_factor": 1.0,
    "reduced_integration": 0,
    "solver_type": "GeneralizedAlpha",
    "use_modified_newton": True,
    "relative_tolerance": 1e-8,
    "absolute_tolerance": 1e-10,
    "max_newton_iterations": 25,
    "adaptive_step": False,
    "linear_solver": "EXUdense",
    "output_every": 1,
}


def simulate_exudyn_pendulum(
    theta0: float,
    elements: int,
    steps: int,
    t_end: float = T_END,
    spectral_radius: float | None = None,
    **solver_options: Any,
) -> dict[str, Any]:
    """Simulate the pinned elastic pendulum with Exudyn's ANCF cable element.

    Parameters
    ----------
    theta0 : float
        Initial angle of the straight beam from the +X axis [rad],
        counter-clockwise positive.
    elements : int
        Number of ``ObjectANCFCable2D`` elements.
    steps : int
        Number of (constant) time steps over ``[0, t_end]``.
    t_end : float, optional
        End time [s].
    spectral_radius : float or None, optional
        Generalized-alpha spectral radius at infinity; ``None`` keeps Exudyn's
        default (0.9).
    **solver_options
        Further settings, see *Other Parameters*.

    Other Parameters
    ----------------
    stiffness_factor : float, default 1.0
        Multiplies both E*A and E*I (used by the rigid-pendulum check).
    reduced_integration : int, default 0
        ``ObjectANCFCable2D.useReducedOrderIntegration`` (0, 1 or 2).
    solver_type : str, default ``"GeneralizedAlpha"``
        Name of an ``exudyn.DynamicSolverType`` member; the implicit ones are
        ``"GeneralizedAlpha"`` and ``"TrapezoidalIndex2"``.
    use_modified_newton : bool, default True
        ``timeIntegration.newton.useModifiedNewton`` (Exudyn's default).
    relative_tolerance, absolute_tolerance : float, default 1e-8, 1e-10
        Newton tolerances (Exudyn's defaults).
    max_newton_iterations : int, default 25
        ``timeIntegration.newton.maxIterations``.
    adaptive_step : bool, default False
        Allow Exudyn to cut the step on Newton failure.  Off so that ``steps``
        is exactly the number of steps taken; a failing Newton iteration then
        raises ``exudyn.SolverError``.
    linear_solver : str, default ``"EXUdense"``
        Name of an ``exudyn.LinearSolverType`` member.
    output_every : int, default 1
        Store the tip position every ``output_every`` steps.

    Returns
    -------
    dict
        ``time``, ``tip_x``, ``tip_y``, ``chord_angle`` (``atan2`` of the tip
        position, unwrapped) as numpy arrays at the output times; ``solver_wall_s``
        (``time.perf_counter`` around ``SolveDynamic`` only); ``steps``,
        ``elements``, ``t_end``, ``spectral_radius``; ``newton_iterations``
        and ``jacobian_updates`` (Exudyn's ``it.newtonStepsCount`` and
        ``it.newtonJacobiCount``); ``exudyn_version``, ``exudyn_module``
        and the effective ``options``.

    Raises
    ------
    ImportError
        If Exudyn is not installed.
    TypeError
        For an unknown key in ``solver_options``.
    ValueError
        For non-positive ``elements``, ``steps`` or ``t_end``.
    """
    unknown = set(solver_options) - set(_DEFAULT_OPTIONS)
    if unknown:
        raise TypeError(f"unknown solver option(s): {sorted(unknown)}")
    if elements < 1 or steps < 1 or t_end <= 0.0:
        raise ValueError("elements, steps and t_end must be positive")
    opts = {**_DEFAULT_OPTIONS, **solver_options}

    exu = _exudyn()
    from exudyn.itemInterface import (
        LoadMassProportional,
        MarkerBodyMass,
        MarkerNodeCoordinate,
        NodePoint2DSlope1,
        NodePointGround,
        ObjectANCFCable2D,
        ObjectConnectorCoordinate,
        SensorNode,
    )

    system_container = exu.SystemContainer()
    mbs = system_container.AddSystem()

    # nodes: reference configuration = straight initial configuration, so
    # that the initial displacements and velocities are all zero
    cos0, sin0 = math.cos(theta0), math.sin(theta0)
    element_length = LENGTH / elements
    nodes = []
    for i in range(elements + 1):
        s = i * element_length
        nodes.append(
            mbs.AddNode(
                NodePoint2DSlope1(
                    referenceCoordinates=[s * cos0, s * sin0, cos0, sin0],
                    initialCoordinates=[0.0, 0.0, 0.0, 0.0],
                    initialVelocities=[0.0, 0.0, 0.0, 0.0],
                )
            )
        )

    factor = float(opts["stiffness_factor"])
    mass_per_length = DENSITY * AREA
    for i in range(elements):
        cable = mbs.AddObject(
            ObjectANCFCable2D(
                length=element_length,
                massPerLength=mass_per_length,
                bendingStiffness=factor * YOUNGS_MODULUS * SECOND_MOMENT,
                axialStiffness=factor * YOUNGS_MODULUS * AREA,
                nodeNumbers=[nodes[i], nodes[i + 1]],
                useReducedOrderIntegration=int(opts["reduced_integration"]),
            )
        )
        mass_marker = mbs.AddMarker(MarkerBodyMass(bodyNumber=cable))
        mbs.AddLoad(LoadMassProportional(markerNumber=mass_marker, loadVector=[0.0, -GRAVITY, 0.0]))

    # pin: x and y of node 0 fixed to a ground coordinate, slope free
    ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    ground_marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    for coordinate in (0, 1):
        node_marker = mbs.AddMarker(
            MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=coordinate)
        )
        mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[ground_marker, node_marker]))

    tip_sensor = mbs.AddSensor(
        SensorNode(
            nodeNumber=nodes[-1],
            outputVariableType=exu.OutputVariableType.Position,
            storeInternal=True,
            writeToFile=False,
        )
    )
    mbs.Assemble()

    settings = exu.SimulationSettings()
    ti = settings.timeIntegration
    ti.numberOfSteps = int(steps)
    ti.startTime = 0.0
    ti.endTime = float(t_end)
    ti.verboseMode = 0
    ti.adaptiveStep = bool(opts["adaptive_step"])
    if spectral_radius is not None:
        ti.generalizedAlpha.spectralRadius = float(spectral_radius)
    ti.newton.useModifiedNewton = bool(opts["use_modified_newton"])
    ti.newton.relativeTolerance = float(opts["relative_tolerance"])
    ti.newton.absoluteTolerance = float(opts["absolute_tolerance"])
    ti.newton.maxIterations = int(opts["max_newton_iterations"])
    settings.linearSolver.solverType = getattr(exu.LinearSolverType, opts["linear_solver"])
    # no files: no solution file, sensors stored in memory only
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = int(opts["output_every"]) * t_end / steps
    settings.show.computationTime = False
    settings.show.statistics = False
    solver_type = getattr(exu.DynamicSolverType, opts["solver_type"])

    start = time.perf_counter()
    exu.SolveDynamic(mbs, settings, solverType=solver_type)
    wall = time.perf_counter() - start

    data = np.asarray(mbs.GetSensorStoredData(tip_sensor), dtype=float)
    iteration = mbs.sys["dynamicSolver"].it
    return {
        "time": data[:, 0].copy(),
        "tip_x": data[:, 1].copy(),
        "tip_y": data[:, 2].copy(),
        "chord_angle": np.unwrap(np.arctan2(data[:, 2], data[:, 1])),
        "solver_wall_s": wall,
        "steps": int(steps),
        "elements": int(elements),
        "t_end": float(t_end),
        "theta0": float(theta0),
        "spectral_radius": float(ti.generalizedAlpha.spectralRadius),
        "newton_iterations": int(iteration.newtonStepsCount),
        "jacobian_updates": int(iteration.newtonJacobiCount),
        "exudyn_version": _exudyn_version(exu),
        "exudyn_module": _exudyn_module_name(exu),
        "options": opts,
    }


# --------------------------------------------------------------------------
# comparison helpers
# --------------------------------------------------------------------------
def max_tip_x_difference(run: dict[str, Any], reference: dict[str, Any]) -> float:
    """Maximum tip X difference of a run against a (finer) reference history.

    Parameters
    ----------
    run : dict
        Result of :func:`simulate_exudyn_pendulum`.
    reference : dict
        Result with a fine output grid; it is linearly interpolated to the
        output times of ``run`` (the reference grid is at least as fine as the
        runs compared with it, so the interpolation error is far below 1e-6 m).

    Returns
    -------
    float
        ``max |tip_x - tip_x_ref|`` over the output times of ``run`` [m].
    """
    ref_x = np.interp(run["time"], reference["time"], reference["tip_x"])
    return float(np.max(np.abs(run["tip_x"] - ref_x)))


@dataclass
class ConvergenceStep:
    """One refinement of the convergence study."""

    elements: int
    steps: int
    change_m: float  #: max tip X change against the previous (coarser) run
    solver_wall_s: float


@dataclass
class ConvergedReference:
    """Exudyn's converged tip history and the refinement sequences."""

    theta0: float
    run: dict[str, Any]
    time_sequence: list[ConvergenceStep] = field(default_factory=list)
    element_sequence: list[ConvergenceStep] = field(default_factory=list)
    recheck: list[ConvergenceStep] = field(default_factory=list)
    tolerance_m: float = 5e-5

    @property
    def elements(self) -> int:
        """Number of elements of the reference run."""
        return int(self.run["elements"])

    @property
    def steps(self) -> int:
        """Number of steps of the reference run."""
        return int(self.run["steps"])


def _refine(
    simulate: Callable[[int, int], dict[str, Any]],
    pairs: Sequence[tuple[int, int]],
    tolerance: float,
    log: Callable[[str], None] | None,
    label: str,
) -> tuple[dict[str, Any], list[ConvergenceStep], bool]:
    """Run a refinement sequence until successive tip X histories agree.

    Returns the last run, the sequence and whether it converged.
    """
    sequence: list[ConvergenceStep] = []
    previous: dict[str, Any] | None = None
    for elements, steps in pairs:
        run = simulate(elements, steps)
        # compare on the coarser (previous) output grid
        change = math.nan if previous is None else max_tip_x_difference(previous, run)
        sequence.append(ConvergenceStep(elements, steps, change, run["solver_wall_s"]))
        if log is not None:
            log(
                f"  [{label}] elements={elements:3d} steps={steps:7d} "
                f"change={change:.3e} m wall={run['solver_wall_s']:.2f} s"
            )
        previous = run
        if change < tolerance:
            return run, sequence, True
    assert previous is not None
    return previous, sequence, False


def converged_reference(
    theta0: float,
    tolerance: float = 5e-5,
    start_elements: int = 8,
    start_steps: int = 2500,
    max_elements: int = 64,
    max_steps: int = 160000,
    spectral_radius: float | None = None,
    log: Callable[[str], None] | None = print,
) -> ConvergedReference:
    """Find Exudyn's own converged tip X history for one initial angle.

    Three stages, each doubling one resolution until the maximum tip X change
    between successive runs over ``[0, T_END]`` is below ``tolerance``:

    1. steps ``start_steps, 2*start_steps, ...`` at ``start_elements``;
    2. elements ``2, 4, 8, ...`` at the converged number of steps;
    3. if the converged number of elements differs from ``start_elements``:
       steps again (from half the converged count) at the converged number of
       elements, since the eigenfrequencies depend on the mesh.

    The reference is the last (finest) run of the last stage.

    Parameters
    ----------
    theta0 : float
        Initial angle [rad].
    tolerance : float, optional
        Convergence tolerance on tip X [m] (0.05 mm).
    start_elements, start_steps : int, optional
        Initial discretisation of stage 1.
    max_elements, max_steps : int, optional
        Refinement limits; a ``RuntimeError`` is raised if they are reached
        without convergence.
    spectral_radius : float or None, optional
        Generalized-alpha spectral radius (``None``: Exudyn's default 0.9).
    log : callable or None, optional
        Progress printer.

    Returns
    -------
    ConvergedReference
        Reference run and the three refinement sequences.
    """

    def simulate(elements: int, steps: int) -> dict[str, Any]:
        return simulate_exudyn_pendulum(theta0, elements, steps, spectral_radius=spectral_radius)

    def doubling(first: int, last: int) -> list[int]:
        values = [first]
        while values[-1] * 2 <= last:
            values.append(values[-1] * 2)
        return values

    if log is not None:
        log(f"theta0 = {theta0:+.6f} rad: convergence study (tol {tolerance:.1e} m)")
    _, time_seq, ok = _refine(
        simulate,
        [(start_elements, s) for s in doubling(start_steps, max_steps)],
        tolerance,
        log,
        "steps",
    )
    if not ok:
        raise RuntimeError("time refinement did not converge; raise max_steps")
    steps = time_seq[-1].steps
    ref, elem_seq, ok = _refine(
        simulate,
        [(e, steps) for e in doubling(2, max_elements)],
        tolerance,
        log,
        "elements",
    )
    if not ok:
        raise RuntimeError("element refinement did not converge; raise max_elements")
    elements = elem_seq[-1].elements
    if elements == start_elements:
        return ConvergedReference(theta0, ref, time_seq, elem_seq, [], tolerance)
    ref, recheck, ok = _refine(
        simulate,
        [(elements, s) for s in doubling(steps // 2, max_steps)],
        tolerance,
        log,
        "re-check steps",
    )
    if not ok:
        raise RuntimeError("time re-check did not converge; raise max_steps")
    return ConvergedReference(theta0, ref, time_seq, elem_seq, recheck, tolerance)


# --------------------------------------------------------------------------
# cheapest settings within a tolerance
# --------------------------------------------------------------------------
DEFAULT_ELEMENT_CANDIDATES: tuple[int, ...] = (1, 2, 3, 4, 6, 8, 12, 16)
DEFAULT_STEP_CANDIDATES: tuple[int, ...] = (
    100, 150, 200, 250, 300, 400, 500, 600, 800, 1000, 1250, 1500, 2000,
    2500, 3000, 4000, 5000, 6000, 8000, 10000,
)  # fmt: skip


@dataclass
class CheapestSettings:
    """Result of :func:`cheapest_settings`."""

    theta0: float
    elements: int
    steps: int
    error_m: float  #: max |tip_x - converged| over [0, T_END]
    wall_median_s: float
    wall_repeats_s: list[float]
    newton_iterations: int
    candidates: list[tuple[int, int, float, float]]  #: (elements, steps, error, median wall)


def time_run(
    theta0: float,
    elements: int,
    steps: int,
    repeats: int = 5,
    spectral_radius: float | None = None,
) -> tuple[float, list[float], dict[str, Any]]:
    """Median solver wall time of ``repeats`` runs after one warm-up run.

    Returns
    -------
    tuple
        Median wall time [s], the individual wall times and the last run.
    """
    run = simulate_exudyn_pendulum(theta0, elements, steps, spectral_radius=spectral_radius)
    walls = []
    for _ in range(repeats):
        run = simulate_exudyn_pendulum(theta0, elements, steps, spectral_radius=spectral_radius)
        walls.append(run["solver_wall_s"])
    return statistics.median(walls), walls, run


def cheapest_settings(
    reference: ConvergedReference,
    tolerance: float = 1e-3,
    element_candidates: Sequence[int] = DEFAULT_ELEMENT_CANDIDATES,
    step_candidates: Sequence[int] = DEFAULT_STEP_CANDIDATES,
    repeats: int = 5,
    spectral_radius: float | None = None,
    log: Callable[[str], None] | None = print,
) -> CheapestSettings:
    """Find the cheapest (elements, steps) within ``tolerance`` of the reference.

    For every number of elements the smallest step count is searched for
    which this and *every larger* candidate step count keep
    ``max |tip_x - tip_x_ref| <= tolerance`` (errors are not monotone in the
    step count because of phase cancellations, so a lucky coarse run is not
    accepted).  The admissible (elements, steps) pairs are then timed (median
    of ``repeats`` after a warm-up) and the fastest is returned.

    Parameters
    ----------
    reference : ConvergedReference
        Output of :func:`converged_reference`.
    tolerance : float, optional
        Admissible tip X error [m] (1 mm).
    element_candidates, step_candidates : sequence of int, optional
        Search grid (step candidates sorted ascending).
    repeats : int, optional
        Number of timed repeats.
    spectral_radius : float or None, optional
        Generalized-alpha spectral radius.
    log : callable or None, optional
        Progress printer.

    Returns
    -------
    CheapestSettings
        The fastest admissible setting and all admissible candidates.
    """
    theta0 = reference.theta0
    step_list = sorted(step_candidates)
    admissible: list[tuple[int, int, float]] = []
    for elements in element_candidates:
        errors: dict[int, float] = {}
        # walk downwards from the finest step count; stop at the first failure
        for steps in reversed(step_list):
            try:
                run = simulate_exudyn_pendulum(
                    theta0, elements, steps, spectral_radius=spectral_radius
                )
                err = max_tip_x_difference(run, reference.run)
            except Exception:  # Exudyn raises SolverError or RuntimeError
                err = math.inf
            if err > tolerance:
                break
            errors[steps] = err
        if log is not None:
            txt = ", ".join(f"{s}:{errors[s]:.2e}" for s in sorted(errors)[:3])
            log(
                f"  elements={elements:3d}: admissible down to steps "
                f"{min(errors) if errors else None} ({txt})"
            )
        if errors:
            steps_min = min(errors)
            admissible.append((elements, steps_min, errors[steps_min]))
    if not admissible:
        raise RuntimeError("no admissible setting in the candidate grid")

    candidates: list[tuple[int, int, float, float]] = []
    best: CheapestSettings | None = None
    for elements, steps, err in admissible:
        median, walls, run = time_run(theta0, elements, steps, repeats, spectral_radius)
        candidates.append((elements, steps, err, median))
        if log is not None:
            log(
                f"  timing elements={elements:3d} steps={steps:6d}: "
                f"error={err:.3e} m median wall={median:.4f} s"
            )
        if best is None or median < best.wall_median_s:
            best = CheapestSettings(
                theta0, elements, steps, err, median, walls,
                run["newton_iterations"], candidates,
            )  # fmt: skip
    assert best is not None
    best.candidates = candidates
    return best


# --------------------------------------------------------------------------
# rigid pendulum sanity check
# --------------------------------------------------------------------------
def rigid_pendulum_angle(theta0: float, times: FloatArray) -> FloatArray:
    """Angle of the rigid pinned rod, ``theta'' = -(3 g / (2 L)) cos(theta)``.

    Parameters
    ----------
    theta0 : float
        Initial angle [rad] (released from rest).
    times : ndarray
        Output times [s], ascending, starting at 0.

    Returns
    -------
    ndarray
        Angle history [rad].
    """
    from scipy.integrate import solve_ivp

    def rhs(_t: float, y: FloatArray) -> list[float]:
        return [y[1], -1.5 * GRAVITY / LENGTH * math.cos(y[0])]

    sol = solve_ivp(
        rhs, (float(times[0]), float(times[-1])), [theta0, 0.0],
        method="DOP853", t_eval=times, rtol=1e-12, atol=1e-12,
    )  # fmt: skip
    return np.asarray(sol.y[0], dtype=float)


def rigid_pendulum_check(
    theta0: float,
    elements: int = 4,
    steps: int = 20000,
    stiffness_factor: float = 1e4,
    relative_tolerance: float = 1e-6,
) -> dict[str, float]:
    """Compare the stiffened Exudyn beam with the rigid pendulum ODE.

    With E multiplied by 1e4 Exudyn's default Newton tolerance (relative
    1e-8) is below the round-off level of the stiff residual and Newton fails
    in the first steps; 1e-6 is used here.

    Parameters
    ----------
    theta0 : float
        Initial angle [rad].
    elements, steps : int, optional
        Exudyn discretisation.
    stiffness_factor : float, optional
        Factor on E (both E*A and E*I).
    relative_tolerance : float, optional
        Newton relative tolerance.

    Returns
    -------
    dict
        ``max_angle_diff_rad`` (chord angle vs. ODE over [0, T_END]),
        ``max_tip_distance_m`` (tip position vs. rigid tip), ``solver_wall_s``.
    """
    run = simulate_exudyn_pendulum(
        theta0,
        elements,
        steps,
        stiffness_factor=stiffness_factor,
        relative_tolerance=relative_tolerance,
    )
    theta = rigid_pendulum_angle(theta0, run["time"])
    rigid_x, rigid_y = LENGTH * np.cos(theta), LENGTH * np.sin(theta)
    return {
        "max_angle_diff_rad": float(np.max(np.abs(run["chord_angle"] - theta))),
        "max_tip_distance_m": float(
            np.max(np.hypot(run["tip_x"] - rigid_x, run["tip_y"] - rigid_y))
        ),
        "solver_wall_s": float(run["solver_wall_s"]),
    }


# --------------------------------------------------------------------------
# command line
# --------------------------------------------------------------------------
def _theta_label(theta0: float) -> str:
    """Readable label of an initial angle."""
    return f"{theta0 / math.pi:+.4f}*pi"


def main(argv: Sequence[str] | None = None) -> int:
    """Run the convergence study, the 1-mm search and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--theta0", type=float, nargs="*", default=list(THETA0_CASES),
        help="initial angles [rad] (default: -5*pi/12 and 0)",
    )  # fmt: skip
    parser.add_argument(
        "--ref-tol", type=float, default=5e-5, help="convergence tolerance on tip X [m]"
    )
    parser.add_argument(
        "--tol", type=float, default=1e-3, help="admissible tip X error of the cheap setting [m]"
    )
    parser.add_argument("--repeats", type=int, default=5, help="timed repeats")
    parser.add_argument(
        "--spectral-radius",
        type=float,
        default=None,
        help="generalized-alpha spectral radius (default: Exudyn's 0.9)",
    )
    parser.add_argument(
        "--skip-rigid", action="store_true", help="skip the rigid-pendulum sanity check"
    )
    parser.add_argument(
        "--quick", action="store_true", help="coarse grid for a smoke test (not for reporting)"
    )
    args = parser.parse_args(argv)

    exu = _exudyn()
    print(f"Exudyn {_exudyn_version(exu)} ({_exudyn_module_name(exu)})")
    kwargs: dict[str, Any] = {}
    if args.quick:
        kwargs = {"start_steps": 500, "max_steps": 16000, "max_elements": 8}

    rows = []
    for theta0 in args.theta0:
        if not args.skip_rigid:
            check = rigid_pendulum_check(theta0, steps=2000 if args.quick else 20000)
            print(
                f"theta0={_theta_label(theta0)} rigid check (E*1e4): "
                f"max chord-angle diff {check['max_angle_diff_rad']:.3e} rad, "
                f"max tip distance {check['max_tip_distance_m']:.3e} m"
            )
        ref = converged_reference(
            theta0, tolerance=1e-3 if args.quick else args.ref_tol,
            spectral_radius=args.spectral_radius, **kwargs,
        )  # fmt: skip
        tip_x_at = np.interp([1.0, 2.0, 3.0, 4.0, 5.0], ref.run["time"], ref.run["tip_x"])
        print(
            f"  reference: elements={ref.elements} steps={ref.steps}; tip_x(t=1..5 s) = "
            + ", ".join(f"{v:.6f}" for v in tip_x_at)
        )
        best = cheapest_settings(
            ref, tolerance=args.tol, repeats=args.repeats,
            spectral_radius=args.spectral_radius,
            element_candidates=(1, 2, 4) if args.quick else DEFAULT_ELEMENT_CANDIDATES,
        )  # fmt: skip
        rows.append(best)

    print()
    print(
        f"{'theta0':>12} {'elements':>8} {'steps':>7} {'max tip_x err [m]':>18} "
        f"{'wall [s] (median)':>18} {'Newton its':>10}"
    )
    for best in rows:
        print(
            f"{_theta_label(best.theta0):>12} {best.elements:8d} {best.steps:7d} "
            f"{best.error_m:18.3e} {best.wall_median_s:18.4f} {best.newton_iterations:10d}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
