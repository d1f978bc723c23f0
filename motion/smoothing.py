"""The solve's ``|omega|``, exact or smoothed (:class:`motion.load.LoadModel`)."""

from __future__ import annotations

import numpy as np


def smooth_abs(v, eps):
    """``(|v|, d|v|/dv)``, or with ``eps`` (per joint, broadcast over the time axis) the smooth
    ``v^2 / sqrt(v^2 + eps^2)`` and its derivative: zero at rest, below ``|v|`` by at most
    ``0.31 eps`` (at ``|v| ~ 0.8 eps``) and by ``eps^2 / (2 |v|)`` at speed.
    (``sqrt(v^2 + eps^2) - eps`` is ``eps`` below ``|v|`` at every speed: 2 % of a slow
    joint's AF on the paper robot.)

    Why: a joint that rests (``omega = 0`` over part of the cycle, control points equal) while
    its torque is high puts the AF on the kink of ``|omega|``, and the minimisers of an AF go
    there. Robustness seed 33 case02 (UR10, 6.4 kg, 2.9 s), the band of
    :func:`motion.ranges.closest` from the uniform motion: at m = 17 its end had three joints at
    rest on 1e-10 rad/s, where d log AF / dx was off by up to 12 % of the central difference.
    With ``eps = 1e-3`` of each joint's speed limit, that band at m = 31 on seed 33's UR10 cases
    02, 06, 11 and 14: converged in 343, 370, 427 and 476 iterations (3.63x, 74.1x, 2.79x,
    12.1x apart), against 939, 1315 (converged) and 500, 500 (the limit, not converged) with
    the exact ``|omega|`` (benchmarks.md)."""
    if eps is None:
        return np.abs(v), np.sign(v)
    v2, e2 = v * v, eps * eps
    r = np.sqrt(v2 + e2)
    return v2 / r, v * (v2 + 2 * e2) / (r * r * r)
