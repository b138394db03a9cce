"""The study's dataset on disk: a Zarr store filled batch by batch (region writes).

Layout: one dimension per varied parameter (or zip group), or ``case`` for
samples; each batch of cases is one chunk of every variable, so that a batch's
region write touches its own chunk files only (each written atomically by Zarr:
a temporary file renamed into place). Per case: the outputs, ``status``
('' while pending), ``reason``, ``warnings``, ``t_reached`` (s), ``wall_time`` (s),
``integration_time`` (s) and ``batch``. The outputs of a batch are written before
its status, so a batch whose status is written is complete on disk; a batch
interrupted between the two is simply rerun.

The store is Zarr format 2 (consolidated metadata), readable at any time with
``xarray.open_zarr(path)``.
"""

from __future__ import annotations

import datetime as _dt
import math
import shutil
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from varbeam._version import __version__
from varbeam.scenario.schema import key_quantity
from varbeam.studies.sweep.evaluate import CaseOutcome
from varbeam.studies.sweep.spec import StudyError, StudyPlan

__all__ = ["Block", "StudyStore", "blocks", "chunk_shape", "open_store", "to_netcdf"]

ZARR_FORMAT = 2
_CASE_VARS = {
    "status": ("", "complete | stopped | refused | error ('' while pending)"),
    "reason": ("", "why the case is not complete"),
    "warnings": ("", "the run's warnings"),
    "t_reached": ("s", "last simulated time"),
    "wall_time": ("s", "wall time of the case (build, integrate, post-process)"),
    "integration_time": ("s", "wall time of the time loop"),
    "batch": ("", "index of the batch (Dask task) that ran the case"),
    "worker": ("", "host:pid of the worker process that ran the case"),
}


def chunk_shape(shape: Sequence[int], target: int) -> tuple[int, ...]:
    """A block shape of about ``target`` cases that tiles ``shape`` in C order.

    Trailing dimensions are taken whole while they fit, then the next one is cut.
    """
    chunk = [1] * len(shape)
    remaining = max(1, int(target))
    for axis in reversed(range(len(shape))):
        if shape[axis] <= remaining:
            chunk[axis] = shape[axis]
            remaining //= max(shape[axis], 1)
        else:
            chunk[axis] = max(1, remaining)
            break
    return tuple(chunk)


@dataclass(frozen=True)
class Block:
    """One batch: a block of the case grid (one chunk of every variable)."""

    number: int
    slices: tuple[slice, ...]
    cases: np.ndarray  # flat case indices, C order

    def region(self, dims: Sequence[str]) -> dict[str, slice]:
        return dict(zip(dims, self.slices, strict=True))


def blocks(shape: Sequence[int], chunks: Sequence[int]) -> list[Block]:
    """Every block of ``shape`` cut into ``chunks``, in C order."""
    counts = [math.ceil(n / c) for n, c in zip(shape, chunks, strict=True)]
    out = []
    for number, index in enumerate(np.ndindex(*counts)):
        slices = tuple(
            slice(i * c, min((i + 1) * c, n)) for i, c, n in zip(index, chunks, shape, strict=True)
        )
        grid = np.meshgrid(*(np.arange(s.start, s.stop) for s in slices), indexing="ij")
        flat = np.ravel_multi_index([g.ravel() for g in grid], shape)
        out.append(Block(number, slices, flat))
    return out


class StudyStore:
    """A study's Zarr store: created for a plan, or reopened to continue it.

    Parameters
    ----------
    plan : StudyPlan
        The validated study.
    store : path or zarr store
        Where the dataset lives (a directory ``*.zarr``; a
        :class:`zarr.storage.MemoryStore` for the Python API without ``output``).
    chunks : tuple of int
        Cases per batch along each dimension (see :func:`chunk_shape`).
    """

    def __init__(self, plan: StudyPlan, store: Any, chunks: Sequence[int]):
        self.plan = plan
        self.store = store
        self.chunks = tuple(chunks)
        self.dims = [d for d, _ in plan.dims]
        self.blocks = blocks(plan.shape, self.chunks)

    # ---------------------------------------------------------------- creation

    @classmethod
    def open(
        cls, plan: StudyPlan, store: Any, batch_size: int, overwrite: bool = False
    ) -> StudyStore:
        """Reopen ``store`` if it holds this study, else create it.

        Raises
        ------
        StudyError
            If ``store`` holds another study (or is not a study store) and
            ``overwrite`` is False.
        """
        path = _store_path(store)
        if path is not None and path.exists() and not overwrite:
            try:
                attrs = open_store(path).attrs
            except Exception:
                raise StudyError(
                    f"{path}: exists and is not a study store; remove it or choose another --output"
                ) from None
            if attrs.get("fingerprint") != plan.fingerprint():
                raise StudyError(
                    f"{path}: holds another study ({attrs.get('study_name', '?')}, "
                    "different cases or outputs); remove it, use --overwrite or choose "
                    "another --output"
                )
            chunks = tuple(int(c) for c in attrs["batch_chunks"])
            return cls(plan, path, chunks)
        if path is not None and path.exists():
            if path.is_dir():
                shutil.rmtree(path)
            else:
                path.unlink()
        new = cls(plan, path if path is not None else store, chunk_shape(plan.shape, batch_size))
        new._create()
        return new

    def _template(self) -> xr.Dataset:
        plan, shape, dims = self.plan, self.plan.shape, self.dims
        data: dict[str, Any] = {}
        for name, out in plan.outputs.items():
            attrs = {
                "variable": out.variable,
                "reduce": out.reduce,
                "long_name": _describe(name, out),
            }
            units = _units(out.variable)
            if units:
                attrs["units"] = units
            if out.scalar:
                data[name] = (dims, np.full(shape, np.nan), attrs)
            else:
                data[name] = ([*dims, "time"], np.full((*shape, plan.times.size), np.nan), attrs)
        for name, (units, text) in _CASE_VARS.items():
            attrs = {"long_name": text, **({"units": units} if units else {})}
            if name in ("status", "reason", "warnings", "worker"):
                values = np.full(shape, "", dtype=object)
            elif name == "batch":
                values = np.full(shape, -1, dtype=np.int32)
            else:
                values = np.full(shape, np.nan)
            data[name] = (dims, values, attrs)
        coords: dict[str, Any] = {}
        for key, (dim, values) in plan.coords.items():
            name, unit = key_quantity(key)  # the schema's own name and unit of the key
            attrs = {"long_name": f"{name} (scenario key {key})"}
            coords[key] = (dim, values, {**attrs, **({"units": unit} if unit else {})})
        if plan.times is not None:
            coords["time"] = ("time", plan.times, {"units": "s"})
        if "case" in dims:
            coords["case"] = ("case", np.arange(plan.size))
        ds = xr.Dataset(data, coords=coords)
        study = plan.study
        ds.attrs.update(
            {
                "study_name": study.name,
                "study_description": study.description,
                "study": study.to_toml(),
                "scenario": plan.base.to_toml(),
                "scenario_name": plan.base.name,
                "varied": list(plan.coords),
                "outputs": list(plan.outputs),
                "fingerprint": plan.fingerprint(),
                "batch_chunks": list(self.chunks),
                "batches": len(self.blocks),
                "cases": plan.size,
                "varbeam_version": __version__,
                "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            }
        )
        return ds

    def _encoding(self, ds: xr.Dataset) -> dict[str, dict]:
        enc = {}
        for name, var in ds.data_vars.items():
            chunks = self.chunks + ((self.plan.times.size,) if "time" in var.dims else ())
            enc[name] = {"chunks": chunks}
        return enc

    def _create(self) -> None:
        ds = self._template()
        ds.to_zarr(self.store, mode="w", encoding=self._encoding(ds), zarr_format=ZARR_FORMAT)

    # ---------------------------------------------------------------- state

    def dataset(self) -> xr.Dataset:
        """The dataset as stored now (lazy, Dask-backed)."""
        return open_store(self.store)

    def status(self) -> np.ndarray:
        """Status of every case, flat in C order ('' pending)."""
        values = self.dataset()["status"].values
        return np.asarray(values, dtype=object).reshape(-1)

    def pending(self) -> list[Block]:
        """The batches with a case not yet recorded."""
        status = self.status()
        return [b for b in self.blocks if np.any(status[b.cases] == "")]

    # ---------------------------------------------------------------- writing

    def write(self, block: Block, outcomes: Sequence[CaseOutcome], worker: str = "") -> None:
        """Write one batch: its outputs first, then its status (the commit)."""
        plan, shape = self.plan, tuple(s.stop - s.start for s in block.slices)
        dims = self.dims
        region = block.region(dims)
        if len(outcomes) != block.cases.size:
            raise ValueError("a batch result does not match its block")
        values: dict[str, Any] = {}
        for name, out in plan.outputs.items():
            if out.scalar:
                arr = np.array([o.values[name] for o in outcomes], dtype=float).reshape(shape)
                values[name] = (dims, arr)
            else:
                arr = np.stack([np.asarray(o.values[name], dtype=float) for o in outcomes])
                values[name] = ([*dims, "time"], arr.reshape((*shape, plan.times.size)))
        for name in ("t_reached", "wall_time", "integration_time"):
            arr = np.array([getattr(o, name) for o in outcomes], dtype=float).reshape(shape)
            values[name] = (dims, arr)
        for name in ("reason", "warnings"):
            arr = np.array([getattr(o, name) for o in outcomes], dtype=object).reshape(shape)
            values[name] = (dims, arr)
        values["batch"] = (dims, np.full(shape, block.number, dtype=np.int32))
        values["worker"] = (dims, np.full(shape, worker, dtype=object))
        region_full = dict(region)
        if plan.times is not None:
            region_full["time"] = slice(0, plan.times.size)
        first = xr.Dataset(values)
        first.to_zarr(self.store, region=_region_for(first, region_full), zarr_format=ZARR_FORMAT)
        status = np.array([o.status for o in outcomes], dtype=object).reshape(shape)
        last = xr.Dataset({"status": (dims, status)})
        last.to_zarr(self.store, region=region, zarr_format=ZARR_FORMAT)

    def finish_attrs(self, **attrs: Any) -> None:
        """Record run facts (counts, times) in the store's attributes."""
        import zarr

        group = zarr.open_group(self.store, mode="r+", zarr_format=ZARR_FORMAT)
        group.attrs.update(attrs)
        zarr.consolidate_metadata(self.store, zarr_format=ZARR_FORMAT)

    def iter_done(self) -> Iterator[int]:
        status = self.status()
        yield from np.nonzero(status != "")[0]


def _store_path(store: Any) -> Path | None:
    """The directory of a store given as a path (a symbolic link followed to its
    target, which ``--overwrite`` then replaces, keeping the link), else None.

    Raises
    ------
    StudyError
        If the path is a FIFO, a socket or a device: neither a store nor a file an
        ``overwrite`` may delete.
    """
    if not isinstance(store, str | Path):
        return None
    from varbeam.results.files import special_kind, write_target

    path = write_target(store)
    kind = special_kind(path)
    if kind not in (None, "a directory"):
        raise StudyError(f"{store}: is {kind}, not a study store (a directory); choose another")
    return path


def open_store(store: Any) -> xr.Dataset:
    """``xarray.open_zarr`` of a study store (consolidated metadata, or without it
    while the store is being created)."""
    try:
        return xr.open_zarr(store, zarr_format=ZARR_FORMAT, consolidated=True)
    except (KeyError, FileNotFoundError, ValueError):
        return xr.open_zarr(store, zarr_format=ZARR_FORMAT, consolidated=False)


def _region_for(ds: xr.Dataset, region: dict[str, slice]) -> dict[str, slice]:
    used = set()
    for var in ds.data_vars.values():
        used.update(var.dims)
    return {k: v for k, v in region.items() if k in used}


def _units(variable: str) -> str:
    from varbeam.parts.registry import all_series
    from varbeam.results.result import TIME_SERIES

    spec = {**TIME_SERIES, **all_series()}.get(variable)
    return spec[0] if spec else ""


def _describe(name: str, out) -> str:
    what = {
        "max": "maximum",
        "min": "minimum",
        "max_abs": "maximum of |.|",
        "mean": "mean",
        "rms": "root mean square",
        "ptp": "max - min",
        "final": "value at the last time reached",
        "at": f"value at t = {out.time or 0.0:g} s",
        "series": "time series",
    }[out.reduce]
    window = f" over t in [{out.window[0]:g}, {out.window[1]:g}] s" if out.window else ""
    return f"{out.variable}: {what}{window}"


def to_netcdf(ds: xr.Dataset, path: str | Path) -> Path:
    """Write the study's dataset as NetCDF-4 (h5netcdf), atomically.

    Strings become variable-length strings; list attributes are kept as arrays.
    """
    from varbeam.results.files import atomic_write

    out = ds.copy()
    for name in list(out.variables):
        if out[name].dtype.kind in ("T", "O", "U"):
            out[name] = out[name].astype(object)
    return atomic_write(Path(path), lambda tmp: out.to_netcdf(tmp, engine="h5netcdf"))
