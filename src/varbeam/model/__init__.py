"""Model description: beam, length profile, support, loads, payload.

This layer says what is simulated; :mod:`varbeam.assembly` turns it into
equations of motion.
"""

from varbeam.model.attachments import TipAttachment, TipBody, TipMass
from varbeam.model.beam import Beam, RayleighDamping
from varbeam.model.loads import TipLoad
from varbeam.model.profiles import (
    SMOOTHING_POINTS,
    ConstantRate,
    LengthProfile,
    Profile,
    SmoothRamp,
    SpinUp,
    Tabulated,
    UserFunction,
    first_time_below,
)
from varbeam.model.support import HubSupport, PinSupport, Support, TrolleySupport
from varbeam.model.system_model import MAX_ELEMENTS, BeamModel, InitialState

__all__ = [
    "MAX_ELEMENTS",
    "SMOOTHING_POINTS",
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
