"""How the beam root is held: the guide through which the beam is fed.

Both supports clamp the beam in a guide that turns with the body frame (the
paper's cantilever reference condition u = w = dw/dX = 0 at X = 0). They differ in
what holds the guide.
"""

from __future__ import annotations

from dataclasses import dataclass

from .profiles import Profile

__all__ = ["HubSupport", "PinSupport", "Support"]


@dataclass(frozen=True)
class PinSupport:
    """Massless guide pinned at the origin: R = 0, the body angle theta is free.

    This is the paper's pendulum (its Eq. 31). The pin force comes from the
    Lagrange multipliers of the constraint R = 0.
    """

    kind: str = "pin"


@dataclass(frozen=True)
class HubSupport:
    """Guide on a hub at the origin that turns with a prescribed angle theta(t).

    Parameters
    ----------
    angle : Profile
        theta(t) (rad), e.g. :class:`~varbeam.model.profiles.SpinUp`.
    """

    angle: Profile
    kind: str = "hub"


Support = PinSupport | HubSupport
