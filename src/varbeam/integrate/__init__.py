"""Time integration of the assembled constrained system.

One abstract :class:`Stepper` (:mod:`.base`), one method per module
(:mod:`.generalized_alpha`, :mod:`.radau_minimal`) and a driver
(:mod:`.driver`) that samples output and keeps partial results.
"""

from varbeam.integrate.base import IntegratorStats, StepFailure, Stepper, StopIntegration
from varbeam.integrate.driver import Observer, RawSolution, integrate
from varbeam.integrate.generalized_alpha import GeneralizedAlpha, GeneralizedAlphaOptions
from varbeam.integrate.interrupt import InterruptFlag

__all__ = [
    "GeneralizedAlpha",
    "GeneralizedAlphaOptions",
    "IntegratorStats",
    "InterruptFlag",
    "MinimalRadau",
    "Observer",
    "RadauOptions",
    "RawSolution",
    "StepFailure",
    "Stepper",
    "StopIntegration",
    "integrate",
]


def __getattr__(name: str):
    # the Radau path pulls in scipy.integrate: load it only when asked for
    if name in ("MinimalRadau", "RadauOptions"):
        from varbeam.integrate import radau_minimal

        return getattr(radau_minimal, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
