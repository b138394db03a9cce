"""The result of a simulation: time series, snapshots and provenance in an xarray Dataset.

:func:`build_result` turns the integrator's :class:`~varbeam.integrate.RawSolution`
into named physical quantities (with units in the attributes) and
:class:`SimulationResult` wraps the Dataset with file writers.
"""

from __future__ import annotations

import json
import time
from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from varbeam.assembly import modes
from varbeam.assembly.system import AssembledSystem
from varbeam.integrate.driver import RawSolution
from varbeam.parts.registry import parts_of
from varbeam.results import recovery
from varbeam.results.files import atomic_write

#: The one atomic writer (:func:`varbeam.results.files.atomic_write`), by its earlier name.
_atomic_write = atomic_write

__all__ = ["TIME_SERIES", "SimulationResult", "build_result", "csv_column", "csv_name"]

#: Time series every result holds, whatever its parts: name -> (unit, description).
#: Each part adds its own (:meth:`~varbeam.parts.part.Part.series`).
TIME_SERIES: dict[str, tuple[str, str]] = {
    "length": ("m", "beam length L(t)"),
    "length_rate": ("m/s", "dL/dt"),
    "energy_kinetic": ("J", "kinetic energy of beam and payload"),
    "energy_strain": ("J", "strain energy of the beam"),
    "energy_gravity": ("J", "gravitational potential energy (zero at the origin)"),
    "power_feed": (
        "W",
        "power entering through the root with the fed material (dE/dt without support, damping)",
    ),
    "power_support": ("W", "power of the support reactions (driven hub, moving trolley)"),
    "constraint_violation": ("m", "distance of the beam root from the pin (|R - R_pin|)"),
    "pin_force_x": ("N", "force of the support on the beam, inertial X"),
    "pin_force_y": ("N", "force of the support on the beam, inertial Y"),
}


@dataclass
class SimulationResult:
    """A simulation's results.

    Attributes
    ----------
    dataset : xarray.Dataset
        Time series over ``time`` (s), snapshots over ``snapshot_time`` and
        ``station``, provenance in ``attrs``.
    """

    dataset: xr.Dataset

    def __getitem__(self, name: str) -> xr.DataArray:
        if name == "mode_frequency" and name not in self.dataset:  # its earlier name
            name = "fixed_interface_frequency"
        return self.dataset[name]

    @property
    def complete(self) -> bool:
        """Whether the run reached its end time."""
        return bool(self.dataset.attrs["complete"])

    @property
    def message(self) -> str:
        return str(self.dataset.attrs["stop_reason"])

    @property
    def wall_time(self) -> float:
        """Wall time of the time loop (s)."""
        return float(self.dataset.attrs["integration_wall_time_s"])

    def time_series_names(self) -> list[str]:
        return [k for k, v in self.dataset.data_vars.items() if v.dims == ("time",)]

    def to_netcdf(self, path: str | Path) -> Path:
        """Write NetCDF-4 (HDF5) atomically: a temporary file is renamed into place."""
        return _atomic_write(Path(path), lambda tmp: self.dataset.to_netcdf(tmp, engine="h5netcdf"))

    def to_csv(self, path: str | Path) -> Path:
        """Write the time series as CSV: column ``time`` then one column per series.

        Each column is headed by its name and its unit, ``time [s]``, ``tip_x [m]``
        (:func:`csv_column`); :func:`csv_name` reads the name back.
        """
        names = self.time_series_names()

        def write(tmp: Path) -> None:
            table = np.column_stack(
                [self.dataset["time"].values] + [self.dataset[n].values for n in names]
            )
            header = [csv_column(n, self.dataset[n].attrs.get("units")) for n in ["time", *names]]
            np.savetxt(
                tmp,
                table,
                delimiter=",",
                header=",".join(header),
                comments="",
                fmt="%.17g",
            )

        return _atomic_write(Path(path), write)


def csv_column(name: str, unit: str | None) -> str:
    """A CSV column's heading: ``"tip_x [m]"``, or the bare name without a unit.

    Parameters
    ----------
    name : str
        The series' name.
    unit : str, optional
        Its ``units`` attribute (``"1"`` for a ratio is kept: ``[1]``).
    """
    return f"{name} [{unit}]" if unit else name


def csv_name(heading: str) -> str:
    """The series' name of a CSV column's heading (:func:`csv_column`): ``"tip_x"``."""
    return heading.split(" [", 1)[0].strip()


def _variable(dims: tuple[str, ...], data: np.ndarray, attrs: dict | None = None) -> xr.Variable:
    """An xarray Variable of a NumPy array, as it is.

    ``fastpath``: the data are plain NumPy arrays already, and xarray's general path asks
    of each whether it is a Dask array, which imports ``dask.array`` (0.4 s, a third of
    the post-processing of a short run) on the first Variable of a process.
    """
    return xr.Variable(dims, np.asarray(data), attrs, fastpath=True)


def _dimension(name: str, values: np.ndarray, attrs: dict | None = None) -> xr.IndexVariable:
    """The coordinate of dimension ``name`` (an index), made from a pandas Index.

    Made from a NumPy array, xarray asks whether the index is a Dask collection, which
    imports ``dask`` (0.1 s) on the first Dataset of a process; a pandas Index is what
    it would have made of it.
    """
    return xr.IndexVariable((name,), pd.Index(np.asarray(values)), attrs, fastpath=True)


def _series(values: np.ndarray, unit: str, description: str) -> xr.Variable:
    return _variable(
        ("time",), np.asarray(values, dtype=float), {"units": unit, "long_name": description}
    )


def series_units(system) -> dict[str, tuple[str, str]]:
    """Name -> (unit, description) of every time series this system's results hold.

    ``system`` needs only its ``model`` (a study names the series before it assembles).
    """
    out = dict(TIME_SERIES)
    for part, item in parts_of(system.model):
        out.update({name: tuple(spec) for name, spec in part.series(item).items()})
    return out


def compute_series(
    system: AssembledSystem,
    t: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    lam: np.ndarray,
    only: Collection[str] | None = None,
) -> dict[str, np.ndarray]:
    """The time series of :func:`series_units` at the samples (one row per time).

    Each sample is post-processed on its own, so series of consecutive chunks can
    be computed separately and concatenated (as the run recorder does). With ``only``
    just those series (and ``length``, ``length_rate``) are computed: the energies and
    the power balance are most of the post-processing cost of a run.
    """
    names = selected_series(system, only)
    if t.size == 0:
        return {name: np.zeros(0) for name in names}

    def wanted(*group: str) -> bool:
        return any(name in names for name in group)

    lengths = np.array([system.length_state(float(s)) for s in t])
    values = {
        "length": lengths[:, 0],
        "length_rate": lengths[:, 1],
        "pin_force_x": -lam[:, 0],
        "pin_force_y": -lam[:, 1],
    }
    if wanted("energy_kinetic", "energy_strain", "energy_gravity"):
        en = recovery.energies(system, t, q, v)
        values.update(
            energy_kinetic=en["kinetic"], energy_strain=en["strain"], energy_gravity=en["gravity"]
        )
    power_terms = [n for n in names if n.startswith("power_")]
    if power_terms:
        power = system.power_series(t, q, v, a, lam)
        for name in power_terms:
            values[name] = power.get(name.removeprefix("power_"), np.zeros(t.size))
    if "constraint_violation" in names:
        # rows of C(t, q): R_x, R_y (m) first
        residual = np.array([system.constraint(float(s), qq) for s, qq in zip(t, q, strict=True)])
        values["constraint_violation"] = np.hypot(residual[:, 0], residual[:, 1])
    for part, item in system.parts:
        own = [name for name in part.series(item) if name in names]
        if own:
            values.update(part.compute_series(item, system, t, q, v, a, lam, own))
    return {name: values[name] for name in names}


def selected_series(
    system: AssembledSystem, only: Collection[str] | None = None
) -> dict[str, tuple[str, str]]:
    """:func:`series_units` restricted to ``only`` (plus the length and its rate).

    Raises
    ------
    ValueError
        If ``only`` names a series this system's results do not hold.
    """
    units = series_units(system)
    if only is None:
        return units
    unknown = sorted(set(only) - set(units))
    if unknown:
        raise ValueError(
            f"series {', '.join(unknown)} not in this model's results; allowed: {', '.join(units)}"
        )
    keep = {"length", "length_rate", *only}
    return {name: spec for name, spec in units.items() if name in keep}


#: Series that carry the elastic vibration's frequencies (averaged on request).
VIBRATING_SERIES = (
    "pin_force_x",
    "pin_force_y",
    "root_moment",
    "root_axial_force",
    "tip_u",
    "tip_w",
    "hub_torque",
)


def interval_averages(
    t: np.ndarray, values: np.ndarray, centres: np.ndarray, interval: float
) -> np.ndarray:
    """Means of ``values(t)`` over [c - interval/2, c + interval/2] for each centre c.

    Trapezoid rule over the samples in each window (the windows' ends must be sample
    times; they are clipped to the samples' range, so the first and the last window
    are halves).
    """
    cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (values[1:] + values[:-1]) * np.diff(t))])
    lo = np.clip(centres - 0.5 * interval, t[0], t[-1])
    hi = np.clip(centres + 0.5 * interval, t[0], t[-1])
    width = hi - lo
    mean = (np.interp(hi, t, cumulative) - np.interp(lo, t, cumulative)) / np.where(
        width > 0.0, width, 1.0
    )
    return np.where(width > 0.0, mean, np.interp(centres, t, values))


def averaged(
    raw: RawSolution, values: dict[str, np.ndarray], centres: np.ndarray, interval: float
) -> tuple[RawSolution, dict[str, np.ndarray]]:
    """The samples at the ``centres`` (s) of a finely sampled run, with the load series
    averaged over the output interval around each (``output.loads = "averaged"``)."""
    import dataclasses

    reached = centres[centres <= raw.time[-1] + 1e-12] if raw.time.size else centres[:0]
    # the nearest sample (the fine grid merged near-equal times, keeping one of them)
    right = np.clip(np.searchsorted(raw.time, reached), 0, max(raw.time.size - 1, 0))
    left = np.clip(right - 1, 0, None)
    closer_left = np.abs(raw.time[left] - reached) < np.abs(raw.time[right] - reached)
    rows = np.where(closer_left, left, right)
    coarse = dataclasses.replace(
        raw, time=raw.time[rows], q=raw.q[rows], v=raw.v[rows], a=raw.a[rows], lam=raw.lam[rows]
    )
    out = {}
    for name, series in values.items():
        if name in VIBRATING_SERIES and raw.time.size > 1:
            out[name] = interval_averages(raw.time, series, reached, interval)
        else:
            out[name] = series[rows]
    return coarse, out


def build_result(
    system: AssembledSystem,
    raw: RawSolution,
    snapshot_times: np.ndarray,
    stations: int = 51,
    attrs: dict | None = None,
    mode_frequencies: tuple[np.ndarray, np.ndarray] | None = None,
    series: dict[str, np.ndarray] | None = None,
    frequency_table: tuple[np.ndarray, np.ndarray] | None = None,
    average: tuple[np.ndarray, float] | None = None,
    only: Collection[str] | None = None,
) -> SimulationResult:
    """Post-process a raw solution into a :class:`SimulationResult`.

    Parameters
    ----------
    system : AssembledSystem
        The system that was integrated.
    raw : RawSolution
        Its samples.
    snapshot_times : ndarray
        Times (s) of the neutral-axis snapshots; only those reached are kept.
    stations : int
        Number of equally spaced stations along the beam for the snapshots.
    attrs : dict, optional
        Provenance attributes to add.
    mode_frequencies : (ndarray, ndarray), optional
        For a reduced model: frequencies at the initial length (rad/s) and their
        length exponents (2 for bending, 1 for axial); the result then holds
        ``fixed_interface_frequency(time, mode) = omega_k (L0 / L)^p_k``.
    series : dict, optional
        The time series of ``raw`` if already computed (:func:`compute_series`).
    frequency_table : (ndarray, ndarray), optional
        The system's own lowest elastic frequencies on a grid of lengths
        (:func:`varbeam.assembly.modes.frequency_table`), interpolated in L into
        ``system_frequency(time, system_mode)``; by default computed over the lengths
        of the samples.
    average : (ndarray, float), optional
        (output times (s), interval (s)): ``raw`` samples the run finely; the result
        keeps the states at the output times and the load series (:data:`VIBRATING_SERIES`)
        as their averages over the interval around each output time.
    only : collection of str, optional
        Keep only these time series (:func:`selected_series`) and no
        ``system_frequency`` (unless a ``frequency_table`` is given).

    The result's attribute ``result_wall_time_s`` is the wall time (s) of this call:
    what post-processing costs beside ``integration_wall_time_s``.
    """
    start = time.perf_counter()
    values = (
        series
        if series is not None
        else compute_series(system, raw.time, raw.q, raw.v, raw.a, raw.lam, only)
    )
    if average is not None:
        raw, values = averaged(raw, values, *average)
    t, q = raw.time, raw.q
    model = system.model
    data: dict[str, xr.Variable] = {
        name: _series(
            values[name],
            unit,
            desc
            + (" (mean over the output interval)" if average and name in VIBRATING_SERIES else ""),
        )
        for name, (unit, desc) in selected_series(system, only).items()
    }

    coords: dict[str, xr.Variable] = {
        "time": _dimension("time", t, {"units": "s", "long_name": "time"})
    }
    if mode_frequencies is not None:
        omega0, exponent = (np.asarray(x, dtype=float) for x in mode_frequencies)
        L0 = model.initial_length
        freq = omega0[None, :] * (L0 / values["length"][:, None]) ** exponent[None, :]
        data["fixed_interface_frequency"] = _variable(
            ("time", "mode"),
            freq if t.size else np.zeros((0, omega0.size)),
            {
                "units": "rad/s",
                "long_name": "frequency of each retained fixed-interface (clamped) mode at "
                "the current L",
            },
        )
        coords["mode"] = _dimension("mode", np.arange(1, omega0.size + 1))
    if frequency_table is None and t.size and only is None:
        lengths = values["length"]
        frequency_table = modes.frequency_table(system, float(lengths.min()), float(lengths.max()))
    if frequency_table is not None:
        count = frequency_table[1].shape[1]
        own = (
            modes.interpolate_frequencies(frequency_table, values["length"])
            if t.size
            else np.zeros((0, count))
        )
        data["system_frequency"] = _variable(
            ("time", "system_mode"),
            own,
            {
                "units": "rad/s",
                "long_name": "the system's own lowest elastic frequencies at the current L "
                "(linearised about rest, interpolated from 25 lengths)",
            },
        )
        coords["system_mode"] = _dimension("system_mode", np.arange(1, count + 1))

    # snapshots of the neutral axis and bending moment
    snaps = [
        float(s) for s in np.asarray(snapshot_times, dtype=float) if t.size and s <= t[-1] + 1e-12
    ]
    xi = np.linspace(0.0, 1.0, stations)
    if snaps:
        idx = [int(np.argmin(np.abs(t - s))) for s in snaps]
        qs = q[idx]
        fields = recovery.beam_fields(system, t[idx], qs, xi)
        shape, moment, deflection = fields["position"], fields["moment"], fields["deflection"]
        snap_len = values["length"][idx]
    else:
        shape = np.zeros((0, stations, 2))
        moment = np.zeros((0, stations))
        deflection = np.zeros((0, stations))
        snap_len = np.zeros(0)
    dims = ("snapshot_time", "station")
    data["shape_x"] = _variable(
        dims, shape[..., 0], {"units": "m", "long_name": "inertial X of the neutral axis"}
    )
    data["shape_y"] = _variable(
        dims, shape[..., 1], {"units": "m", "long_name": "inertial Y of the neutral axis"}
    )
    data["shape_w"] = _variable(
        dims,
        deflection,
        {"units": "m", "long_name": "elastic transverse displacement w, body frame"},
    )
    data["bending_moment"] = _variable(
        dims, moment, {"units": "N m", "long_name": "bending moment EI w_XX along the beam"}
    )
    data["snapshot_length"] = _variable(
        ("snapshot_time",), snap_len, {"units": "m", "long_name": "beam length at the snapshot"}
    )
    coords["snapshot_time"] = _dimension("snapshot_time", np.array(snaps), {"units": "s"})
    coords["station"] = _dimension(
        "station", xi, {"units": "1", "long_name": "mapped position X/L along the beam"}
    )
    data["generalized_coordinates"] = _variable(
        ("time", "coordinate"),
        q,
        {"units": "m or rad", "long_name": "q = [R_x, R_y, theta, elastic..., (phi)]"},
    )
    data["generalized_velocities"] = _variable(
        ("time", "coordinate"), raw.v, {"units": "m/s or rad/s"}
    )
    data["generalized_accelerations"] = _variable(
        ("time", "coordinate"), raw.a, {"units": "m/s^2 or rad/s^2"}
    )
    data["multipliers"] = _variable(
        ("time", "multiplier"),
        raw.lam,
        {"units": "N or N m", "long_name": "lambda: reactions of the support constraints"},
    )

    stats = raw.stats
    base_attrs = {
        "model": system.label,
        "strain": system.model.beam.strain,
        "degrees_of_freedom": int(system.n_coordinates),
        "elastic_coordinates": int(system.n_elastic),
        "integration_wall_time_s": float(raw.wall_time),
        "steps": int(stats.steps),
        "newton_iterations": int(stats.newton_iterations),
        "rejected_steps": int(stats.rejected_steps),
        # a rejected step after a Newton failure is retried with half the step
        "step_halvings": int(stats.newton_failures),
        "smallest_step_s": float(stats.smallest_step) if stats.steps else float("nan"),
        "largest_step_s": float(stats.largest_step) if stats.steps else float("nan"),
        "residual_evaluations": int(raw.residual_evaluations),
        "jacobian_evaluations": int(raw.jacobian_evaluations),
        "complete": int(raw.complete),
        "stop_reason": raw.message,
        "integrator_settings": json.dumps(raw.settings, sort_keys=True),
    }
    base_attrs.update(attrs or {})
    ds = xr.Dataset(data_vars=data, coords=coords, attrs=base_attrs)
    ds.attrs["result_wall_time_s"] = time.perf_counter() - start
    return SimulationResult(ds)
