"""Every limit a test motion must hold, listed once (issue 16).

Each :class:`Limit` says what it bounds, in which unit, what bounds it, where the optimizer
imposes it and which results.json keys carry it; :func:`state` says whether a measured use of a
bound is violated, active or neither. The 1 ms verification (:func:`motion.solver.verify`), the
report's limit table and its independent re-check (``altplan.report``) all iterate over
:data:`JOINT_LIMITS` and share the tolerances below, so a limit added here (with its
constraint in :mod:`motion.objective`) appears everywhere it must.
"""

from __future__ import annotations

from dataclasses import dataclass

# A limit exceeded by more than 0.1 % at 1 ms is violated (the solver aims for no overshoot at
# all: motion.solver.optimize rescales its limits until the 1 ms peaks land under them).
VIOLATION_TOLERANCE = 1e-3
ACTIVE_FRACTION = 0.99  # a limit is "active" from 99 % of its bound (docs/results.md)


@dataclass(frozen=True)
class Limit:
    """One per-joint limit of a test motion."""

    key: str  # the report's column and cell key
    name: str  # in messages ("<joint> <name> ...") and the report's notes
    unit: str  # of the value shown
    value_key: str  # results.json, per case: the measured value per joint
    bound_key: str | None  # results.json, inputs.joints: the bound (None: see ``bound``)
    bound: str  # what bounds it, in words
    constraint: str  # where the optimizer imposes it
    margin: bool = False  # the value is a distance to the bound (angle), not a peak under it
    shown: bool = True  # a column of the report's limit table


JOINT_LIMITS = (
    Limit("torque", "torque", "% of τ_max", "peak_torque_ratio", "torque_margin",
          "the torque cap (robot maximum or gearbox repeated peak) times the torque margin",
          "Shortest, Reach: windowed peaks, hard; Equalize: the overrun penalty, Eq. (36)"),
    Limit("speed", "speed", "% of q̇_max", "peak_speed_ratio", None, "q̇_max (100 %)",
          "linear in the control points, Eqs. (29)-(33)"),
    Limit("rate", "torque rate", "N·m/s", "peak_torque_rate_Nm_s", "torque_rate_max_Nm_s",
          "motion.torque_rate_max_Nm_s", "windowed forward differences, hard"),
    # the torque column shows it: the cap is at most the momentary maximum
    Limit("momentary", "momentary torque", "N·m", "peak_torque_ratio", "momentary_torque_Nm",
          "the gearbox's momentary maximum (never in a cycle)",
          "below the torque cap, which is at most the momentary maximum", shown=False),
    Limit("avg_torque", "average torque", "N·m", "avg_torque_Nm", "avg_torque_max_Nm",
          "the gearbox catalogue's average torque, Eq. (8)", "log tau_eq, hard"),
    Limit("avg_speed", "average speed", "rpm", "avg_speed_rpm", "avg_speed_max_rpm",
          "the gearbox catalogue's average output speed, Eq. (9)", "linear in the speed integral"),
    Limit("angle", "angle", "deg to the nearer limit", "angle_margin_deg", None,
          "q_min, q_max", "bounds on the control points, Eq. (30)", margin=True),
)


def by_key(key: str) -> Limit:
    return next(lim for lim in JOINT_LIMITS if lim.key == key)


def state(used: float) -> str:
    """``"viol"`` beyond :data:`VIOLATION_TOLERANCE`, ``"active"`` from
    :data:`ACTIVE_FRACTION` of the bound, else ``""``; ``used`` is value / bound (for a margin
    limit, 1 - margin / range: 1 at the limit)."""
    if used > 1.0 + VIOLATION_TOLERANCE:
        return "viol"
    return "active" if used >= ACTIVE_FRACTION else ""
