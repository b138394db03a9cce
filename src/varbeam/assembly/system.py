"""Assembly: a :class:`~varbeam.model.BeamModel` turned into a constrained system of parts.

The assembled system is the index-3 DAE

    F(t, q, qdot, qddot) + C_q^T lambda = 0,     C(t, q) = q[prescribed] - b(t) = 0,

that the integrators of :mod:`varbeam.integrate` advance. F is the sum of the present
parts' generalized forces (:mod:`.components`, listed by :mod:`.components.registry`);
the support prescribes some frame coordinates.

:func:`assemble` lays out the named coordinate blocks the parts own, packs every
part's constant operators once into a :class:`~.compiled.CompiledSystem` of plain
arrays (its kernels in :mod:`.compiled`, the saddle-point solves in :mod:`.solve`,
the static start in :mod:`.statics`). ``AssembledSystem`` is the contract between
the parts and the integration; an integrator needs nothing else, and this module
re-exports what it uses of the layers below.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from varbeam.assembly.compiled import (
    LENGTH_UNDEFINED,
    SUPPORT_UNDEFINED,
    TIME_OK,
    CompiledSystem,
    SolverLayout,
    evaluate_time,
    system_residual,
    system_tangent,
)
from varbeam.assembly.solve import (
    dense_jacobian,
    refine_solution,
    solve_accelerations,
    solve_iteration,
    sparse_jacobian,
    workspace,
)
from varbeam.assembly.statics import static_elastic_state
from varbeam.discretisation.coordinates import CoordinateMap
from varbeam.discretisation.linalg import SOLVE_OK
from varbeam.discretisation.shape_functions import DOFS_PER_NODE
from varbeam.discretisation.shape_integrals import ShapeIntegrals, shape_integrals
from varbeam.jit import ensure_fresh
from varbeam.model import BeamModel
from varbeam.parts.base import TD_L, TD_LD, TD_LDD, TD_SUPPORT, Workspace
from varbeam.parts.part import PackContext, Part
from varbeam.parts.profiles import encode_profiles
from varbeam.parts.registry import parts_of
from varbeam.parts.support import SupportOperators
from varbeam.parts.tip_point import pack_tip_point, tip_offset

__all__ = [
    "LENGTH_UNDEFINED",
    "SUPPORT_UNDEFINED",
    "TD_L",
    "TD_SUPPORT",
    "TIME_OK",
    "AssembledSystem",
    "CompiledSystem",
    "Forces",
    "SolverLayout",
    "Workspace",
    "assemble",
    "coordinate_count",
    "dense_jacobian",
    "evaluate_time",
    "refine_solution",
    "solve_accelerations",
    "solve_iteration",
    "system_residual",
    "system_tangent",
    "tip_offset",
]

#: Numbers of beam coefficients (15 vectors of 1 + n_elastic a sample) that
#: :meth:`AssembledSystem.power_series` holds at once: 32 MB.
_POWER_BLOCK = 1 << 22

#: Order of the named coordinates in a prescribed-coordinate support.
_FRAME_NAMES = {
    "frame.R_x": ("frame.R", 0),
    "frame.R_y": ("frame.R", 1),
    "frame.theta": ("frame.theta", 0),
}


def coordinate_map(model: BeamModel, integrals: ShapeIntegrals) -> CoordinateMap:
    """The named coordinate blocks of a model: each part's own, in assembly order."""
    blocks = [
        block for part, item in parts_of(model) for block in part.coordinates(item, integrals)
    ]
    return CoordinateMap(tuple(blocks))


class MeshSize(NamedTuple):
    """What a part's ``coordinates`` reads of the shape integrals: the mesh's size."""

    elements: int
    n_coordinates: int


def coordinate_count(model: BeamModel) -> int:
    """Number of coordinates of the full (nodal) model, without building its integrals."""
    mesh = MeshSize(model.elements, DOFS_PER_NODE * model.elements)
    return sum(size for part, item in parts_of(model) for _, size in part.coordinates(item, mesh))


def prescribed_coordinates(model: BeamModel, coords: CoordinateMap) -> tuple[np.ndarray, list]:
    """q indices and profiles of the coordinates the parts prescribe (the support's)."""
    index, profiles = [], []
    for part, item in parts_of(model):
        for name, profile in part.prescribed(item).items():
            block, offset = _FRAME_NAMES[name]
            index.append(coords.index(block) + offset)
            profiles.append(profile)
    return np.array(index, dtype=np.int64), profiles


def _pack(
    model: BeamModel, integrals: ShapeIntegrals, coords: CoordinateMap
) -> tuple[CompiledSystem, dict[str, tuple]]:
    """The system's constant data for the kernels, and each part's operators by name
    (raises NotImplementedError for a profile the kernels cannot evaluate)."""
    ne = integrals.n_coordinates
    nq = coords.size
    e0 = coords.index("beam.e")
    elastic = set(range(e0, e0 + ne))
    border = np.array([i for i in range(nq) if i not in elastic], dtype=np.int64)
    border_position = -np.ones(nq, dtype=np.int64)
    border_position[border] = np.arange(border.size)
    prescribed, profiles = prescribed_coordinates(model, coords)
    free = np.setdiff1d(np.arange(nq), prescribed).astype(np.int64)
    if np.any(border_position[prescribed] < 0):
        raise NotImplementedError("a support can prescribe frame coordinates only")
    prescribed_border = border_position[prescribed].astype(np.int64)
    free_border = np.setdiff1d(np.arange(border.size), prescribed_border).astype(np.int64)
    ir, ith = coords.index("frame.R"), coords.index("frame.theta")
    banded = not integrals.is_reduced
    kb = integrals.half_bandwidth if banded else max(ne - 1, 0)
    gravity = np.array(model.gravity, dtype=float)
    tip = pack_tip_point(
        np.asarray(integrals.tip),
        gravity,
        e0,
        ir,
        ith,
        int(border_position[ir]),
        int(border_position[ith]),
    )
    ctx = PackContext(integrals, coords, border_position, int(kb), gravity, tip)
    operators = {}
    for part, item in parts_of(model):
        op = part.pack(item, ctx)
        if op is not None:
            operators[part.name] = op
    layout = SolverLayout(
        n_coordinates=int(nq),
        n_multipliers=int(prescribed.size),
        n_elastic=int(ne),
        half_bandwidth=int(kb),
        banded=bool(banded),
        e0=int(e0),
        border=border,
        prescribed=prescribed,
        prescribed_border=prescribed_border,
        free_border=free_border,
    )
    compiled = CompiledSystem(
        layout=layout,
        border_position=border_position,
        free=free,
        length=encode_profiles([model.length]),
        support=SupportOperators(prescribed, encode_profiles(profiles)),
        parts=tuple(operators.values()),
        tip=tip,
    )
    return compiled, operators


@dataclass
class Forces:
    """F(t, q, qdot, qddot) and, if asked, its Jacobians dF/dq, dF/dv, dF/da (dense).

    With the residual come what the parts' post-processing reads of it: the time data
    ``td`` it was evaluated with, the beam kernel's coefficient vectors and scalars,
    a payload's force on the tip and the parts' operators by name (whose scratch holds
    what their kernels left, valid until the next evaluation).
    """

    residual: np.ndarray
    dq: np.ndarray | None = None
    dv: np.ndarray | None = None
    da: np.ndarray | None = None
    tip_force: np.ndarray | None = None  # a payload's force on the beam tip, body frame (N)
    td: np.ndarray | None = None
    beam_vectors: np.ndarray | None = None
    beam_scalars: np.ndarray | None = None
    operators: dict | None = None
    outputs: dict | None = None  # each part's kernel outputs, by name (power_series)


@dataclass
class AssembledSystem:
    """The equations of one model in one discretisation (full or reduced).

    Attributes
    ----------
    model : BeamModel
        The model it was assembled from.
    integrals : ShapeIntegrals
        Constant shape integrals (nodal, or projected on a reduction basis).
    coordinates : CoordinateMap
        The named blocks of q.
    label : str
        ``full`` or ``cms-B-A``.
    compiled : CompiledSystem
        The kernels' data.
    cache : dict
        What the layers above derive from this system, by their own keys (the
        linearisations and frequency tables of :mod:`varbeam.assembly.modes`): a
        system does not change once assembled, so they stay valid for its lifetime.
    """

    model: BeamModel
    integrals: ShapeIntegrals
    coordinates: CoordinateMap
    label: str = "full"
    compiled: CompiledSystem = field(init=False, repr=False)
    operators: dict = field(init=False, repr=False)
    _ws: Workspace = field(init=False, repr=False)
    _static: np.ndarray | None = field(default=None, init=False, repr=False)
    cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        ensure_fresh("assembly")
        self.compiled, self.operators = _pack(self.model, self.integrals, self.coordinates)
        self._ws = workspace(self.compiled)

    @property
    def parts(self) -> tuple[tuple[Part, object], ...]:
        """(part, model item) of every part of the system, in assembly order."""
        return parts_of(self.model)

    # -- sizes -------------------------------------------------------------
    @property
    def n_coordinates(self) -> int:
        return self.coordinates.size

    @property
    def n_multipliers(self) -> int:
        return self.compiled.layout.n_multipliers

    @property
    def n_elastic(self) -> int:
        return self.integrals.n_coordinates

    @property
    def prescribed(self) -> np.ndarray:
        """Indices of the coordinates fixed by the support (the constraint rows)."""
        return self.compiled.support.index

    @property
    def free(self) -> np.ndarray:
        """Indices of the coordinates not fixed by the support (minimal coordinates)."""
        return self.compiled.free

    def workspace(self) -> Workspace:
        """New scratch arrays for the kernels of this system."""
        return workspace(self.compiled)

    # -- time-dependent data ---------------------------------------------
    def time_data(self, t: float, ws: Workspace | None = None) -> np.ndarray:
        """L, L', L'' and the support's b, b', b'' at t (s); raises outside a table."""
        ws = ws or self._ws
        status = evaluate_time(self.compiled.length, self.compiled.support, float(t), ws.td)
        if status == LENGTH_UNDEFINED:
            self.model.length.evaluate(t)  # raises the profile's own error
        elif status == SUPPORT_UNDEFINED:
            for profile in self.model.support.prescribed().values():
                profile.evaluate(t)
        if status != TIME_OK:
            raise ValueError(f"a profile is not defined at t = {t} s")
        return ws.td

    def length_state(self, t: float) -> tuple[float, float, float]:
        """(L (m), dL/dt (m/s), d2L/dt2 (m/s^2)) at time t (s)."""
        return self.model.length.evaluate(t)

    def prescribed_motion(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Values, rates and accelerations of the prescribed coordinates at t."""
        nc = self.n_multipliers
        td = self.time_data(t)
        s = TD_SUPPORT
        return td[s : s + nc].copy(), td[s + nc : s + 2 * nc].copy(), td[s + 2 * nc :].copy()

    # -- the DAE -------------------------------------------------------------
    def forces(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        a: np.ndarray,
        jacobian: bool | str = False,
        length: float | None = None,
        sparse: bool = False,
    ) -> Forces:
        """F(t, q, qdot, qddot) and, if asked, its Jacobians, from the kernels.

        ``jacobian``: True for dF/dq, dF/dv, dF/da; ``"mass"`` for dF/da only;
        ``"modal"`` for dF/dq and dF/da (a linearisation). The Jacobians are dense
        arrays, or SciPy CSR matrices with ``sparse`` (fine meshes). With ``length``
        (m) the beam is held at that length (L' = L'' = 0) instead of its profile's at t.
        """
        cs, ws = self.compiled, self._ws
        td = self.time_data(t, ws)
        if length is not None:
            td[TD_L], td[TD_LD], td[TD_LDD] = float(length), 0.0, 0.0
        q, v, a = (np.ascontiguousarray(x, dtype=float) for x in (q, v, a))
        system_residual(cs.parts, float(t), td, q, v, a, ws.forces)
        out = Forces(
            ws.forces.res.copy(),
            tip_force=ws.forces.tip_scal[:2].copy(),
            td=td.copy(),
            beam_vectors=ws.forces.beam_vec.copy(),
            beam_scalars=ws.forces.beam_scal.copy(),
            operators=self.operators,
        )
        if not jacobian:
            return out
        weights = {"dq": (1.0, 0.0, 0.0), "dv": (0.0, 1.0, 0.0), "da": (0.0, 0.0, 1.0)}
        for name, (cq, cv, ca) in weights.items():
            if (jacobian == "mass" and name != "da") or (jacobian == "modal" and name == "dv"):
                continue
            system_tangent(cs.parts, float(t), td, q, v, a, cq, cv, ca, ws.forces)
            setattr(out, name, (sparse_jacobian if sparse else dense_jacobian)(cs, ws))
        return out

    def constraint(self, t: float, q: np.ndarray) -> np.ndarray:
        """C(t, q) = q[prescribed] - b(t)."""
        return np.asarray(q)[self.prescribed] - self.prescribed_motion(t)[0]

    def constraint_jacobian(self, t: float, q: np.ndarray) -> np.ndarray:
        """C_q (constant selector matrix, shape (n_multipliers, n_coordinates))."""
        out = np.zeros((self.n_multipliers, self.n_coordinates))
        out[np.arange(self.n_multipliers), self.prescribed] = 1.0
        return out

    # -- power balance -----------------------------------------------------
    def power_balance(
        self, t: float, q: np.ndarray, v: np.ndarray, a: np.ndarray, lam: np.ndarray
    ) -> dict[str, float]:
        """Terms of dE/dt (W) at one consistent state: dE/dt = feed + support + load - damping.

        E is the energy of the beam and its payload (kinetic, strain, gravity). Each
        part reports its own terms (:meth:`.components.part.Part.power`): ``feed``
        enters through the root with the material (the beam's, plus the tip
        attachments' share), ``load`` is the power of applied loads, ``damping`` the
        dissipation; ``support`` is the power of the support reactions (a driven hub,
        a moving trolley). Every term but ``damping`` adds to ``total``.
        """
        rows = (np.asarray(x, dtype=float)[None] for x in (q, v, a, lam))
        return {k: float(x[0]) for k, x in self.power_series(np.array([t]), *rows).items()}

    def power_series(
        self, t: np.ndarray, q: np.ndarray, v: np.ndarray, a: np.ndarray, lam: np.ndarray
    ) -> dict[str, np.ndarray]:
        """The terms of :meth:`power_balance` (W) at k consistent states, shape (k,) each.

        One residual evaluation per sample (the kernels leave what the parts read); the
        parts then evaluate their terms for a block of samples at once, as matrix
        products instead of k matrix-vector products (this was most of the cost of a
        result). Blocks hold at most :data:`_POWER_BLOCK` numbers of beam coefficients.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        q, v, a, lam = (np.ascontiguousarray(np.atleast_2d(x), dtype=float) for x in (q, v, a, lam))
        k = t.size
        cs, ws = self.compiled, self._ws
        fs = ws.forces
        terms = {
            "feed": np.zeros(k),
            "support": -np.einsum("ij,ij->i", lam, v[:, self.prescribed]),
            "load": np.zeros(k),
            "damping": np.zeros(k),
        }
        parts = self.parts
        kept = {
            part.name: part.outputs(item, self.operators.get(part.name)) for part, item in parts
        }
        block = max(1, _POWER_BLOCK // max(fs.beam_vec.size, 1))
        for start in range(0, k, block):
            stop = min(k, start + block)
            n = stop - start
            td = np.empty((n, ws.td.size))
            tip = np.empty((n, 2))
            vectors = np.empty((n, *fs.beam_vec.shape))
            scalars = np.empty((n, *fs.beam_scal.shape))
            outputs = {
                name: tuple(np.empty((n, *x.shape)) for x in arrays)
                for name, arrays in kept.items()
            }
            for j in range(n):
                i = start + j
                td[j] = self.time_data(t[i], ws)
                system_residual(cs.parts, float(t[i]), ws.td, q[i], v[i], a[i], fs)
                tip[j] = fs.tip_scal[:2]
                vectors[j] = fs.beam_vec
                scalars[j] = fs.beam_scal
                for name, arrays in kept.items():
                    for copy, x in zip(outputs[name], arrays, strict=True):
                        copy[j] = x
            forces = Forces(
                fs.res,
                tip_force=tip,
                td=td,
                beam_vectors=vectors,
                beam_scalars=scalars,
                operators=self.operators,
                outputs=outputs,
            )
            rows = slice(start, stop)
            for part, item in parts:
                power = part.power(item, self, t[rows], q[rows], v[rows], forces)
                for name, value in power.items():
                    terms.setdefault(name, np.zeros(k))[rows] += value
        terms["total"] = sum(x for key, x in terms.items() if key != "damping") - terms["damping"]
        return terms

    # -- initial state ---------------------------------------------------
    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """q(0), qdot(0) at the initial angle and rate (and the support's b(0), b'(0)).

        ``initial.state = "undeformed"``: the beam straight in its frame (e = 0), at rest
        in it (edot = 0). ``"static"``: edot = 0 and e such that the elastic
        accelerations vanish too, see :meth:`static_elastic_state`.
        """
        q, v = self._rigid_initial_state()
        if self.model.initial.state == "static":
            if self._static is None:
                self._static = self.static_elastic_state(q, v)
            q = self._static.copy()
        return q, v

    def static_elastic_state(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """q with the elastic coordinates in equilibrium at t = 0 (see :mod:`.statics`)."""
        return static_elastic_state(self, q, v)

    def _rigid_initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """q(0), qdot(0) with the beam straight and at rest in its frame."""
        q = np.zeros(self.n_coordinates)
        v = np.zeros(self.n_coordinates)
        model = self.model
        ith = self.coordinates.index("frame.theta")
        q[ith], v[ith] = model.initial.theta, model.initial.theta_rate
        for part, item in self.parts:
            part.initial_state(item, self.coordinates, q, v)
        b, bd, _ = self.prescribed_motion(0.0)
        q[self.prescribed], v[self.prescribed] = b, bd
        return q, v

    def consistent_acceleration(
        self, t: float, q: np.ndarray, v: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Accelerations and multipliers that satisfy the equations at (t, q, v)."""
        cs, ws = self.compiled, self._ws
        td = self.time_data(t, ws)
        nq = cs.layout.n_coordinates
        q, v = (np.ascontiguousarray(x, dtype=float) for x in (q, v))
        status = solve_accelerations(cs, ws, float(t), td, q, v, np.zeros(nq))
        if status != SOLVE_OK:
            raise np.linalg.LinAlgError(f"singular mass matrix at t = {t:.6g} s")
        return ws.sol[:nq].copy(), ws.sol[nq:].copy()


def assemble(
    model: BeamModel,
    integrals: ShapeIntegrals | None = None,
    label: str = "full",
) -> AssembledSystem:
    """Assemble the constrained system of ``model``.

    Parameters
    ----------
    model : BeamModel
        The physical model.
    integrals : ShapeIntegrals, optional
        Shape integrals to use (for instance a reduced set from
        :func:`varbeam.discretisation.reduction.reduce`); by default the full nodal
        integrals of ``model.elements`` elements.
    label : str
        Name of the discretisation (``full``, ``cms-B-A``).

    Raises
    ------
    NotImplementedError
        If a profile of the model cannot run in the kernels (a UserFunction).
    """
    if integrals is None:
        integrals = shape_integrals(model.elements)
    elif integrals.elements != model.elements:
        raise ValueError("the shape integrals were built for another mesh")
    return AssembledSystem(model, integrals, coordinate_map(model, integrals), label)
