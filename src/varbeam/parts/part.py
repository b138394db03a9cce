"""The part contract: what a kind of physics says about itself, and the kernel dispatch.

A *part* is one kind of physics (the beam, a support, a payload, an applied load, a
distributed load). Each lives in one module of this package, which exports one
:class:`Part` object; :mod:`.registry` maps each model type to its part and is the
only place where the kinds are listed. Everything outside a part's module asks the
part, never the type of the model item.

A part declares, for the model item ``item`` it stands for (a dataclass of
:mod:`varbeam.model`, or one defined in the part's own module):

* ``coordinates(item)``: the named coordinate blocks it owns, as ``(name, size)``;
* ``prescribed(item)``: coordinates it prescribes, ``{name: profile}`` (supports);
* ``pack(item, ctx)``: its constant operators, a NamedTuple of arrays built once, or
  None when it adds no generalized force; the NamedTuple's type is registered with
  its ``residual`` and ``tangent`` kernels by :func:`register_kernels`;
* ``initial_state(item, coords, q, v)``: the initial values of its own coordinates;
* ``power(item, system, t, q, v, forces)``: its terms of dE/dt (W), by name, at a
  block of samples at once; ``outputs(item, op)``: the arrays its kernels write at each
  residual evaluation that ``power`` reads (kept per sample for it);
* ``energies(item, system, t, q, v)``: its kinetic and gravitational energy (J);
* ``series(item)`` and ``compute_series(...)``: the output series it adds, with units;
* ``held(item, hanging, hub_rate)``: the item held still for a linearisation (the
  "held" form of modes and step checks);
* ``payload_position(item, system, t, q, v)``: where a payload is (marker kinematics);
* ``draw(item)``: what the animation draws for it, a :class:`Drawing`;
* ``fields(item, system, t, q, xi)`` (beams): the drawn shape and the coloured fields.

Kernel dispatch: the assembled system holds the tuple of the present parts'
operators; :func:`part_residual` and :func:`part_tangent` pick each operator type's
kernels when the system kernel is compiled (``numba.literal_unroll`` over the tuple),
so the loop over parts costs nothing at run time and no ``if active`` ladder exists.
With ``NUMBA_DISABLE_JIT=1`` the same dispatch runs as a dictionary look-up.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar, NamedTuple

import numpy as np
from numba.extending import overload

from varbeam.discretisation.coordinates import CoordinateMap
from varbeam.discretisation.shape_integrals import ShapeIntegrals
from varbeam.parts.base import ForceScratch
from varbeam.parts.tip_point import TipPoint

__all__ = [
    "Drawing",
    "PackContext",
    "Part",
    "SeriesSpec",
    "part_residual",
    "part_tangent",
    "register_kernels",
]

_RESIDUAL: dict[type, Callable] = {}
_TANGENT: dict[type, Callable] = {}


def register_kernels(operators: type, residual: Callable, tangent: Callable) -> None:
    """Declare the kernels of the parts whose operators are of type ``operators``.

    ``residual(op, t, td, q, v, a, fs)`` adds the part's generalized forces to
    ``fs.res``; ``tangent(op, t, td, q, v, a, cq, cv, ca, fs)`` adds
    cq dF/dq + cv dF/dv + ca dF/da to the bordered Jacobian in ``fs`` and follows the
    residual at the same arguments (it may reuse what the residual left in scratch).
    """
    _RESIDUAL[operators] = residual
    _TANGENT[operators] = tangent


def part_residual(op, t: float, td, q, v, a, fs: ForceScratch) -> None:
    """Add the generalized forces of the part whose operators are ``op``."""
    _RESIDUAL[type(op)](op, t, td, q, v, a, fs)


def part_tangent(op, t: float, td, q, v, a, cq: float, cv: float, ca: float, fs) -> None:
    """Add the tangent of the part whose operators are ``op``."""
    _TANGENT[type(op)](op, t, td, q, v, a, cq, cv, ca, fs)


@overload(part_residual, inline="always")
def _part_residual_overload(op, t, td, q, v, a, fs):
    kernel = _RESIDUAL[op.instance_class]

    def dispatch(op, t, td, q, v, a, fs):
        kernel(op, t, td, q, v, a, fs)

    return dispatch


@overload(part_tangent, inline="always")
def _part_tangent_overload(op, t, td, q, v, a, cq, cv, ca, fs):
    kernel = _TANGENT[op.instance_class]

    def dispatch(op, t, td, q, v, a, cq, cv, ca, fs):
        kernel(op, t, td, q, v, a, cq, cv, ca, fs)

    return dispatch


class PackContext(NamedTuple):
    """What a part's ``pack`` may use about the system it is packed into.

    Attributes
    ----------
    integrals : ShapeIntegrals
        The beam's shape integrals (nodal or reduced).
    coordinates : CoordinateMap
        The named blocks of q.
    border_position : ndarray of int
        Position in the bordered Jacobian's border per q index (-1 for elastic ones).
    half_bandwidth : int
        kb of the elastic block.
    gravity : ndarray, shape (2,)
        g (m/s^2), inertial frame.
    tip : TipPoint
        The tip material point (the marker every tip part acts at).
    """

    integrals: ShapeIntegrals
    coordinates: CoordinateMap
    border_position: np.ndarray
    half_bandwidth: int
    gravity: np.ndarray
    tip: TipPoint


class Drawing(NamedTuple):
    """What the animation draws for a part.

    Attributes
    ----------
    role : str
        ``"support"`` (drawn at the root) or ``"payload"`` (drawn at its
        ``payload_position``).
    shape : str
        Supports: ``"ceiling"`` (fixed) or ``"carriage"`` (moving); payloads:
        ``"point"`` or ``"on_rod"`` (a body on a rod from the tip).
    driven : bool
        Whether the support drives the beam's angle (a hub is drawn).
    label : str
        Legend text.
    """

    role: str
    shape: str
    driven: bool = False
    label: str = ""


class SeriesSpec(NamedTuple):
    """One output series: its ``unit`` and a one-line ``description``."""

    unit: str
    description: str


class Part:
    """The contract of a kind of physics (see the module docstring).

    Subclasses set ``name`` and ``model_type`` and override what applies to them;
    the defaults say "nothing": no coordinates, no forces, no series.
    """

    #: Short name of the kind (as in the scenario: ``pin``, ``tip_mass``, ``drag``).
    name: ClassVar[str] = ""
    #: The model dataclass this part stands for.
    model_type: ClassVar[type] = object
    #: Every output series the part can add (name -> unit, description).
    SERIES: ClassVar[dict[str, SeriesSpec]] = {}

    # -- coordinates and constraints -----------------------------------------------------
    def coordinates(self, item: Any, integrals: ShapeIntegrals) -> tuple[tuple[str, int], ...]:
        """Named coordinate blocks the part owns, ``(name, size)`` each."""
        return ()

    def prescribed(self, item: Any) -> dict[str, Any]:
        """Coordinates the part prescribes: name (``frame.R_x``...) -> profile b(t)."""
        return {}

    # -- equations -----------------------------------------------------------------------
    def pack(self, item: Any, ctx: PackContext) -> NamedTuple | None:
        """The part's constant operators for its kernels, or None (no generalized force)."""
        return None

    def initial_state(self, item: Any, coords: CoordinateMap, q: np.ndarray, v: np.ndarray):
        """Write the initial values of the part's own coordinates into q and v."""

    def held(self, item: Any, hanging: float | None, hub_rate: float) -> Any:
        """The item held for a linearisation about rest.

        ``hanging`` is the angle (rad) of gravity from the X axis (None without
        gravity); ``hub_rate`` the rate (rad/s) a driven angle is held turning at.
        """
        return item

    # -- post-processing -----------------------------------------------------------------
    def power(self, item: Any, system: Any, t, q, v, forces: Any) -> dict[str, np.ndarray]:
        """The part's terms of dE/dt (W), by name (``feed``, ``load``, ``damping``), at k
        consistent states.

        ``t`` has shape (k,), ``q`` and ``v`` (k, n); ``forces`` is the
        :class:`~varbeam.formulation.system.Forces` of the k residual evaluations, each
        array with a leading sample axis (``td``, ``tip_force``, ``beam_vectors``,
        ``beam_scalars``), and in ``forces.outputs[name]`` the part's :meth:`outputs`
        per sample. Returns arrays of shape (k,).
        """
        return {}

    def outputs(self, item: Any, operators: Any) -> tuple[np.ndarray, ...]:
        """The arrays of the part's operators that its residual kernel writes and its
        :meth:`power` reads (copied after each residual evaluation); none by default."""
        return ()

    def energies(self, item: Any, system: Any, t, q, v) -> dict[str, np.ndarray]:
        """The part's energies (J) at the samples: ``kinetic``, ``strain``, ``gravity``."""
        return {}

    def series(self, item: Any) -> dict[str, SeriesSpec]:
        """The output series the part adds for ``item`` (name -> unit and description)."""
        return dict(self.SERIES)

    def compute_series(
        self, item: Any, system: Any, t, q, v, a, lam, names
    ) -> dict[str, np.ndarray]:
        """Values of the part's ``series`` that are in ``names``, at the samples."""
        return {}

    def payload_position(self, item: Any, system: Any, t, q, v) -> dict[str, np.ndarray] | None:
        """Centre (m) and velocity (m/s) of a payload at the samples, or None."""
        return None

    def elastic_displacement(self, item: Any, system: Any, q) -> np.ndarray | None:
        """A beam's largest elastic displacement (m) per sample (the guard of the
        small-deformation model), None for what is not a beam."""
        return None

    def draw(self, item: Any) -> Drawing | None:
        """What the animation draws for the item (None: nothing of its own)."""
        return None

    def payload_mass(self, item: Any) -> float:
        """Mass (kg) the part adds at the tip (0 for what is not a payload)."""
        return 0.0
