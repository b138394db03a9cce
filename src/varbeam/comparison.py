"""Full against reduced: the paper's Figure 4 overlays and Table 2, for any scenario.

:func:`compare` runs the full model and one Craig-Bampton model per requested
mode count on the same scenario, and :func:`comparison_table` lays out, per model,
the degrees of freedom, the integration wall time, the time as a percentage of the
full model's (the paper's Table 2 columns) and the largest tip X and theta
differences from the full model over the run.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .results.result import SimulationResult
from .scenario import Scenario
from .simulation import simulate, with_modes

__all__ = ["ComparisonRow", "compare", "comparison_table", "write_comparison"]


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
        out.append((label, best))
    return out


def comparison_table(results: Sequence[tuple[str, SimulationResult]]) -> list[ComparisonRow]:
    """Table 2 columns plus accuracy, measured against the first (full) result."""
    _, full = results[0]
    ref = full.dataset
    rows = []
    for label, res in results:
        ds = res.dataset
        n = min(ds.sizes["time"], ref.sizes["time"])
        dx = np.abs(ds["tip_x"].values[:n] - ref["tip_x"].values[:n])
        dth = np.abs(ds["theta"].values[:n] - ref["theta"].values[:n])
        rows.append(
            ComparisonRow(
                model=label,
                degrees_of_freedom=int(ds.attrs["degrees_of_freedom"]),
                wall_time_s=res.wall_time,
                percent_of_full=100.0 * res.wall_time / full.wall_time,
                max_tip_x_difference_m=float(dx.max()) if n else float("nan"),
                max_theta_difference_rad=float(dth.max()) if n else float("nan"),
                steps=int(ds.attrs["steps"]),
                newton_iterations=int(ds.attrs["newton_iterations"]),
                complete=res.complete,
            )
        )
    return rows


def _markdown(rows: Sequence[ComparisonRow], title: str) -> str:
    head = (
        "| model | DOF | integration time [s] | percentage of full | max abs tip X diff [m] "
        "| max abs theta diff [rad] | steps | Newton iterations |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|\n"
    )
    body = "".join(
        f"| {r.model} | {r.degrees_of_freedom} | {r.wall_time_s:.4f} | "
        + ("—" if r.model == "full" else f"{r.percent_of_full:.1f} %")
        + f" | {r.max_tip_x_difference_m:.3e} | {r.max_theta_difference_rad:.3e} | {r.steps} "
        f"| {r.newton_iterations} |\n"
        for r in rows
    )
    return f"### {title}\n\n{head}{body}"


def write_comparison(
    results: Sequence[tuple[str, SimulationResult]], directory: str | Path, name: str
) -> list[Path]:
    """Write ``<name>_compare.png`` (Fig. 4 overlay), ``<name>_compare.md`` and ``.csv``."""
    from .plotting import plot_tip_and_rotation

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    rows = comparison_table(results)
    md = directory / f"{name}_compare.md"
    md.write_text(_markdown(rows, f"{name}: full against reduced"), encoding="utf-8")
    csv = directory / f"{name}_compare.csv"
    fields = list(ComparisonRow.__dataclass_fields__)
    lines = [",".join(fields)] + [",".join(str(getattr(r, f)) for f in fields) for r in rows]
    csv.write_text("\n".join(lines) + "\n", encoding="utf-8")
    png = plot_tip_and_rotation(
        results, directory / f"{name}_compare.png", title=f"{name}: full against reduced"
    )
    return [png, md, csv]
