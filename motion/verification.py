"""The 1 ms verification every result gets: the motion re-sampled, every limit checked.

``verify`` re-samples a motion at 1 ms (fast-path torques, Pinocchio) and checks every limit of
:data:`motion.limits.JOINT_LIMITS` and the clearance; a limit exceeded by more than
``motion.limits.VIOLATION_TOLERANCE`` (0.1 %) makes the case infeasible, and nothing is ever
dropped silently. Drake's inverse dynamics re-check the torques independently
(``drake_max_rel_diff``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reliability.acceleration import acceleration_factor, trapezoid_weights

from .collision import check as clearance_check
from .collision import robot_scene
from .drake_model import DrakeInverseDynamics
from .limits import JOINT_LIMITS, Measured
from .limits import state as limit_state
from .pin_dynamics import PinocchioDynamics
from .robot import Robot
from .trajectory import SplineMotion


CLEARANCE_SLACK_M = 1e-6  # distance noise of the queries is ~3e-8 m (motion/collision.py)


@dataclass(frozen=True)
class Verification:
    """Limits and AFs of a motion re-sampled at ``dt_s`` (1 ms)."""

    dt_s: float
    af: list[float]
    peak_torque_ratio: list[float]
    peak_speed_ratio: list[float]
    angle_margin_deg: list[float]
    peak_torque_rate_Nm_s: list[float]
    peak_acceleration_rad_s2: list[float]
    peak_jerk_rad_s3: list[float]
    avg_torque_Nm: list[float]  # equivalent torque, Eq. (8): the catalogues' "average torque"
    avg_speed_rad_s: list[float]  # Eq. (9)
    violations: list[str]
    active_limits: list[str]
    drake_max_rel_diff: float
    # smallest signed distance of the checked pairs (None: the robot has no collision geometry)
    min_clearance_m: float | None = None
    clearance_pair: str | None = None
    clearance_t_s: float | None = None
    clearance_required_m: float | None = None
    clearance_pairs_checked: int = 0
    # per class of checked pair (motion.collision.PAIR_CLASSES): (class, min, pair, t)
    clearance_by_class: tuple = ()

    @property
    def feasible(self) -> bool:
        return not self.violations


def drake_diff(robot: Robot, s, tau) -> float:
    """Largest |fast path - Drake| torque on the samples, relative to Drake's largest."""
    ref = DrakeInverseDynamics(robot).torques(s.q_rad, s.qd_rad_s, s.qdd_rad_s2)
    return float(np.max(np.abs(ref - tau)) / np.max(np.abs(ref)))


def sample_motion(robot: Robot, motion: SplineMotion, x, dt_s: float):
    """Samples and fast-path (Pinocchio) torques (N, K) of a motion on a ``dt_s`` grid."""
    s = motion.sample(x, motion.time_grid(dt_s))
    tau = PinocchioDynamics(robot.chain).torques(s.q_rad, s.qd_rad_s, s.qdd_rad_s2)
    return s, tau


def averages(qd, tau, alpha, dt_s: float):
    """Equivalent (average) torque, Eq. (8), and average speed, Eq. (9), per joint; a joint at
    rest has both 0."""
    w = trapezoid_weights(qd.shape[1], dt_s)
    S1 = np.abs(qd) @ w
    Sa = (np.abs(qd) * np.abs(tau) ** np.asarray(alpha, float)[:, None]) @ w
    with np.errstate(divide="ignore", invalid="ignore"):
        teq = np.where(S1 > 0, (Sa / S1) ** (1.0 / np.asarray(alpha, float)), 0.0)
    return teq, S1 / ((qd.shape[1] - 1) * dt_s)


def verify(robot: Robot, motion: SplineMotion, x, *, torque_margin, torque_rate_max_Nm_s=None,
           speed_margin=None, dt_s: float = 1e-3, drake: bool = True) -> Verification:
    """Every limit of :data:`motion.limits.JOINT_LIMITS` at ``dt_s`` (torque cap times the
    margin, speed, torque rate, the gearbox's momentary maximum, average torque and speed,
    angle), and the clearance; a share of a bound above 1 + ``VIOLATION_TOLERANCE`` is a
    violation."""
    s, tau = sample_motion(robot, motion, x, dt_s)
    af = acceleration_factor(s.qd_rad_s, tau, robot.alpha, robot.tau_rate_Nm,
                             robot.speed_rate_rad_s, dt_s)
    teq, weq = averages(s.qd_rad_s, tau, robot.alpha, dt_s)
    tau_ratio = np.abs(tau).max(axis=1) / robot.tau_max_Nm
    speed_ratio = np.abs(s.qd_rad_s).max(axis=1) / robot.qd_max_rad_s
    margin = np.minimum(s.q_rad.min(axis=1) - robot.q_min_rad, robot.q_max_rad - s.q_rad.max(axis=1))
    rate = np.abs(np.diff(tau, axis=1)).max(axis=1) / dt_s
    allowed_tau = np.asarray(torque_margin, float)
    rate_max = (np.full(robot.dof, np.inf) if torque_rate_max_Nm_s is None
                else np.asarray(torque_rate_max_Nm_s, float))
    qdd_peak = np.abs(s.qdd_rad_s2).max(axis=1)
    # the cubic's jerk is constant per knot span: its value at the samples is exact
    jerk_peak = np.abs(motion.control_points(x) @ motion.basis(s.t_s, 3).T).max(axis=1)
    violations, active = [], []
    finite = [np.all(np.isfinite(a), axis=1) for a in (s.q_rad, s.qd_rad_s, tau)]
    measured = Measured(tau_ratio, allowed_tau * np.ones(robot.dof), speed_ratio, rate, rate_max,
                        np.abs(tau).max(axis=1), robot.tau_momentary_Nm, teq,
                        robot.tau_avg_max_Nm, weq, robot.speed_avg_max_rad_s, margin,
                        robot.q_max_rad - robot.q_min_rad,
                        np.ones(robot.dof) if speed_margin is None
                        else np.asarray(speed_margin, float) * np.ones(robot.dof),
                        qdd_peak, robot.qdd_max_rad_s2, jerk_peak, robot.qddd_max_rad_s3)
    for i, j in enumerate(robot.joints):
        if not all(f[i] for f in finite):  # NaN compares False below: never let it pass
            violations.append(f"{j.name} motion or torque is not finite")
            continue
        for lim in JOINT_LIMITS:
            share, text = lim.used(measured, i)
            st = limit_state(share)
            if st == "viol":
                violations.append(f"{j.name} {lim.name} {text}")
            elif st == "active":
                active.append(f"{j.name} {lim.name}")
    clear = {}
    scene = robot_scene(robot)
    if scene is not None:
        need = robot.geometry.workcell.clearance_m
        c = clearance_check(scene, s.q_rad, s.t_s, need)
        clear = dict(min_clearance_m=c.min_m, clearance_pair=c.pair, clearance_t_s=c.t_s,
                     clearance_required_m=need, clearance_pairs_checked=c.pairs_checked,
                     clearance_by_class=c.by_class)
        if c.min_m < need - CLEARANCE_SLACK_M:
            violations.append(f"clearance {c.pair} {1000 * c.min_m:.1f} mm at t = {c.t_s:.3f} s "
                              f"(required {1000 * need:.1f} mm)")
        elif c.min_m < need + 1e-3:
            active.append(f"clearance {c.pair}")
    diff = drake_diff(robot, s, tau) if drake else float("nan")
    return Verification(dt_s, af.tolist(), tau_ratio.tolist(), speed_ratio.tolist(),
                        np.degrees(margin).tolist(), rate.tolist(), qdd_peak.tolist(),
                        jerk_peak.tolist(), teq.tolist(), weq.tolist(),
                        violations, active, diff, **clear)
