"""Case ``tolerance``: ``solver.tolerance`` against the cheapest fixed settings, for the
seed cases and the horizontal release (paid out, retracted). Adaptive steps, which
choose the step but not the mesh, have their own case (:mod:`benchmarks.adaptive`).

Error measure (the tolerance's own): max over the run of the tip position error and
of the theta error times L_max, against a converged reference, the full model with
n = 160 at h = 7.8125e-6 s (theta, the root tangent's angle, converges in the mesh
more slowly than the tip: n = 40 is 8e-5 rad off on the retracted pendulum; n = 80
at h = 1.5625e-5 s left bounds of 1.6e-5 to 1.1e-4 m, too close to judge 1e-4 m).
The reference's own error is bounded by its differences from h = 1.5625e-5 s (same
mesh) and from n = 80 (same step); the bound is printed, and a tolerance is only
judged where it is at least 3 times that bound.

For each tolerance:

* :func:`varbeam.accuracy.simulate_to_tolerance`: wall time of the whole call (pilot,
  companions, sized runs), the estimate it reports and the error achieved;
* the cheapest fixed settings reaching the same error, searched over
  h = 4e-3 s / 2^k (k = 0..7) and n = 5, 10, 20, 40 in the same run. Every run is
  timed as one whole :func:`varbeam.simulate` call, like the tolerance run.

* the cheapest *converged* fixed settings: those a convergence study by hand would
  pick, the cheapest setting whose error and that of every finer setting of the
  search (smaller step, more elements) are within the tolerance. The cheapest
  settings reaching the same error can be a lucky one where the step's and the
  mesh's errors cancel (on the seed pendulum n = 10 at h = 2.5e-4 s is 8e-5 m off,
  its neighbours 2.3e-4 to 4.3e-4 m), which no choice made before the run can find.

Targets (issue 13): the tolerance run within 2x of the cheapest fixed settings' time
and the achieved error within the tolerance on every case.
"""

from __future__ import annotations

import itertools
import time
import warnings

from varbeam import modified
from varbeam.accuracy import _difference, simulate_to_tolerance
from varbeam.scenario import load_scenario
from varbeam.simulation import simulate

from .common import Context, fmt_m, fmt_s, log, print_table

CASE = "tolerance"
CASES = {
    "spaghetti": ("spaghetti", {}),
    "reverse-spaghetti": ("reverse-spaghetti", {}),
    "horizontal, paid out": ("spaghetti", {"initial.theta": 0.0}),
    "horizontal, retracted": ("reverse-spaghetti", {"initial.theta": 0.0}),
}
TOLERANCES = (1e-3, 1e-4)
QUICK_TOLERANCES = (1e-3,)
STEPS = tuple(4e-3 / 2**k for k in range(8))
QUICK_STEPS = tuple(4e-3 / 2**k for k in range(4))
ELEMENTS = (5, 10, 20, 40)
QUICK_ELEMENTS = (5, 10)
REFERENCE = (160, 7.8125e-6)
QUICK_REFERENCE = (20, 6.25e-5)
#: The series the error measure needs (lean runs for the references and the search).
SERIES = ("tip_x", "tip_y", "theta")


def cheapest(fixed: list[tuple], error: float) -> tuple | None:
    """The fastest of the fixed runs ``(wall, error, ...)`` within ``error``, or None."""
    reaching = [f for f in fixed if f[1] <= error]
    return min(reaching) if reaching else None


def cheapest_converged(fixed: list[tuple], tol: float) -> tuple | None:
    """The fastest fixed run ``(wall, error, h, n)`` that a convergence study by hand
    would pick: it and every finer setting of the search (h' <= h and n' >= n) are
    within ``tol``. Unlike :func:`cheapest` it cannot land on a setting where the
    step's and the mesh's errors happen to cancel."""
    settled = [
        f
        for f in fixed
        if all(g[1] <= tol for g in fixed if g[2] <= f[2] * (1 + 1e-9) and g[3] >= f[3])
    ]
    return min(settled) if settled else None


def _error(result, reference, longest: float) -> float:
    return max(
        _difference(result, reference, "tip_position"),
        _difference(result, reference, "theta") * longest,
    )


def _timed(scenario, **kwargs):
    start = time.perf_counter()
    result = simulate(scenario, **kwargs)
    return result, time.perf_counter() - start


def run(ctx: Context) -> None:
    """Tolerance and adaptive runs against the cheapest fixed settings."""
    rows, ref_rows = [], []
    warnings.simplefilter("ignore")
    n_ref, h_ref = QUICK_REFERENCE if ctx.quick else REFERENCE
    for label, (base, changes) in CASES.items():
        sc = modified(load_scenario(base), {**changes, "output.snapshots": []})
        longest = max(sc.beam.length, sc.beam.length + sc.length_profile.rate * sc.solver.t_end)
        log(f"tolerance: {label}, reference n = {n_ref}, h = {h_ref:g} s and its checks")
        reference = simulate(
            modified(sc, {"mesh.elements": n_ref, "solver.step": h_ref}), series=SERIES
        )
        check_h = simulate(
            modified(sc, {"mesh.elements": n_ref, "solver.step": 2 * h_ref}), series=SERIES
        )
        check_n = simulate(
            modified(sc, {"mesh.elements": n_ref // 2, "solver.step": h_ref}), series=SERIES
        )
        bound = max(_error(check_h, reference, longest), _error(check_n, reference, longest))
        ref_rows.append((label, f"n {n_ref}, h {h_ref:g}", fmt_m(bound)))
        ctx.add(CASE, label, "reference", n_ref, reference.wall_time, None, bound, part="reference")
        log(f"tolerance: {label}, search over fixed settings")
        fixed = []
        steps, elements = (QUICK_STEPS, QUICK_ELEMENTS) if ctx.quick else (STEPS, ELEMENTS)
        for h, n in itertools.product(steps, elements):
            res, wall = _timed(modified(sc, {"mesh.elements": n, "solver.step": h}))
            fixed.append((wall, _error(res, reference, longest), h, n))

        for tol in QUICK_TOLERANCES if ctx.quick else TOLERANCES:
            judged = tol >= 3.0 * bound
            log(f"tolerance: {label}, {tol:g} m")
            start = time.perf_counter()
            result, report = simulate_to_tolerance(modified(sc, {"solver.tolerance": tol}))
            wall = time.perf_counter() - start
            achieved = _error(result, reference, longest)
            estimate = report.rounds[-1]["estimate"]
            best = cheapest(fixed, achieved)
            ratio = wall / best[0] if best else None
            settled = cheapest_converged(fixed, tol)
            ratio_settled = wall / settled[0] if settled else None
            last = report.rounds[-1]
            chosen = f"h {last['step']:.3g}, n {last['elements']} ({report.runs} runs)"
            ctx.add(
                CASE,
                label,
                "full",
                last["elements"],
                wall,
                None,
                achieved,
                part="tolerance",
                tolerance_m=tol,
                estimate_m=estimate,
                runs=report.runs,
                step_s=last["step"],
                met=report.met,
                cheapest_fixed=None if best is None else best[2:],
                cheapest_fixed_wall_s=None if best is None else best[0],
                converged_fixed=None if settled is None else settled[2:],
                converged_fixed_wall_s=None if settled is None else settled[0],
            )
            rows.append(
                (
                    label,
                    f"{tol:g}",
                    "tolerance",
                    chosen,
                    fmt_m(estimate),
                    fmt_m(achieved),
                    fmt_s(wall),
                    "-" if best is None else f"h {best[2]:.3g}, n {best[3]}",
                    "-" if best is None else fmt_s(best[0]),
                    "-" if ratio is None else f"{ratio:.1f}",
                    "-" if settled is None else f"h {settled[2]:.3g}, n {settled[3]}",
                    "-" if settled is None else fmt_s(settled[0]),
                    "-" if ratio_settled is None else f"{ratio_settled:.1f}",
                )
            )
            if judged:
                ctx.target(f"tolerance: {label}, {tol:g} m achieved", achieved, tol, "m")
                ctx.target(
                    f"tolerance: {label}, {tol:g} m cost / cheapest fixed",
                    ratio if ratio is not None else float("inf"),
                    2.0,
                    "x",
                )
    print_table(
        "tolerance: the converged references and the bound on their own error",
        ("case", "reference", "error bound"),
        ref_rows,
    )
    print_table(
        "tolerance: solver.tolerance (all runs) against the cheapest fixed "
        "settings reaching the same error (error = max(tip position, theta x L_max); whole "
        "simulate() calls timed)",
        (
            "case",
            "tol [m]",
            "mode",
            "chosen",
            "estimate",
            "achieved",
            "wall",
            "cheapest fixed",
            "its wall",
            "ratio",
            "converged fixed",
            "its wall",
            "ratio",
        ),
        rows,
    )
