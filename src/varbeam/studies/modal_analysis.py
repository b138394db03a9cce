"""The modal survey: natural frequencies and mode shapes of a scenario against length
and hub rate (what ``varbeam modes`` computes), a study of the one linearisation.

Each grid point (length L, hub rate Omega) of each model (the full one and, if asked, a
Craig-Bampton one) is :func:`varbeam.assembly.modes.linearise` of the scenario's
assembled system about its static equilibrium (``state = "static"``), with the mode
shapes: the same held form, equilibrium, coarsening rule and eigensolver as the step
checks, the tolerance sizing and the results' ``system_frequency`` (which linearise
about the straight beam). Every frequency therefore comes from the system's own kernels,
its shape integrals, reduction basis, support, payload and mesh; nothing here writes an
equation of motion again. What this module adds: the grid, the kind of each mode
(pendulum, bending, axial), its shape at stations along the beam scaled to a unit
peak, the comparison of a reduced model with the full one, and the steps a period of
the scenario's fixed step; the table (:meth:`ModalSurvey.table`) and the CSV
(:meth:`ModalSurvey.to_csv`). The figures are :mod:`varbeam.presentation.plotting.modes`, the
command line :mod:`varbeam.presentation.cli.modes`.

Gravity is left out at a non-zero hub rate: turning in the frame, it is a periodic
load, not part of a steady state. A full mesh finer than
:data:`varbeam.assembly.modes.MAX_DENSE_ELEMENTS` is analysed on that many elements
(dense Jacobians; the lowest modes agree to 1e-7).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

import numpy as np

from varbeam.assembly.modes import MAX_DENSE_ELEMENTS, NoEquilibrium, linearise
from varbeam.assembly.system import AssembledSystem
from varbeam.results.files import atomic_write
from varbeam.run.simulation import (
    ELASTIC_STEPS,
    PENDULUM_STEPS,
    build_system,
    run_length_range,
    with_modes,
)
from varbeam.scenario import Scenario, ScenarioError

__all__ = [
    "STATIONS",
    "Branches",
    "ModalSurvey",
    "Modes",
    "modal_assurance",
    "modal_survey",
    "natural_modes",
    "track_modes",
]

#: Stations along the beam at which the mode shapes are evaluated.
STATIONS = 51


@dataclass(frozen=True)
class Modes:
    """The lowest natural modes of one held system.

    Attributes
    ----------
    label : str
        The discretisation: ``full`` or the reduction's ``cms-B-A[+S]``.
    length : float
        L (m).
    hub_rate : float
        Omega (rad/s), 0 at rest.
    omega : ndarray, shape (k,)
        Natural frequencies (rad/s), lowest first: the ``rigid`` pendulum modes (one per
        free frame or payload angle), then the elastic ones.
    kinds : tuple of str
        Per mode: ``pendulum``, ``bending`` or ``axial`` (the larger of the transverse
        and the axial displacement).
    xi : ndarray, shape (p,)
        Mapped stations X / L in [0, 1].
    shapes : ndarray, shape (k, p, 2)
        Per mode, the displacement (u, w) in the frame at the stations, the rigid rotation
        of a free frame included (w + L xi dtheta), scaled to a peak of 1 with a positive
        tip value of the larger component (dimensionless).
    rigid : int
        Number of pendulum modes.
    unstable : int
        Directions of negative stiffness or growing motion (reported as frequency 0).
    """

    label: str
    length: float
    hub_rate: float
    omega: np.ndarray
    kinds: tuple[str, ...]
    xi: np.ndarray
    shapes: np.ndarray
    rigid: int
    unstable: int = 0

    @property
    def hertz(self) -> np.ndarray:
        """Frequencies in Hz (omega / 2 pi)."""
        return self.omega / (2.0 * math.pi)

    @property
    def elastic(self) -> np.ndarray:
        """The elastic frequencies (rad/s), lowest first."""
        return self.omega[self.rigid :]


def natural_modes(
    system: AssembledSystem,
    length: float,
    hub_rate: float = 0.0,
    stations: int = STATIONS,
) -> Modes:
    """The natural modes of ``system`` held at ``length`` (m) and ``hub_rate`` (rad/s).

    Parameters
    ----------
    system : AssembledSystem
        The scenario's system (full or reduced), linearised about its static
        equilibrium by :func:`varbeam.assembly.modes.linearise`.
    length : float
        L (m), > 0.
    hub_rate : float
        Omega (rad/s) of the hub (0: at rest; not zero only with a hub).
    stations : int
        Points along the beam for the shapes.

    Returns
    -------
    Modes
        All the modes of the free coordinates, lowest first.

    Raises
    ------
    ScenarioError
        No static equilibrium at that length and rate.
    """
    try:
        lin = linearise(system, length, hub_rate, "static", shapes=True)
    except NoEquilibrium as exc:
        raise ScenarioError(
            f"no static equilibrium of the beam at L = {length:g} m, hub rate {hub_rate:g} rad/s "
            f"({exc})"
        ) from None
    xi = np.linspace(0.0, 1.0, stations)
    u, w = lin.displacements(xi)
    shapes = np.stack([u, w], axis=-1)
    kinds = []
    for k in range(shapes.shape[0]):
        big_u, big_w = np.max(np.abs(u[k])), np.max(np.abs(w[k]))
        kinds.append("pendulum" if k < lin.rigid else ("axial" if big_u > big_w else "bending"))
        peak = max(big_u, big_w)
        if peak > 0.0:
            main = u[k] if big_u > big_w else w[k]
            sign = 1.0 if main[-1] >= 0.0 else -1.0
            shapes[k] *= sign / peak
    return Modes(
        system.label,
        float(length),
        float(hub_rate),
        lin.omega,
        tuple(kinds),
        xi,
        shapes,
        lin.rigid,
        lin.unstable,
    )


def _same_kind(modes: Modes, kind: str, rank: int) -> float | None:
    """The frequency (rad/s) of the ``rank``-th (0-based) mode of ``kind``, None if absent."""
    found = [w for w, k in zip(modes.omega, modes.kinds, strict=True) if k == kind]
    return float(found[rank]) if rank < len(found) and found[rank] > 0.0 else None


def modal_assurance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The modal assurance criterion between two sets of shapes at the same stations.

    MAC_ij = (a_i . b_j)^2 / ((a_i . a_i)(b_j . b_j)), the (u, w) displacements at the
    stations stacked into one vector per mode: 1 for shapes that are multiples of each
    other, 0 for orthogonal ones. Equally spaced stations of a uniform beam weigh the
    beam's mass evenly, so this is the mass-weighted MAC without the payload's share.

    Parameters
    ----------
    a, b : ndarray, shape (m, p, 2) and (n, p, 2)
        Mode shapes (:attr:`Modes.shapes`), at the same mapped stations.

    Returns
    -------
    ndarray, shape (m, n)
    """
    x = np.reshape(a, (len(a), -1))
    y = np.reshape(b, (len(b), -1))
    scale = np.outer(np.sum(x * x, axis=1), np.sum(y * y, axis=1))
    return np.where(scale > 0.0, (x @ y.T) ** 2 / np.where(scale > 0.0, scale, 1.0), 0.0)


def track_modes(series: Sequence[Modes]) -> np.ndarray:
    """Follow each mode along a path of grid points by its shape (MAC).

    From each point to the next, the modes are paired one to one so that the sum of
    their :func:`modal_assurance` is largest (SciPy's ``linear_sum_assignment``): a
    mode keeps its branch where frequencies cross (an axial and a bending mode of a
    hanging wire), where sorting by frequency would swap them.

    Parameters
    ----------
    series : sequence of Modes
        The modes at consecutive points of the path (lengths, or hub rates).

    Returns
    -------
    ndarray of int, shape (points, modes)
        ``index[i, b]``: the position at point i (in :attr:`Modes.omega`) of the mode of
        branch b; branch b is mode b + 1 at the first point.
    """
    from scipy.optimize import linear_sum_assignment

    count = min(m.omega.size for m in series)
    index = np.zeros((len(series), count), dtype=int)
    index[0] = np.arange(count)
    for i in range(1, len(series)):
        before = series[i - 1].shapes[index[i - 1]]
        mac = modal_assurance(before, series[i].shapes[:count])
        rows, cols = linear_sum_assignment(mac, maximize=True)
        index[i, rows] = cols
    return index


@dataclass(frozen=True)
class Branches:
    """The modes of one model followed along lengths (or hub rates) by their shapes.

    Attributes
    ----------
    omega : ndarray, shape (points, branches)
        Frequency (rad/s) of each branch at each point.
    kinds : list of tuple of str
        Per branch, its kind at each point (``pendulum``, ``bending``, ``axial``).
    number : ndarray of int, shape (points, branches)
        The branch's mode number (1-based, by frequency) at each point.
    shown : list of int
        The branches among the survey's lowest ``count`` modes at some point: those
        the figures draw.
    """

    omega: np.ndarray
    kinds: list[tuple[str, ...]]
    number: np.ndarray
    shown: list[int]

    def kind(self, branch: int) -> str:
        """The branch's kind at the first point (the figures' legends)."""
        return self.kinds[branch][0]


@dataclass
class ModalSurvey:
    """The modes of a scenario's full and reduced models over lengths and hub rates.

    Attributes
    ----------
    name : str
        The scenario's name.
    lengths : ndarray
        L (m) of the grid.
    hub_rates : ndarray
        Omega (rad/s) of the grid.
    models : dict
        Label (``full``, ``cms-...``) -> modes, a list over the grid, lengths outer, rates
        inner (``models[label][i * len(hub_rates) + j]``).
    step : float or None
        The scenario's fixed step (s); None with adaptive steps or Radau.
    count : int
        Modes per model shown in the table.
    notes : list of str
        What the analysis changed from the scenario (gravity dropped, a coarser mesh).
    """

    name: str
    lengths: np.ndarray
    hub_rates: np.ndarray
    models: dict[str, list[Modes]]
    step: float | None
    count: int = 4
    notes: list[str] = field(default_factory=list)

    #: Steps a period an elastic mode needs not to be damped by the fixed step (the
    #: step checks' limit).
    elastic_steps: ClassVar[int] = ELASTIC_STEPS

    @property
    def resolved_limit(self) -> float | None:
        """The highest frequency (rad/s) the fixed step resolves as an elastic mode,
        2 pi / (elastic_steps h); None without a fixed step."""
        if self.step is None:
            return None
        return 2.0 * math.pi / (self.elastic_steps * self.step)

    @property
    def labels(self) -> list[str]:
        """The models' labels, the full model first."""
        return list(self.models)

    def at(self, label: str, i: int, j: int = 0) -> Modes:
        """The modes of model ``label`` at length index ``i`` and rate index ``j``."""
        return self.models[label][i * self.hub_rates.size + j]

    def branches(
        self, label: str, rate_index: int | None = 0, length_index: int | None = None
    ) -> Branches:
        """The modes of model ``label`` tracked by their shapes (:func:`track_modes`).

        Along the lengths at hub rate ``rate_index`` (the default), or, with
        ``length_index`` (and ``rate_index=None``), along the hub rates at that length
        (a Campbell diagram).
        """
        if length_index is not None:
            series = [self.at(label, length_index, j) for j in range(self.hub_rates.size)]
        else:
            series = [self.at(label, i, rate_index or 0) for i in range(self.lengths.size)]
        index = track_modes(series)
        points, count = index.shape
        omega = np.array([series[i].omega[index[i]] for i in range(points)])
        kinds = [tuple(series[i].kinds[index[i, b]] for i in range(points)) for b in range(count)]
        shown = [b for b in range(count) if np.any(index[:, b] < self.count)]
        return Branches(omega, kinds, index + 1, shown)

    def _branch_numbers(self, label: str) -> dict[tuple[int, int, int], int]:
        """(length index, rate index, mode index) -> branch number (1-based): tracked along
        the lengths at each rate, or along the rates when there is one length."""
        out = {}
        if self.lengths.size > 1 or self.hub_rates.size == 1:
            for j in range(self.hub_rates.size):
                found = self.branches(label, rate_index=j)
                for b in range(found.number.shape[1]):
                    for i in range(self.lengths.size):
                        out[(i, j, int(found.number[i, b]) - 1)] = b + 1
        else:
            found = self.branches(label, rate_index=None, length_index=0)
            for b in range(found.number.shape[1]):
                for j in range(self.hub_rates.size):
                    out[(0, j, int(found.number[j, b]) - 1)] = b + 1
        return out

    def rows(self) -> list[dict[str, object]]:
        """One row per model, grid point and mode (the table and the CSV).

        Keys: ``model``, ``length_m``, ``hub_rate_rad_s``, ``mode`` (1-based), ``kind``,
        ``omega_rad_s``, ``frequency_hz``, ``steps_per_period`` (with a fixed step, else
        None), ``resolved`` (True when the step gives at least 20 steps a period of a
        pendulum mode, 4 of an elastic one: the limits of the step checks; None without a
        fixed step), ``ratio_to_full`` (reduced models: omega / the full model's omega of
        the mode of the same kind and rank, e.g. the second bending mode; else None),
        ``unstable`` (a direction of negative stiffness or growing motion, shown as
        frequency 0: the linear strain's hanging beam, a hub beyond the first bending
        frequency), ``branch`` (the mode followed by its shape from the first length,
        :meth:`branches`: the number it has there; along the hub rates when there is
        one length).
        """
        out: list[dict[str, object]] = []
        full = self.models.get("full")
        rates = self.hub_rates.size
        for label, series in self.models.items():
            numbers = self._branch_numbers(label)
            for k, modes in enumerate(series):
                for m in range(min(self.count, modes.omega.size)):
                    w = float(modes.omega[m])
                    kind = modes.kinds[m]
                    steps = resolved = None
                    if self.step is not None and w > 0.0:
                        steps = 2.0 * math.pi / (w * self.step)
                        needed = PENDULUM_STEPS if kind == "pendulum" else ELASTIC_STEPS
                        resolved = bool(steps >= needed)
                    ratio = None
                    if label != "full" and full is not None:
                        ref = _same_kind(full[k], kind, modes.kinds[:m].count(kind))
                        ratio = w / ref if ref else None
                    out.append(
                        {
                            "model": label,
                            "length_m": modes.length,
                            "hub_rate_rad_s": modes.hub_rate,
                            "mode": m + 1,
                            "kind": kind,
                            "omega_rad_s": w,
                            "frequency_hz": w / (2.0 * math.pi),
                            "steps_per_period": steps,
                            "resolved": resolved,
                            "ratio_to_full": ratio,
                            "unstable": m < modes.unstable,
                            "branch": numbers.get((k // rates, k % rates, m)),
                        }
                    )
        return out

    def to_csv(self, path: str | Path) -> Path:
        """Write :meth:`rows` as CSV (empty cells for None) and return the path."""
        rows = self.rows()

        def write(tmp: Path) -> None:
            with tmp.open("w", newline="", encoding="utf-8") as fh:
                writer = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else ["model"])
                writer.writeheader()
                for row in rows:
                    writer.writerow({k: ("" if v is None else v) for k, v in row.items()})

        return atomic_write(Path(path), write)

    def table(self):
        """The rows as a :class:`rich.table.Table`."""
        from rich.table import Table

        step = f"h = {self.step:g} s" if self.step is not None else "no fixed step"
        table = Table(title=f"{self.name}: natural frequencies ({step})", title_justify="left")
        spinning = bool(np.any(self.hub_rates != 0.0))
        columns = ["model", "L (m)"] + (["Ω (rad/s)"] if spinning else [])
        tracked = self.lengths.size * self.hub_rates.size > 1
        columns += ["mode"] + (["branch"] if tracked else [])
        columns += ["kind", "ω (rad/s)", "f (Hz)", "steps/period", "step resolves"]
        columns += ["vs full"] if len(self.models) > 1 else []
        for name in columns:
            table.add_column(name, justify="left" if name in ("model", "kind") else "right")
        for row in self.rows():
            steps = row["steps_per_period"]
            resolved = row["resolved"]
            cells = [str(row["model"]), f"{row['length_m']:.4g}"]
            cells += [f"{row['hub_rate_rad_s']:.4g}"] if spinning else []
            cells += [str(row["mode"])] + ([str(row["branch"])] if tracked else [])
            cells += [
                str(row["kind"]),
                "unstable" if row["unstable"] else f"{row['omega_rad_s']:.5g}",
                f"{row['frequency_hz']:.5g}",
                "—" if steps is None else f"{steps:.3g}",
                "—" if resolved is None else ("yes" if resolved else "no (damped)"),
            ]
            if len(self.models) > 1:
                ratio = row["ratio_to_full"]
                cells.append("" if ratio is None else f"{100.0 * (ratio - 1.0):+.3g} %")
            table.add_row(*cells)
        return table


def modal_survey(
    scenario: Scenario,
    lengths: Sequence[float] | None = None,
    hub_rates: Sequence[float] | None = None,
    modes: tuple[int, int] | None = None,
    count: int = 4,
    stations: int = STATIONS,
) -> ModalSurvey:
    """The natural modes of a scenario's full and reduced models.

    Parameters
    ----------
    scenario : Scenario
        The scenario (its beam, support, payload, mesh, reduction and step).
    lengths : sequence of float, optional
        L (m); by default the shortest and the longest length of the run (the lengths
        the step checks use; one when the length is constant).
    hub_rates : sequence of float, optional
        Omega (rad/s), a Campbell diagram; by default 0 (at rest). Needs a hub.
    modes : (int, int), optional
        (bending, axial) modes of the Craig-Bampton model to compare with the full one;
        (0, 0): the full model only. By default the scenario's own reduction, if it has
        one.
    count : int
        Modes per model in the table (>= 1).
    stations : int
        Points along the beam for the mode shapes.

    Returns
    -------
    ModalSurvey

    Raises
    ------
    ValueError
        A bad length, rate or count (one line naming the option).
    ScenarioError
        A reduction the mesh cannot give, or no static equilibrium.
    """
    if count < 1:
        raise ValueError(f"--count must be >= 1, got {count}")
    model = scenario.to_model()
    if lengths is None:
        t_min = model.length_limit_time(scenario.solver.t_end)
        t_run = scenario.solver.t_end if t_min is None else t_min
        shortest, longest = run_length_range(model, t_run)
        same = math.isclose(shortest, longest, rel_tol=1e-12)
        lengths = [shortest] if same else [shortest, longest]
    lengths = np.asarray(lengths, dtype=float)
    if lengths.size == 0 or not np.all(np.isfinite(lengths) & (lengths > 0.0)):
        raise ValueError(f"--lengths must be finite and > 0 m, got {lengths.tolist()}")
    rates = np.asarray([0.0] if hub_rates is None else hub_rates, dtype=float)
    if rates.size == 0 or not np.all(np.isfinite(rates)):
        raise ValueError(f"--hub-rate must be finite (rad/s), got {rates.tolist()}")
    if np.any(rates != 0.0) and "frame.theta" not in model.support.prescribed():
        raise ValueError(
            f"--hub-rate needs a hub support (support.kind = 'hub', or a trolley with "
            f"[support.angle]); '{scenario.name}' has a {model.support.kind}, whose angle is free"
        )
    variants = {"full": with_modes(scenario, 0, 0)}
    if modes is not None:
        if modes != (0, 0):
            variants["reduced"] = with_modes(scenario, *modes)
    elif scenario.reduction.method != "none":
        variants["reduced"] = scenario
    systems: dict[str, AssembledSystem] = {}
    for key, variant in variants.items():
        system = build_system(variant).system
        systems[system.label if key == "reduced" else "full"] = system
    notes = []
    if np.any(rates != 0.0) and any(g != 0.0 for g in model.gravity):
        notes.append(
            "gravity is left out at non-zero hub rates (it turns in the spinning frame: a "
            "periodic load, not part of a steady state)"
        )
    if model.elements > MAX_DENSE_ELEMENTS:
        notes.append(
            f"the full model is analysed on {MAX_DENSE_ELEMENTS} elements, not "
            f"{model.elements} (dense Jacobians; its lowest modes agree to 1e-7)"
        )
    found = {
        label: [natural_modes(system, float(L), float(r), stations) for L in lengths for r in rates]
        for label, system in systems.items()
    }
    s = scenario.solver
    fixed = s.method == "generalized-alpha" and not s.adaptive
    return ModalSurvey(
        scenario.name or "scenario", lengths, rates, found, s.step if fixed else None, count, notes
    )
