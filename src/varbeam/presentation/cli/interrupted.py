"""What an interrupted ``run`` or ``resume`` kept, in one line.

A first SIGINT or SIGTERM ends a run at its last accepted step and writes the output
file with every sample up to it and a checkpoint there; one that arrives after the
time loop lets the final file be written and then stops the command; a second one
stops it at once, leaving the partial file as a ``kill -9`` would. In every case the
line says what the files on disk hold and how to continue, read from the files
themselves (:func:`kept_on_disk`).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["kept_on_disk"]


def _describe(path: Path) -> tuple[str, bool, bool] | None:
    """(what ``path`` holds, complete, resumable), None if it cannot be read."""
    import xarray as xr

    try:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            attrs = dict(ds.attrs)
            times = ds["time"].values if "time" in ds else []
    except (OSError, ValueError, KeyError):
        return None
    count = len(times)
    samples = "1 sample" if count == 1 else f"{count} samples"
    span = f"{samples}, t = 0 to {float(times[-1]):.6g} s" if count else "no sample"
    if int(attrs.get("complete", 0)) == 1:
        return f"{path} holds the whole run ({span})", True, False
    if "checkpoint_time" in attrs:
        at = float(attrs["checkpoint_time"])
        return f"{path} keeps {span}, and a checkpoint at t = {at:.6g} s", False, True
    return f"{path} keeps {span}, and no checkpoint", False, False


def kept_on_disk(output: Path | None) -> str:
    """What the output file (or its partial file) of a run holds, and what to do next.

    Parameters
    ----------
    output : Path, optional
        The run's ``--output`` (the file ``resume`` continues).

    Returns
    -------
    str
        One line, e.g. ``run.nc keeps 234 samples, t = 0 to 2.33 s, and a checkpoint
        at t = 2.33 s; continue with: varbeam resume run.nc``.
    """
    from varbeam.results.recorder import partial_path

    if output is None:
        return "nothing was saved (no --output); run with -o RUN.nc to keep a run that is cut short"
    partial = partial_path(output)
    for path in (partial, output):  # the partial file is newer when both exist
        if not path.is_file():
            continue
        found = _describe(path)
        if found is None:
            continue
        what, complete, resumable = found
        if complete:
            return f"{what}; nothing to resume"
        if resumable:
            return f"{what}; continue with: varbeam resume {output}"
        return f"{what}; run it again with --checkpoint-every T to be able to resume"
    return f"nothing was saved in {output} yet"
