"""Every limit a test motion must hold, listed once (issue 16).

Each :class:`Limit` says what it bounds, in which unit, what bounds it, where the optimizer
imposes it, which results.json keys carry it, how the 1 ms verification measures it
(:meth:`Limit.used`) and how the report shows it; :func:`state` says whether a share of a bound
is violated, active or neither. The 1 ms verification (:func:`motion.verification.verify`), the
report's limit table and its independent re-check from the CSVs (``altplan.report``: the
re-check computes each value its own way, for the limits it knows) iterate over
:data:`JOINT_LIMITS` and share the tolerances below: a new limit is one entry here, plus its
constraint in :mod:`motion.objective` (and its field in the verification and results.json).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

# A limit exceeded by more than 0.1 % at 1 ms is violated (the solver aims for no overshoot at
# all: motion.solver.optimize rescales its limits until the 1 ms peaks land under them).
VIOLATION_TOLERANCE = 1e-3
ACTIVE_FRACTION = 0.99  # a limit is "active" from 99 % of its bound (docs/results.md)


@dataclass(frozen=True)
class Measured:
    """One motion's per-joint measurements at 1 ms and their bounds
    (motion.verification.verify)."""

    tau_ratio: np.ndarray  # peak |tau| / tau_max
    allowed_ratio: np.ndarray  # the torque margin
    speed_ratio: np.ndarray  # peak |qd| / qd_max
    rate_Nm_s: np.ndarray  # peak |d tau / dt|
    rate_max_Nm_s: np.ndarray  # inf: no bound
    peak_Nm: np.ndarray  # peak |tau|
    momentary_Nm: np.ndarray
    teq_Nm: np.ndarray  # Eq. (8)
    teq_max_Nm: np.ndarray
    weq_rad_s: np.ndarray  # Eq. (9)
    weq_max_rad_s: np.ndarray
    margin_rad: np.ndarray  # to the nearer angle limit (negative: outside)
    span_rad: np.ndarray  # q_max - q_min
    speed_allowed: np.ndarray  # the speed margin (fraction of qd_max)
    qdd_peak: np.ndarray  # peak |qdd| [rad/s^2]
    qdd_max: np.ndarray  # inf: no bound
    jerk_peak: np.ndarray  # peak |d qdd / dt| [rad/s^3]
    jerk_max: np.ndarray


@dataclass(frozen=True)
class Limit:
    """One per-joint limit of a test motion."""

    key: str  # the report's cell key
    name: str  # in messages ("<joint> <name> ...") and the report's notes
    value_key: str  # results.json, per case: the measured value per joint
    bound_key: str | None  # results.json, inputs.joints: the bound (None: 100 % or the range)
    bound: str  # what bounds it, in words
    constraint: str  # where the optimizer imposes it
    # 1 ms verification: (share of the bound used, words of a violation) of joint i
    used: Callable[[Measured, int], tuple[float, str]]
    header: str = ""  # the report's column; "" (with shown=False): not a column
    show: str = "g"  # the value's format: "pct2" (x 100, 2 decimals), "fixed2", "fixed0",
    #                  "g" (with "/ bound" when there is one), "pct_of_bound" (% of the bound)
    bound_header: str = ""  # a column of its own for the bound ("": none)
    bound_show: str = "fixed0"  # its format ("pct1": x 100, 1 decimal)
    margin: bool = False  # the value is a distance to the bound (angle), not a peak under it
    shown: bool = True  # a column of the report's limit table
    optional: bool = False  # a column only when some joint has a bound (bound_key in inputs)
    bound_default: float | None = None  # the bound when inputs.joints does not give it


def _rpm(w) -> float:
    return w * 60 / (2 * np.pi)  # as written since issue 7: the messages stay byte-identical


def _own(key, value_key, bound_key, field, unit, fmt, exact, header) -> Limit:
    """A limit of the robot's own (robot file): peak ``Measured.<field>_peak`` against
    ``<field>_max``, a linear constraint on the spline, shown as a share of its bound."""
    def used(m, i):
        peak, bound = getattr(m, f"{field}_peak")[i], getattr(m, f"{field}_max")[i]
        return peak / bound, f"{peak:{fmt}} {unit} (bound {bound:g} {unit})"
    return Limit(key, key, value_key, bound_key, f"the robot's {bound_key} (robot file)",
                 f"linear in the control points, {exact}", used, header=header,
                 show="pct_of_bound", optional=True)


JOINT_LIMITS = (
    Limit("torque", "torque", "peak_torque_ratio", "torque_margin",
          "the torque cap (robot maximum or gearbox repeated peak) times the torque margin",
          "Shortest, Reach: windowed peaks, hard; Equalize: the overrun penalty, Eq. (36)",
          lambda m, i: (m.tau_ratio[i] / m.allowed_ratio[i],
                        f"{100 * m.tau_ratio[i]:.2f} % of tau_max "
                        f"(allowed {100 * m.allowed_ratio[i]:.1f} %)"),
          header="|τ|/τ_max [%]", show="pct2", bound_header="allowed [%]", bound_show="pct1"),
    Limit("speed", "speed", "peak_speed_ratio", "speed_margin",
          "q̇_max times motion.speed_margin (100 % unless set)",
          "linear in the control points, Eqs. (29)-(33)",
          lambda m, i: (m.speed_ratio[i] / m.speed_allowed[i],
                        f"{100 * m.speed_ratio[i]:.2f} % of qd_max"
                        + ("" if m.speed_allowed[i] == 1 else
                           f" (allowed {100 * m.speed_allowed[i]:.1f} %)")),
          header="|q̇|/q̇_max [%]", show="pct2", bound_default=1.0),
    _own("acceleration", "peak_acceleration_rad_s2", "qdd_max_rad_s2", "qdd", "rad/s²", ".3g",
         "exact at the knots", "|q̈|/q̈_max [%]"),
    _own("jerk", "peak_jerk_rad_s3", "qddd_max_rad_s3", "jerk", "rad/s³", ".4g",
         "exact per knot span", "|jerk|/max [%]"),
    Limit("rate", "torque rate", "peak_torque_rate_Nm_s", "torque_rate_max_Nm_s",
          "motion.torque_rate_max_Nm_s", "windowed forward differences, hard",
          lambda m, i: (m.rate_Nm_s[i] / m.rate_max_Nm_s[i],
                        f"{m.rate_Nm_s[i]:.0f} N m/s (bound {m.rate_max_Nm_s[i]:.0f} N m/s)"),
          header="|dτ/dt| [N·m/s]", show="fixed0", bound_header="bound [N·m/s]"),
    # the torque column shows it: the cap is at most the momentary maximum
    Limit("momentary", "momentary torque", "peak_torque_ratio", "momentary_torque_Nm",
          "the gearbox's momentary maximum (never in a cycle)",
          "below the torque cap, which is at most the momentary maximum",
          lambda m, i: (m.peak_Nm[i] / m.momentary_Nm[i],
                        f"{m.peak_Nm[i]:.1f} N m (gearbox momentary maximum "
                        f"{m.momentary_Nm[i]:g} N m)"), shown=False),
    Limit("avg_torque", "average torque", "avg_torque_Nm", "avg_torque_max_Nm",
          "the gearbox catalogue's average torque, Eq. (8)", "log tau_eq, hard",
          lambda m, i: (m.teq_Nm[i] / m.teq_max_Nm[i],
                        f"{m.teq_Nm[i]:.2f} N m (gearbox limit {m.teq_max_Nm[i]:g} N m)"),
          header="avg τ / limit [N·m]"),
    Limit("avg_speed", "average speed", "avg_speed_rpm", "avg_speed_max_rpm",
          "the gearbox catalogue's average output speed, Eq. (9)", "linear in the speed integral",
          lambda m, i: (m.weq_rad_s[i] / m.weq_max_rad_s[i],
                        f"{_rpm(m.weq_rad_s[i]):.2f} rpm (gearbox limit "
                        f"{_rpm(m.weq_max_rad_s[i]):.4g} rpm)"),
          header="avg q̇ / limit [rpm]"),
    Limit("angle", "angle", "angle_margin_deg", None, "q_min, q_max",
          "bounds on the control points, Eq. (30)",
          lambda m, i: (1.0 - m.margin_rad[i] / m.span_rad[i],
                        f"outside limits by {np.degrees(-m.margin_rad[i]):.2f} deg"),
          header="Angle margin [deg]", show="fixed2", margin=True),
)


def state(used: float) -> str:
    """``"viol"`` beyond :data:`VIOLATION_TOLERANCE`, ``"active"`` from
    :data:`ACTIVE_FRACTION` of the bound, else ``""``; ``used`` is value / bound (for a margin
    limit, 1 - margin / range: 1 at the limit)."""
    if used > 1.0 + VIOLATION_TOLERANCE:
        return "viol"
    return "active" if used >= ACTIVE_FRACTION else ""
