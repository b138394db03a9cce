"""The one linearisation of an assembled system: held form, held state, eigensolution.

Every natural frequency varbeam reports comes from :func:`linearise`: the step checks
and the tolerance sizing (:func:`system_frequencies`, read through
:func:`varbeam.run.simulation.step_limits`), the results' ``system_frequency``
(:func:`frequency_table`), and ``varbeam modes`` with its Campbell diagram
(:func:`varbeam.studies.modal_analysis.natural_modes`, with the mode shapes).

**The held form.** :func:`held_model` holds the model at a length L (m) and a hub rate
Omega (rad/s): the length profile is the constant L (no feed), each part holds itself
still (:meth:`Part.held <varbeam.parts.part.Part.held>`: a hub turns at
the constant Omega, a trolley stands at its position at t = 0, a tip body hangs along
gravity), a free frame angle (pin, trolley pin) hangs along gravity, the equilibrium
the swing oscillates about and where it is fastest, and gravity is removed at a
non-zero Omega (turning in the spinning frame it is a periodic load, not part of a
steady state). The held model is assembled on the system's own shape integrals (its
mesh or its reduction basis), so its kernels are those of the time loop: the
frequencies are those of exactly the model being integrated, its support, payload,
reduction and mesh.

**The held state.** ``state = "static"`` (what ``varbeam modes`` uses): the beam in
static equilibrium in its held frame
(:meth:`~varbeam.assembly.system.AssembledSystem.static_elastic_state`), the sag
under gravity and the payload and the stretch of a centrifugal load; with the
quadratic strain that equilibrium carries the tension that stiffens the beam (a
hanging wire under its load, Southwell's spinning cantilever, omega^2 = omega_0^2 +
0.193 Omega^2 for the first mode). ``state = "undeformed"`` (what the step checks
use): the straight beam, e = 0, which needs no Newton solve and exists also where the
linear strain has no equilibrium, so that a beam statically unstable under its load
shows as a direction of negative stiffness instead of a failed solve. Without a load
that deflects the beam the two states are the same.

**The eigensolution.** About the held state the free coordinates (those the support
leaves free) obey

    M x'' + G x' + K x = 0,   M = dF/da,  K = sym(dF/dq),  G = skew(dF/dv),

with the Jacobians of :meth:`~varbeam.assembly.system.AssembledSystem.forces` and
the Rayleigh damping (the symmetric part of dF/dv) left out: the frequencies are the
undamped ones. At rest (Omega = 0) G = 0 and they are those of the symmetric generalized
problem K x = omega^2 M x (``scipy.linalg.eigh``; real, M-orthonormal mode vectors).
Spinning, G couples the chordwise and axial motion (Coriolis): the frequencies are the
imaginary parts of the eigenvalues of the first-order form, the shapes the real part of
each complex mode at the phase of its largest component. The lowest ``rigid`` ones (as
many as free frame and payload angles) are the pendulum modes (zero for a free rotation
without gravity), the others the elastic modes; a direction of negative stiffness or
growing motion is counted in ``unstable`` and reported as frequency 0.

**One coarsening rule.** A full model of more than :data:`MAX_DENSE_ELEMENTS` elements is
linearised on that many elements (the dense Jacobians of a 20,000-element mesh would
need 29 GB); the lowest modes of cubic Hermite elements converge as h^4, so the three
lowest differ from the fine mesh's by less than 1e-7 relative. A reduced model is
always used as it is.

**Once per system.** Each linearisation is cached on the assembled system
(:attr:`~varbeam.assembly.system.AssembledSystem.cache`), by length, hub rate, state
and whether shapes were asked for, and so are the coarse mesh's shape integrals and the
frequency tables: in one run the step checks, the adaptive controller's holding time
and the result's ``system_frequency`` share one eigensolution per length.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from varbeam.assembly.system import AssembledSystem, assemble
from varbeam.discretisation.blas import one_blas_thread
from varbeam.discretisation.shape_functions import evaluate_fields
from varbeam.discretisation.shape_integrals import ShapeIntegrals, shape_integrals
from varbeam.model import BeamModel, ConstantRate, InitialState
from varbeam.parts.registry import part_of

__all__ = [
    "HELD_STATES",
    "MAX_DENSE_ELEMENTS",
    "TABLE_LENGTHS",
    "Linearisation",
    "NoEquilibrium",
    "SystemFrequencies",
    "frequency_table",
    "held_model",
    "interpolate_frequencies",
    "linearise",
    "system_frequencies",
    "tip_axial_frequency",
]

#: Largest full mesh linearised as it is (larger ones on this many elements).
MAX_DENSE_ELEMENTS = 100
#: The states a held model is linearised about (see the module docstring).
HELD_STATES = ("static", "undeformed")
#: Lengths of a frequency table over a run (geometrically spaced).
TABLE_LENGTHS = 25


class NoEquilibrium(ValueError):
    """The held model has no static equilibrium (the Newton solve of the held state
    failed: a statically unstable beam, or a load it cannot carry)."""


@dataclass(frozen=True)
class SystemFrequencies:
    """Natural frequencies (rad/s) of a system at rest at one length.

    Attributes
    ----------
    length : float
        L (m).
    rigid : ndarray
        Pendulum frequencies, lowest first (one per free frame or payload angle;
        0 for a free rotation without gravity).
    elastic : ndarray
        Elastic frequencies, lowest first.
    unstable : int
        Directions of negative stiffness (statically unstable: reported as
        frequency 0).
    """

    length: float
    rigid: np.ndarray
    elastic: np.ndarray
    unstable: int = 0

    @property
    def pendulum(self) -> float:
        """The slowest non-zero pendulum frequency (rad/s), 0 if there is none."""
        positive = self.rigid[self.rigid > 0.0]
        return float(positive[0]) if positive.size else 0.0

    @property
    def first_elastic(self) -> float:
        """The lowest elastic frequency (rad/s), inf without elastic coordinates."""
        return float(self.elastic[0]) if self.elastic.size else float("inf")


@dataclass(frozen=True)
class Linearisation:
    """A system held at one length and hub rate, linearised about its held state.

    Attributes
    ----------
    length : float
        L (m).
    hub_rate : float
        Omega (rad/s), 0 at rest.
    state : str
        ``"static"`` or ``"undeformed"``: what the beam was linearised about.
    held : AssembledSystem
        The held model, assembled on the system's shape integrals (on
        :data:`MAX_DENSE_ELEMENTS` elements for a finer full mesh).
    q : ndarray
        The held state (its coordinates, m and rad).
    omega : ndarray, shape (k,)
        Every natural frequency of the free coordinates (rad/s), lowest first: the
        ``rigid`` pendulum modes, then the elastic ones.
    rigid : int
        Number of pendulum modes (free frame and payload angles).
    unstable : int
        Directions of negative stiffness or growing motion (reported as frequency 0).
    vectors : ndarray, shape (k, n_coordinates), or None
        Per mode, its displacement of every coordinate of ``held`` (zero on the
        prescribed ones; at rest M-orthonormal), when shapes were asked for.
    """

    length: float
    hub_rate: float
    state: str
    held: AssembledSystem
    q: np.ndarray
    omega: np.ndarray
    rigid: int
    unstable: int
    vectors: np.ndarray | None = None

    @property
    def elastic(self) -> np.ndarray:
        """The elastic frequencies (rad/s), lowest first."""
        return self.omega[self.rigid :]

    @property
    def frequencies(self) -> SystemFrequencies:
        """The frequencies as the step checks read them."""
        return SystemFrequencies(
            self.length, self.omega[: self.rigid], self.omega[self.rigid :], self.unstable
        )

    def displacements(self, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each mode's displacement (u, w) in the frame at the mapped stations ``xi``.

        Shapes (k, p) each, in the units of :attr:`vectors` (m per unit modal
        amplitude); w includes the rigid rotation of a free frame angle, L xi dtheta.

        Raises
        ------
        ValueError
            If the linearisation was made without shapes.
        """
        if self.vectors is None:
            raise ValueError("this linearisation has no mode shapes (linearise(..., shapes=True))")
        held = self.held
        coords = held.coordinates
        xi = np.asarray(xi, dtype=float)
        e = held.integrals.nodal(self.vectors[:, coords["beam.e"]])
        fields = evaluate_fields(e, held.model.elements, xi)
        u, w = fields["u"], fields["w"]
        ith = coords.index("frame.theta")
        if ith in set(int(i) for i in held.free):
            w = w + self.length * xi[None, :] * self.vectors[:, ith : ith + 1]
        return u, w


def held_model(
    model: BeamModel, length: float, hub_rate: float = 0.0, state: str = "static"
) -> BeamModel:
    """``model`` held at ``length`` (m), its hub turning at ``hub_rate`` (rad/s).

    The length is constant, a hub's angle is theta(0) + hub_rate t, a trolley stands at
    its position at t = 0, a free frame angle and a tip body start hanging along gravity
    (at rest), and the beam starts in ``state``: ``"static"`` (static equilibrium,
    ``initial.state = "static"``) or ``"undeformed"`` (straight). Gravity is removed at
    a non-zero hub rate (see the module docstring).

    Raises
    ------
    ValueError
        A non-zero ``hub_rate`` for a support that does not prescribe the frame angle
        (a pin), a length that is not finite and positive, or an unknown ``state``.
    """
    if not (math.isfinite(length) and length > 0.0):
        raise ValueError(f"length must be finite and > 0 m, got {length}")
    if state not in HELD_STATES:
        raise ValueError(f"state must be one of {', '.join(HELD_STATES)}, got {state!r}")
    support = model.support
    if hub_rate != 0.0 and "frame.theta" not in support.prescribed():
        raise ValueError(
            f"a hub rate needs a hub (support.kind = 'hub', or a trolley with "
            f"[support.angle]); this scenario's support is a {support.kind}, whose angle is free"
        )
    gravity = tuple(model.gravity) if hub_rate == 0.0 else (0.0, 0.0)
    hanging = math.atan2(gravity[1], gravity[0]) if any(g != 0.0 for g in gravity) else None
    held = model.map_items(lambda item: part_of(item).held(item, hanging, float(hub_rate)))
    return dataclasses.replace(
        held,
        length=ConstantRate(float(length), 0.0),
        gravity=gravity,
        initial=InitialState(
            theta=model.initial.theta if hanging is None else hanging,
            theta_rate=0.0,
            state=state,
        ),
        min_length=min(model.min_length, 0.5 * float(length)),
    )


def _linearised_integrals(system: AssembledSystem) -> ShapeIntegrals:
    """The shape integrals a system is linearised on: its own, or those of
    MAX_DENSE_ELEMENTS elements for a finer full mesh (built once per system)."""
    integrals = system.integrals
    if integrals.is_reduced or system.model.elements <= MAX_DENSE_ELEMENTS:
        return integrals
    if "coarse integrals" not in system.cache:
        system.cache["coarse integrals"] = shape_integrals(MAX_DENSE_ELEMENTS)
    return system.cache["coarse integrals"]


def _eigen(
    K: np.ndarray, M: np.ndarray, G: np.ndarray | None, vectors: bool
) -> tuple[np.ndarray, np.ndarray | None, int]:
    """(omega (rad/s), mode vectors as columns or None, unstable count), lowest first.

    K and M symmetric (M positive definite), G skew or None (at rest).
    """
    import scipy.linalg as sla  # imported in any process that runs kernels (Numba's BLAS)

    n = K.shape[0]
    if G is None or not np.any(G):
        if vectors:
            lam, vec = sla.eigh(K, M)
        else:
            lam, vec = sla.eigh(K, M, eigvals_only=True), None
        unstable = int(np.sum(lam < -1e-9 * np.max(np.abs(lam), initial=1.0)))
        return np.sqrt(np.clip(lam, 0.0, None)), vec, unstable
    # first-order form of M x'' + G x' + K x = 0 with z = (x, x')
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -np.linalg.solve(M, K)
    A[n:, n:] = -np.linalg.solve(M, G)
    lam, vec = np.linalg.eig(A)
    scale = max(float(np.max(np.abs(lam), initial=0.0)), 1.0)
    unstable = int(np.sum(lam.real > 1e-7 * scale))
    oscillating = np.nonzero(lam.imag > 1e-9 * scale)[0]
    order = oscillating[np.argsort(lam.imag[oscillating])]
    omega = lam.imag[order]
    shapes = vec[:n, order]
    # the rest (zero or real eigenvalues: a free rotation, an instability) as frequency 0
    missing = n - omega.size
    if missing > 0:
        rest = np.setdiff1d(np.arange(2 * n), np.concatenate([order, np.nonzero(lam.imag < 0)[0]]))
        pick = rest[np.argsort(np.abs(lam[rest]))][:missing]
        omega = np.concatenate([np.zeros(pick.size), omega])
        shapes = np.concatenate([vec[:n, pick], shapes], axis=1)
    if not vectors:
        return omega, None, unstable
    # a complex mode as the real shape at the phase of its largest component
    phase = np.exp(-1j * np.angle(shapes[np.argmax(np.abs(shapes), axis=0), np.arange(n)]))
    return omega, (shapes * phase).real, unstable


def linearise(
    system: AssembledSystem,
    length: float,
    hub_rate: float = 0.0,
    state: str = "static",
    shapes: bool = False,
) -> Linearisation:
    """``system`` held at ``length`` (m) and ``hub_rate`` (rad/s), linearised and solved.

    The one linearisation (see the module docstring): :func:`held_model` on the
    system's shape integrals (coarsened past :data:`MAX_DENSE_ELEMENTS` elements), its
    held ``state`` (``"static"`` equilibrium or ``"undeformed"``), the Jacobians of its
    kernels there, and one eigensolution. Cached on ``system`` (a repeated call costs
    nothing).

    Parameters
    ----------
    system : AssembledSystem
        The scenario's system (full or reduced); its model is held, its shape integrals
        and label are kept.
    length : float
        L (m), > 0.
    hub_rate : float
        Omega (rad/s) of the hub (0: at rest; not zero only with a hub).
    state : str
        ``"static"`` or ``"undeformed"``.
    shapes : bool
        Also compute the mode vectors (:attr:`Linearisation.vectors`).

    Returns
    -------
    Linearisation

    Raises
    ------
    ValueError
        A bad length, hub rate or state (:func:`held_model`).
    NoEquilibrium
        No static equilibrium (``state = "static"``).
    """
    key = ("linearisation", float(length), float(hub_rate), state, bool(shapes))
    found = system.cache.get(key)
    if found is not None:
        return found
    integrals = _linearised_integrals(system)
    model = held_model(system.model, float(length), float(hub_rate), state)
    if model.elements != integrals.elements:
        model = dataclasses.replace(model, elements=integrals.elements)
    held = assemble(model, integrals, system.label)
    import scipy.linalg  # noqa: F401  (loaded before one_blas_thread looks for its BLAS)

    with one_blas_thread():  # small dense problems: see varbeam.discretisation.blas
        try:
            q, v = held.initial_state()
        except ValueError as exc:  # LinAlgError is one too: a singular Newton matrix
            raise NoEquilibrium(str(exc)) from None
        spinning = hub_rate != 0.0
        f = held.forces(0.0, q, v, np.zeros_like(q), jacobian=True if spinning else "modal")
        free = held.free
        K = f.dq[np.ix_(free, free)]
        M = f.da[np.ix_(free, free)]
        if spinning:
            C = f.dv[np.ix_(free, free)]
            G = 0.5 * (C - C.T)
        else:
            G = None
        omega, vec, unstable = _eigen(0.5 * (K + K.T), 0.5 * (M + M.T), G, shapes)
    e = held.coordinates["beam.e"]
    rigid = sum(1 for i in free if not e.start <= int(i) < e.stop)
    dq = None
    if vec is not None:
        dq = np.zeros((vec.shape[1], held.n_coordinates))
        dq[:, free] = vec.T
    out = Linearisation(float(length), float(hub_rate), state, held, q, omega, rigid, unstable, dq)
    system.cache[key] = out
    return out


def system_frequencies(system: AssembledSystem, length: float) -> SystemFrequencies:
    """Frequencies (rad/s) of ``system`` at rest at ``length`` (m), the beam straight.

    What the step checks read: :func:`linearise` with ``state = "undeformed"`` (see
    the module docstring), cached on the system.
    """
    return linearise(system, float(length), 0.0, "undeformed").frequencies


def tip_axial_frequency(system: AssembledSystem, length: float) -> float:
    """The frequency (rad/s) of the elastic mode that moves the tip most along the beam,
    at rest at ``length`` (m), the beam straight: a payload bouncing on the beam's axial
    stiffness (sqrt(EA / (m L)) when the payload outweighs the beam).

    From the same linearisation as the step checks (:func:`linearise` with
    ``state = "undeformed"``), with mode shapes; nan without an elastic mode that moves
    the tip axially (a rigid beam, a reduction without axial shapes).
    """
    lin = linearise(system, float(length), 0.0, "undeformed", shapes=True)
    if lin.elastic.size == 0:
        return math.nan
    u, _ = lin.displacements(np.array([1.0]))
    tip = np.abs(u[lin.rigid :, 0])
    if not np.any(tip > 0.0):
        return math.nan
    return float(lin.elastic[int(np.argmax(tip))])


def table_lengths(shortest: float, longest: float, count: int = TABLE_LENGTHS) -> np.ndarray:
    """The lengths (m) of a frequency table over [shortest, longest]: ``count`` lengths
    spaced geometrically (the spacing in which bending frequencies, ~ L^-2, and axial
    ones, ~ L^-1, are straight lines), the two ends exact; one when they are equal."""
    if longest <= shortest * (1.0 + 1e-12):
        return np.array([float(shortest)])
    return np.geomspace(shortest, longest, count)


def frequency_table(
    system: AssembledSystem,
    shortest: float,
    longest: float,
    count: int = TABLE_LENGTHS,
    modes: int = 3,
) -> tuple[np.ndarray, np.ndarray]:
    """The lowest ``modes`` elastic frequencies at ``count`` lengths in [shortest, longest].

    Returns (lengths (m), frequencies (rad/s), shape (count, modes')) with modes' the
    smaller of ``modes`` and the number of elastic modes; one length when the two
    are equal (:func:`table_lengths`). Each row is :func:`system_frequencies`, so the
    rows at the two ends are the step checks' own eigensolutions.
    """
    key = ("frequency table", float(shortest), float(longest), int(count), int(modes))
    found = system.cache.get(key)
    if found is None:
        lengths = table_lengths(shortest, longest, count)
        rows = [system_frequencies(system, float(L)).elastic[:modes] for L in lengths]
        found = system.cache[key] = (lengths, np.array(rows))
    return found[0].copy(), found[1].copy()


def interpolate_frequencies(table: tuple[np.ndarray, np.ndarray], length: np.ndarray) -> np.ndarray:
    """Frequencies of a :func:`frequency_table` at the lengths ``length`` (m).

    Piecewise linear in log(omega) against log(L): exact for a pure power law such as
    the bending frequencies of a beam without gravity or payload; with gravity the
    error is the curvature of log(omega) in log(L) times (spacing)^2 / 8, about 1e-5
    relative for the seed cases (25 lengths over a factor 1.5). Lengths outside the
    table are clamped to it.
    """
    lengths, freq = table
    length = np.asarray(length, dtype=float)
    if lengths.size == 1 or freq.size == 0:
        return np.broadcast_to(freq[:1], (length.size, freq.shape[1])).copy()
    x = np.log(np.clip(length, lengths[0], lengths[-1]))
    logf = np.log(np.clip(freq, 1e-300, None))
    grid = np.log(lengths)
    return np.exp(np.stack([np.interp(x, grid, column) for column in logf.T], axis=1))
