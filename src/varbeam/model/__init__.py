"""Model description: beam, length profile, support, loads, payload.

This layer says what is simulated; :mod:`varbeam.formulation` turns it into
equations of motion.
"""

from .attachments import TipAttachment, TipBody, TipMass
from .beam import Beam, RayleighDamping
from .loads import TipLoad
from .profiles import (
    ConstantRate,
    LengthProfile,
    Profile,
    SmoothRamp,
    SpinUp,
    Tabulated,
    UserFunction,
    first_time_below,
)
from .support import HubSupport, PinSupport, Support, TrolleySupport
from .system_model import MAX_ELEMENTS, BeamModel, InitialState

__all__ = [
    "MAX_ELEMENTS",
    "Beam",
    "BeamModel",
    "ConstantRate",
    "HubSupport",
    "InitialState",
    "LengthProfile",
    "PinSupport",
    "Profile",
    "RayleighDamping",
    "SmoothRamp",
    "SpinUp",
    "Support",
    "Tabulated",
    "TipAttachment",
    "TipBody",
    "TipLoad",
    "TipMass",
    "TrolleySupport",
    "UserFunction",
    "first_time_below",
]
