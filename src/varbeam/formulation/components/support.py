"""Supports: prescribed coordinates C(t, q) = q[index] - b(t) = 0.

Every support of the root guide prescribes some of the frame's coordinates:

* the pin (the paper's Eq. 31): R = 0;
* the hub: R = 0 and theta = theta(t);
* the trolley: R = (x(t), y(t)), and theta(t) too when it carries a hub.

Their multipliers lambda are the reactions: the force of the support on the beam is
-lambda over the R rows (N), the hub torque -lambda over the theta row (N m), and
their power is -lambda . b'(t) (the work of a moving trolley or a driven hub).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ...jit import kernel
from .base import TD_SUPPORT
from .profiles import ProfileSet, profile_eval

__all__ = ["SupportOperators", "support_time_data"]


class SupportOperators(NamedTuple):
    """The prescribed coordinates: their q ``index`` (nc,) and the ``profiles`` b(t)."""

    index: np.ndarray
    profiles: ProfileSet


@kernel(inline=True)
def support_time_data(op: SupportOperators, t: float, td: np.ndarray) -> bool:
    """Write b, b', b'' at t (s) into ``td`` (after the length); False outside a table."""
    nc = op.index.size
    ok = True
    for l in range(nc):
        b, bd, bdd, defined = profile_eval(op.profiles, l, t)
        td[TD_SUPPORT + l] = b
        td[TD_SUPPORT + nc + l] = bd
        td[TD_SUPPORT + 2 * nc + l] = bdd
        ok = ok and defined
    return ok
