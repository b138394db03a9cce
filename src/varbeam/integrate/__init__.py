"""Time integration of the assembled constrained system.

One abstract :class:`Stepper` (:mod:`.base`), one method per module
(:mod:`.generalized_alpha`, :mod:`.radau_minimal`) and a driver
(:mod:`.driver`) that samples output and keeps partial results.
"""

from .base import IntegratorStats, StepFailure, Stepper, StopIntegration
from .driver import Observer, RawSolution, integrate
from .generalized_alpha import GeneralizedAlpha, GeneralizedAlphaOptions
from .radau_minimal import MinimalRadau, RadauOptions

__all__ = [
    "GeneralizedAlpha",
    "GeneralizedAlphaOptions",
    "IntegratorStats",
    "MinimalRadau",
    "Observer",
    "RadauOptions",
    "RawSolution",
    "StepFailure",
    "Stepper",
    "StopIntegration",
    "integrate",
]
