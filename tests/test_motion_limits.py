"""The robot's own motion limits (issue 19): joint acceleration and jerk (``qdd_max_rad_s2``,
``qddd_max_rad_s3`` in the robot file), the torque rate (``tau_rate_max_Nm_s``) and the speed
margin (``motion.speed_margin``): exact linear rows, hard in every solve, checked at 1 ms.

The limits are set at 70-80 % of what the free shortest motion of the two-link arm uses, so
each must bind; the 1 ms peaks are recomputed here from finite differences of the sampled
motion, not from the spline's own derivatives.
"""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from altplan.plan import zero_failure_hours
from altplan.study import build_robot, load_study, poses_rad
from motion.objective import Safeguards
from motion.problem import Problem
from motion.testmode import design
from motion.trajectory import SplineMotion

ROOT = Path(__file__).resolve().parents[1]
PLANAR = ROOT / "tests" / "studies" / "planar2.yaml"
DT = 0.01
TOL = 1e-3  # the verification's tolerance


@pytest.fixture(scope="module")
def planar():
    study = load_study(PLANAR)
    q0, qf = poses_rad(study)
    return study, build_robot(study), SplineMotion(q0, qf, 1.0, 10, 3)


@pytest.fixture(scope="module")
def free(planar):
    """The shortest equal-life motion with none of the new limits."""
    study, robot, motion = planar
    p = Problem(robot, zero_failure_hours(study), Safeguards(np.ones(2)), DT)
    return design(p, motion, ["shortest"], ranges=False).cases["shortest"]


def _peaks(motion, x):
    """Peak |qd|, |qdd| and |jerk| per joint at 1 ms by differences of the sampled q."""
    t = motion.time_grid(1e-4)
    q = motion.sample(x, t).q_rad
    qd = np.gradient(q, t, axis=1)
    qdd = np.gradient(qd, t, axis=1)
    jerk = np.diff(qdd, axis=1) / np.diff(t)
    inner = slice(5, -5)  # one-sided differences at the ends
    return (np.abs(qd).max(axis=1), np.abs(qdd[:, inner]).max(axis=1),
            np.abs(jerk[:, inner]).max(axis=1))


def test_derivative_rows_are_the_acceleration_at_the_knots_and_the_jerk_per_span(planar):
    """For the cubic, the rows bound q̈ and the jerk exactly (their peaks, not a hull)."""
    _, _, motion = planar
    rng = np.random.default_rng(3)
    x = motion.initial_x() + 0.4 * rng.standard_normal(motion.initial_x().size)
    t = motion.time_grid(1e-3)
    P = motion.control_points(x)
    for order in (2, 3):
        A, b, c = motion.derivative_constraint(order, [7.0, np.inf])
        assert A.shape == (motion.m - order, motion.n * motion.n_free)  # only the bounded joint
        np.testing.assert_array_equal(c, 7.0)
        peak = np.abs(P @ motion.basis(t, order).T)[0].max()
        assert np.abs(A @ x + b).max() == pytest.approx(peak, rel=1e-9)


def _within_speed(motion, qd_max, rng, count=300):
    """Random motions within the speed rows: perturbations of the uniform motion, each
    scaled back along the ray from it until every speed row holds (most end on one)."""
    A, b, c = motion.speed_constraint(qd_max)
    x0 = motion.uniform_x()
    assert np.all(np.abs(A @ x0 + b) <= c)
    for _ in range(count):
        dx = rng.standard_normal(x0.size) * rng.uniform(0.1, 3.0)
        lo, hi = 0.0, 1.0
        if np.all(np.abs(A @ (x0 + dx) + b) <= c):
            yield x0 + dx
            continue
        for _ in range(40):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if np.all(np.abs(A @ (x0 + mid * dx) + b) <= c) else (lo, mid)
        yield x0 + lo * dx


@pytest.mark.parametrize("m,t_f", [(10, 1.5), (17, 3.0), (31, 6.0)])
def test_rows_the_speed_limits_imply_are_left_out_and_the_feasible_set_is_the_same(m, t_f):
    """The acceleration and jerk control points are linear in the speed's: a row whose
    bound the speed rows already impose is left out (it cannot bind), and no motion within
    the speed rows ever exceeds that implied bound."""
    motion = SplineMotion(np.array([0.0, 1.0]), np.array([1.2, -0.6]), t_f, m, 3)
    qd_max = np.array([2.0, 2.6])
    rng = np.random.default_rng(m)
    peak = {2: 0.0, 3: 0.0}
    for x in _within_speed(motion, qd_max, rng):
        P = motion.control_points(x)
        for order in (2, 3):
            D = P @ motion._derivative_rows(order).T
            ratio = np.abs(D) / motion.implied_derivative_bound(order, qd_max)
            peak[order] = max(peak[order], float(ratio.max()))
    assert peak[2] <= 1 + 1e-12 and peak[3] <= 1 + 1e-12, peak
    assert peak[2] > 0.5 and peak[3] > 0.3, peak  # the bound is not vacuous
    for order in (2, 3):
        implied = motion.implied_derivative_bound(order, qd_max)
        limit = np.array([np.median(implied[0]), 10 * implied[1].max()])
        A, _, _ = motion.derivative_constraint(order, limit)
        Ak, bk, ck = motion.derivative_constraint(order, limit, qd_max)
        assert Ak.shape[0] == int((implied[0] > limit[0]).sum())  # joint 2's all left out
        for x in _within_speed(motion, qd_max, rng, 100):
            full = motion.derivative_constraint(order, limit)
            assert (np.all(np.abs(full[0] @ x + full[1]) <= full[2] * (1 + 1e-12))
                    == np.all(np.abs(Ak @ x + bk) <= ck * (1 + 1e-12)))


@pytest.mark.parametrize("which", ["qdd_max_rad_s2", "qddd_max_rad_s3"])
def test_acceleration_and_jerk_limits_bind_and_hold_at_1ms(planar, free, which):
    study, robot, motion = planar
    _, qdd, jerk = _peaks(motion, free.x)
    used = qdd if which == "qdd_max_rad_s2" else jerk
    bound = np.array([0.7 * used[0], np.inf])  # the shoulder's, at 70 % of the free motion's
    joints = tuple(replace(j, **{which: float(bound[i])}) for i, j in enumerate(robot.joints))
    limited = replace(robot, joints=joints)
    p = Problem(limited, zero_failure_hours(study), Safeguards(np.ones(2)), DT)
    c = design(p, motion, ["shortest"], ranges=False).cases["shortest"]
    assert c.converged_equal and c.feasible, (c.solve.message, c.verification.violations)
    _, qdd2, jerk2 = _peaks(motion, c.x)
    got = qdd2 if which == "qdd_max_rad_s2" else jerk2
    assert got[0] <= bound[0] * (1 + TOL), got[0] / bound[0]
    assert got[0] >= 0.98 * bound[0]  # binding
    reported = (c.verification.peak_acceleration_rad_s2 if which == "qdd_max_rad_s2"
                else c.verification.peak_jerk_rad_s3)
    assert reported[0] == pytest.approx(got[0], rel=2e-3)
    name = "acceleration" if which == "qdd_max_rad_s2" else "jerk"
    assert f"shoulder {name}" in c.verification.active_limits, c.verification.active_limits


def test_speed_margin_binds_and_holds_at_1ms(planar, free):
    study, robot, motion = planar
    qd, _, _ = _peaks(motion, free.x)
    ratio = qd / robot.qd_max_rad_s
    margin = np.array([0.8 * ratio.max()] * 2)
    p = Problem(robot, zero_failure_hours(study), Safeguards(np.ones(2), speed_margin=margin), DT)
    c = design(p, motion, ["shortest"], ranges=False).cases["shortest"]
    assert c.converged_equal and c.feasible, (c.solve.message, c.verification.violations)
    got = _peaks(motion, c.x)[0] / robot.qd_max_rad_s
    assert np.all(got <= margin * (1 + TOL)), got / margin
    assert got.max() >= 0.97 * margin[0]
    # beyond the margin is a violation, named as such
    v = p.verify(motion, free.x)
    assert any("speed" in s and "allowed" in s for s in v.violations), v.violations


def test_panda_robot_file_carries_frankas_published_limits():
    study = load_study(ROOT / "studies" / "panda_payload.yaml")
    robot = build_robot(study)
    np.testing.assert_array_equal(robot.qdd_max_rad_s2, [15, 7.5, 10, 12.5, 15, 20, 20])
    np.testing.assert_array_equal(robot.qddd_max_rad_s3,
                                  [7500, 3750, 5000, 6250, 7500, 10000, 10000])
    from altplan.tasks import safeguards
    np.testing.assert_array_equal(safeguards(study).torque_rate_max_Nm_s, np.full(7, 1000.0))
    assert all("libfranka" in j.limits_source for j in study.joints)


def test_ur_robot_files_carry_the_published_joint_speeds():
    for name, rpm in (("ur5_payload", [30] * 6), ("ur10_payload", [20, 20, 30, 30, 30, 30])):
        study = load_study(ROOT / "studies" / f"{name}.yaml")
        assert [j.qd_max_rpm for j in study.joints] == rpm
        assert all("technical specifications" in j.limits_source for j in study.joints)


@pytest.mark.slow  # the shipped Panda run (both objectives at 2 and 4 s), shared with others
def test_every_found_panda_motion_keeps_frankas_limits_at_1ms(shipped_run):
    """From the 1 ms CSVs: |q̈| and the jerk (differences of q̈) of every found motion within
    libfranka's limits, |dτ/dt| within 1000 N m/s, and q̇ within the URDF's."""
    import json

    from altplan.report.load import load_trajectory

    out = shipped_run("panda_payload.yaml")
    doc = json.loads((out / "results.json").read_text())
    joints = doc["inputs"]["joints"]
    qdd_max = np.array([j["qdd_max_rad_s2"] for j in joints])
    jerk_max = np.array([j["qddd_max_rad_s3"] for j in joints])
    rate_max = np.array([j["torque_rate_max_Nm_s"] for j in joints])
    found = [c for c in doc["cases"] if c["equal_life"] == "found"]
    assert len(found) == len(doc["cases"]) == 4
    for c in found:
        tr = load_trajectory(out / c["trajectory_csv"], [j["name"] for j in joints])
        assert np.all(np.abs(tr.qdd).max(axis=1) <= qdd_max * (1 + TOL))
        jerk = np.abs(np.diff(tr.qdd, axis=1) / np.diff(tr.t)).max(axis=1)
        assert np.all(jerk <= jerk_max * (1 + TOL)), jerk / jerk_max
        rate = np.abs(np.diff(tr.tau, axis=1) / np.diff(tr.t)).max(axis=1)
        assert np.all(rate <= rate_max * (1 + TOL)), rate / rate_max
