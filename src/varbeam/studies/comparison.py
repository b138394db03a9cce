"""Full against reduced: the paper's Figure 4 overlays and Table 2, for any scenario.

:func:`compare` runs the full model and one Craig-Bampton model per requested
mode count on the same scenario, and :func:`comparison_table` lays out, per model,
the degrees of freedom, the integration wall time, the time as a percentage of the
full model's (the paper's Table 2 columns) and the largest tip X and theta
differences from the full model.

A run that stopped early is marked (``complete``, ``time_reached_s``), the
differences are taken over the time interval that every run covers, and the
percentage of the full model's time is only given for a run that reached the same
time as the full model (times over different intervals do not compare).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from varbeam.results.files import atomic_write
from varbeam.results.result import SimulationResult
from varbeam.run.simulation import simulate, with_modes
from varbeam.scenario import Scenario

__all__ = [
    "ComparisonRow",
    "common_interval",
    "compare",
    "comparison_table",
    "stopped_label",
    "write_comparison",
]


@dataclass(frozen=True)
class ComparisonRow:
    """One line of the comparison table."""

    model: str
    degrees_of_freedom: int
    wall_time_s: float
    percent_of_full: float
    max_tip_x_difference_m: float
    max_theta_difference_rad: float
    steps: int
    newton_iterations: int
    complete: bool
    time_reached_s: float


def compare(
    scenario: Scenario,
    modes: Sequence[int],
    axial_modes: int = 0,
    progress: Callable[[str, float], None] | None = None,
    repeats: int = 1,
) -> list[tuple[str, SimulationResult]]:
    """Run the full model and a reduced model for each bending-mode count.

    Parameters
    ----------
    scenario : Scenario
        The scenario (its own [reduction] section is ignored).
    modes : sequence of int
        Bending-mode counts of the reduced models.
    axial_modes : int
        Axial modes added to every reduced model.
    progress : callable, optional
        Called with (model label, simulated time in s).
    repeats : int
        Run each model this many times and keep the fastest integration time
        (results are identical; this only steadies the timing).

    Returns
    -------
    list of (label, SimulationResult)
        The full model first.
    """
    variants = [(0, 0)] + [(int(b), int(axial_modes)) for b in modes]
    out = []
    for bending, axial in variants:
        sc = with_modes(scenario, bending, axial)
        label = "full" if bending == axial == 0 else f"cms-{bending}-{axial}"
        best = None
        for _ in range(max(1, repeats)):
            res = simulate(
                sc, progress=(lambda t, lab=label: progress(lab, t)) if progress else None
            )
            if best is None or res.wall_time < best.wall_time:
                best = res
        # the system's own label: it names the static columns of the quadratic strain
        out.append((str(best.dataset.attrs.get("model", label)), best))
    return out


def _time_reached(res: SimulationResult) -> float:
    t = res.dataset["time"].values
    return float(t[-1]) if t.size else 0.0


def common_interval(results: Sequence[tuple[str, SimulationResult]]) -> float:
    """End (s) of the time interval [0, t] that every run covers."""
    return min(_time_reached(res) for _, res in results)


def _max_difference(ds, ref, name: str, t_common: float) -> float:
    """max |ds[name] - ref[name]| over the reference's samples in [0, t_common]."""
    t_ref = ref["time"].values
    keep = t_ref <= t_common * (1.0 + 1e-12)
    if not keep.any() or ds.sizes["time"] == 0:
        return float("nan")
    # the output grids are the same; interpolation only matters at a stop time off the grid
    other = np.interp(t_ref[keep], ds["time"].values, ds[name].values)
    return float(np.max(np.abs(other - ref[name].values[keep])))


def comparison_table(results: Sequence[tuple[str, SimulationResult]]) -> list[ComparisonRow]:
    """Table 2 columns plus accuracy, measured against the first (full) result.

    Differences are taken over :func:`common_interval`; the percentage of the full
    model's time is NaN unless the run reached the same time as the full model.
    """
    _, full = results[0]
    ref = full.dataset
    t_common = common_interval(results)
    rows = []
    for label, res in results:
        ds = res.dataset
        # wall times compare only over the same simulated interval
        t_res, t_full = _time_reached(res), _time_reached(full)
        comparable = abs(t_res - t_full) <= 1e-9 * max(1.0, t_full)
        rows.append(
            ComparisonRow(
                model=label,
                degrees_of_freedom=int(ds.attrs["degrees_of_freedom"]),
                wall_time_s=res.wall_time,
                percent_of_full=(
                    100.0 * res.wall_time / full.wall_time if comparable else float("nan")
                ),
                max_tip_x_difference_m=_max_difference(ds, ref, "tip_x", t_common),
                max_theta_difference_rad=_max_difference(ds, ref, "theta", t_common),
                steps=int(ds.attrs["steps"]),
                newton_iterations=int(ds.attrs["newton_iterations"]),
                complete=res.complete,
                time_reached_s=_time_reached(res),
            )
        )
    return rows


def _percent(r: ComparisonRow) -> str:
    if r.model == "full":
        return "—"
    return "n/a" if np.isnan(r.percent_of_full) else f"{r.percent_of_full:.1f} %"


def _note(rows: Sequence[ComparisonRow], t_end: float | None) -> str:
    t_common = min(r.time_reached_s for r in rows)
    stopped = [r for r in rows if not r.complete]
    note = f"Differences from the full model over t = 0 … {t_common:g} s"
    if not stopped:
        return note + " (the whole run)."
    names = ", ".join(f"{r.model} at t = {r.time_reached_s:g} s" for r in stopped)
    wanted = f" of the requested {t_end:g} s" if t_end else ""
    return (
        f"{note}{wanted}, the interval every run covers. Incomplete (stopped early): {names}. "
        "A percentage of the full model's time is given only for a run that reached the "
        "same time as the full model (n/a otherwise)."
    )


def _markdown(rows: Sequence[ComparisonRow], title: str, t_end: float | None = None) -> str:
    head = (
        "| model | DOF | integration time [s] | percentage of full | max abs tip X diff [m] "
        "| max abs theta diff [rad] | steps | Newton iterations | complete | time reached [s] |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|---|---:|\n"
    )
    body = "".join(
        f"| {r.model} | {r.degrees_of_freedom} | {r.wall_time_s:.4f} | {_percent(r)}"
        f" | {r.max_tip_x_difference_m:.3e} | {r.max_theta_difference_rad:.3e} | {r.steps} "
        f"| {r.newton_iterations} | {'yes' if r.complete else '**no**'} "
        f"| {r.time_reached_s:g} |\n"
        for r in rows
    )
    return f"### {title}\n\n{head}{body}\n{_note(rows, t_end)}\n"


def stopped_label(label: str, res: SimulationResult) -> str:
    """A model's label, with "(stopped at t = ... s)" when its run is incomplete."""
    return label if res.complete else f"{label} (stopped at t = {_time_reached(res):.4g} s)"


def write_comparison(
    results: Sequence[tuple[str, SimulationResult]], directory: str | Path, name: str
) -> list[Path]:
    """Write ``<name>_compare.md`` and ``<name>_compare.csv`` (Table 2); the Fig. 4
    overlay is the presentation's (:func:`varbeam.presentation.plotting.comparison_figure`)."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    rows = comparison_table(results)
    t_end = results[0][1].dataset.attrs.get("t_end_requested_s")
    md = directory / f"{name}_compare.md"
    text = _markdown(rows, f"{name}: full against reduced", float(t_end) if t_end else None)
    atomic_write(md, lambda tmp: tmp.write_text(text, encoding="utf-8"))
    csv = directory / f"{name}_compare.csv"
    fields = list(ComparisonRow.__dataclass_fields__)
    lines = [",".join(fields)] + [",".join(str(getattr(r, f)) for f in fields) for r in rows]
    atomic_write(csv, lambda tmp: tmp.write_text("\n".join(lines) + "\n", encoding="utf-8"))
    return [md, csv]
