"""The beam: material, cross-section and structural damping.

A :class:`Beam` describes a uniform Euler-Bernoulli beam per unit length; its
length is not a property of the beam but of the :class:`~varbeam.model.profiles.Profile`
that prescribes L(t).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["Beam", "RayleighDamping"]


@dataclass(frozen=True)
class RayleighDamping:
    """Damping matrix D = mass_coefficient * M_ee + stiffness_coefficient * K_ee.

    Applied to the elastic coordinates only (the rigid motion is undamped).

    Parameters
    ----------
    mass_coefficient : float
        Coefficient of the elastic mass matrix (1/s), >= 0.
    stiffness_coefficient : float
        Coefficient of the elastic stiffness matrix (s), >= 0.
    """

    mass_coefficient: float = 0.0
    stiffness_coefficient: float = 0.0

    def __post_init__(self) -> None:
        for name in ("mass_coefficient", "stiffness_coefficient"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"damping.{name} must be finite and >= 0, got {value}")

    @property
    def active(self) -> bool:
        return self.mass_coefficient > 0.0 or self.stiffness_coefficient > 0.0


@dataclass(frozen=True)
class Beam:
    """A uniform planar beam.

    Parameters
    ----------
    density : float
        Mass density rho (kg/m^3).
    youngs_modulus : float
        Young's modulus E (Pa).
    area : float
        Cross-section area A (m^2).
    second_moment : float
        Second moment of area I about the bending axis (m^4).
    damping : RayleighDamping
        Structural damping, off by default (its stiffness part uses the linear stiffness).
    strain : {"linear", "quadratic"}
        Axial strain measure in the floating frame: the paper's linear u_X, or the
        second-order u_X + w_X^2 / 2, which lets tension and spin stiffen the beam.
    """

    density: float
    youngs_modulus: float
    area: float
    second_moment: float
    damping: RayleighDamping = field(default_factory=RayleighDamping)
    strain: str = "linear"

    def __post_init__(self) -> None:
        for name in ("density", "youngs_modulus", "area", "second_moment"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"beam.{name} must be finite and > 0, got {value}")
        if self.strain not in ("linear", "quadratic"):
            raise ValueError(f"beam.strain must be 'linear' or 'quadratic', got {self.strain!r}")

    @classmethod
    def circular(
        cls,
        radius: float,
        density: float,
        youngs_modulus: float,
        damping: RayleighDamping | None = None,
        strain: str = "linear",
    ) -> Beam:
        """A beam of solid circular section of ``radius`` (m)."""
        if not (math.isfinite(radius) and radius > 0.0):
            raise ValueError(f"beam.radius must be finite and > 0, got {radius}")
        return cls(
            density=density,
            youngs_modulus=youngs_modulus,
            area=math.pi * radius**2,
            second_moment=math.pi * radius**4 / 4.0,
            damping=damping or RayleighDamping(),
            strain=strain,
        )

    @property
    def mass_per_length(self) -> float:
        """rho A (kg/m)."""
        return self.density * self.area

    @property
    def bending_stiffness(self) -> float:
        """E I (N m^2)."""
        return self.youngs_modulus * self.second_moment

    @property
    def axial_stiffness(self) -> float:
        """E A (N)."""
        return self.youngs_modulus * self.area

    def buckling_load(self, length, effective_length_factor: float = 1.0):
        """Euler load pi^2 E I / (K L)^2 (N) at ``length`` L (m, a float or an array):
        the compression beyond which the straight shape is unstable. K = 1 pin-ended
        (the default), K = 2 clamped-free."""
        return math.pi**2 * self.bending_stiffness / (effective_length_factor * length) ** 2

    def cantilever_bending_frequency(self, length: float, mode: int = 1) -> float:
        """Euler-Bernoulli clamped-free bending frequency (rad/s) of ``mode`` at ``length`` (m)."""
        roots = (1.8751040687119611, 4.6940911329741746, 7.8547574382376126, 10.995540734875467)
        beta_l = roots[mode - 1] if mode <= len(roots) else (mode - 0.5) * math.pi
        return beta_l**2 * math.sqrt(self.bending_stiffness / (self.mass_per_length * length**4))

    def cantilever_axial_frequency(self, length: float, mode: int = 1) -> float:
        """Clamped-free axial frequency (rad/s) of ``mode`` at ``length`` (m)."""
        return (
            (mode - 0.5)
            * math.pi
            * math.sqrt(self.axial_stiffness / (self.mass_per_length * length**2))
        )
