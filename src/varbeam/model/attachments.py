"""What hangs at the beam tip: a point mass or a rigid body on a pin.

Both ride with the tip material point (the tip is a material point of the beam,
it moves outward with dL/dt).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["TipAttachment", "TipBody", "TipMass"]


@dataclass(frozen=True)
class TipMass:
    """A point mass fixed to the beam tip (payload of a crane or elevator rope).

    Parameters
    ----------
    mass : float
        Mass (kg), > 0.
    """

    mass: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mass) and self.mass > 0.0):
            raise ValueError(f"loads.tip_mass must be finite and > 0 kg, got {self.mass}")


@dataclass(frozen=True)
class TipBody:
    """A rigid body attached to the beam tip by a frictionless pin joint.

    Parameters
    ----------
    mass : float
        Mass (kg), > 0.
    inertia : float
        Moment of inertia about the centre of mass (kg m^2), > 0.
    offset : float
        Distance from the tip pin to the centre of mass (m), >= 0.
    angle : float
        Initial absolute angle of the pin-to-centre line from the inertial X axis (rad).
    angular_velocity : float
        Initial absolute angular velocity (rad/s).
    """

    mass: float
    inertia: float
    offset: float
    angle: float = -math.pi / 2.0
    angular_velocity: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mass) and self.mass > 0.0):
            raise ValueError(f"tip_body.mass must be finite and > 0 kg, got {self.mass}")
        if not (math.isfinite(self.inertia) and self.inertia > 0.0):
            raise ValueError(f"tip_body.inertia must be finite and > 0 kg m^2, got {self.inertia}")
        if not (math.isfinite(self.offset) and self.offset >= 0.0):
            raise ValueError(f"tip_body.offset must be finite and >= 0 m, got {self.offset}")
        for name in ("angle", "angular_velocity"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"tip_body.{name} must be finite")


TipAttachment = TipMass | TipBody
