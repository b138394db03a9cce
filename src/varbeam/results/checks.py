"""Warnings about a run's results: what the model did that the physical system would not.

The scenario's warnings (:mod:`varbeam.scenario.checks`) are about the input, before a
run; these read the samples after it. :func:`compression_warning` is the one the run
layer adds to a result: the floating-frame beam carries compression that a rope could
not (it would go slack).
"""

from __future__ import annotations

import numpy as np

from varbeam.assembly.system import AssembledSystem
from varbeam.parts.registry import part_of

__all__ = [
    "CHUNK",
    "buckling_load",
    "compression_warning",
    "effective_length_factor",
    "warn_about_results",
]


#: Samples whose element forces are computed at once (memory: CHUNK x elements floats).
CHUNK = 256


def effective_length_factor(system: AssembledSystem) -> float:
    """Euler's effective-length factor K of the beam on its support (dimensionless).

    The beam is clamped to its frame at the root, and its tip is free. A support that
    prescribes the frame's angle (a hub, a trolley with ``[support.angle]``) clamps the
    root: a clamped-free column, K = 2. A pin (or a trolley without an angle) leaves the
    frame free to turn: its rigid rotation is the frame's own coordinate (the pendulum),
    and the lowest elastic buckling mode of a pinned-free column under an end load is
    the pinned-pinned sine, w = sin(pi X / L), K = 1.
    """
    return 2.0 if "frame.theta" in system.model.support.prescribed() else 1.0


def buckling_load(system: AssembledSystem, length: np.ndarray | float) -> np.ndarray:
    """Euler's buckling load P_cr = pi^2 EI / (K L)^2 (N) at the length(s) L (m)."""
    beam = system.model.beam
    return beam.buckling_load(np.asarray(length, dtype=float), effective_length_factor(system))


def compression_warning(system: AssembledSystem, t: np.ndarray, q: np.ndarray) -> str | None:
    """One line at the first sample where the beam's compression exceeds its buckling
    load, or None.

    The axial force of every element at every sample (the beam part's
    ``axial_forces``) is compared with :func:`buckling_load` at the sample's length;
    the first sample at which some element carries more compression than that is
    reported with its time, the element's station X (m) and X / L, the force and the
    load.

    Parameters
    ----------
    system : AssembledSystem
        The system the samples are of.
    t : ndarray, shape (k,)
        Sample times (s).
    q : ndarray, shape (k, n_coordinates)
        The sampled coordinates.
    """
    t = np.asarray(t, dtype=float)
    if t.size == 0:
        return None
    beam = system.model.beam
    q = np.atleast_2d(q)
    finite = np.all(np.isfinite(q), axis=1)
    if not np.any(finite):
        return None
    t, q = t[finite], q[finite]
    part = part_of(beam)
    for start in range(0, t.size, CHUNK):  # (k, n) forces a chunk at a time: big meshes
        ts, qs = t[start : start + CHUNK], q[start : start + CHUNK]
        centres, force = part.axial_forces(beam, system, ts, qs)
        lengths = np.array([system.length_state(float(s))[0] for s in ts])
        limit = buckling_load(system, lengths)
        rows = np.nonzero(np.any(force < -limit[:, None], axis=1))[0]
        if rows.size:
            break
    else:
        return None
    k = int(rows[0])
    j = int(np.argmin(force[k]))  # the most compressed element at that time
    factor = effective_length_factor(system)
    root = "clamped (the hub holds the angle)" if factor == 2.0 else "pinned"
    where = centres[j] * lengths[k]
    return (
        f"axial force {force[k, j]:.4g} N at t = {ts[k]:.4g} s, X = {where:.4g} m "
        f"(X/L = {centres[j]:.3g}): compression beyond the beam's buckling load "
        f"{limit[k]:.4g} N (Euler, pi^2 EI / (K L)^2 with K = {factor:g}, {root} root, "
        f"L = {lengths[k]:.4g} m); a rope would go slack there, and this floating-frame "
        "model cannot go slack: it carries the compression (a geometrically exact "
        "formulation, which would follow the slack rope, is planned)"
    )


def warn_about_results(result, system: AssembledSystem, t: np.ndarray, q: np.ndarray) -> list[str]:
    """The warnings about a run's samples (:func:`compression_warning`), each issued once
    as a :class:`UserWarning` and appended to the result's ``warnings`` attribute (so the
    file keeps them); returns them."""
    import warnings

    found = [w for w in (compression_warning(system, t, q),) if w is not None]
    attrs = result.dataset.attrs
    for note in found:
        attrs["warnings"] = "; ".join(x for x in (attrs.get("warnings", ""), note) if x)
        warnings.warn(note, stacklevel=3)
    return found
