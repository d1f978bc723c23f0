"""The solve's smoothed |omega| (motion.smoothing, motion.load): where a joint rests, the exact
AF has a kink its gradient does not see; the smoothed one is differentiable and its gradient
exact. A study that fixes m (the paper's) keeps the exact |omega|; an auto-m study smooths."""

from pathlib import Path

import numpy as np
import pytest

from altplan.study import build_robot, load_study, poses_rad
from altplan.tasks import problem
from motion.control_points import SPEED_SMOOTHING
from motion.load import LoadModel
from motion.smoothing import smooth_abs
from motion.trajectory import SplineMotion

ROOT = Path(__file__).resolve().parents[1]
PAPER_STUDY = ROOT / "studies" / "yoo2020.yaml"
AUTO_STUDY = ROOT / "tests" / "studies" / "ur5_4kg_auto.yaml"


def test_smooth_abs_is_below_abs_by_at_most_eps_and_its_slope_is_exact():
    v = np.linspace(-0.1, 0.1, 2001)
    eps = 1e-3
    exact, sign = smooth_abs(v, None)
    assert np.array_equal(exact, np.abs(v)) and np.array_equal(sign, np.sign(v))
    s, ds = smooth_abs(v, eps)
    assert np.all(s <= np.abs(v)) and np.all(np.abs(v) - s <= 0.31 * eps) and s[1000] == 0.0
    assert abs(v[-1]) - s[-1] <= eps ** 2 / (2 * abs(v[-1]))
    h = 1e-7
    fd = (smooth_abs(v + h, eps)[0] - smooth_abs(v - h, eps)[0]) / (2 * h)
    assert np.max(np.abs(fd - ds)) < 1e-6


@pytest.fixture(scope="module")
def paper():
    study = load_study(PAPER_STUDY)
    robot = build_robot(study, PAPER_STUDY)
    q0, qf = poses_rad(study)
    return robot, SplineMotion(q0, qf, 2.0, 10, study.motion.spline_order)


def _resting(motion, joint=1):
    """The uniform motion with ``joint`` resting over its last spans: its last free control
    points 1e-11 rad apart (a speed of ~1e-11 rad/s, as SLSQP's minimisers leave it) while it
    holds the arm at the end pose."""
    x = motion.initial_x().reshape(motion.n, motion.n_free)
    x[joint, -4:] = motion.qf[joint] + 1e-11 * np.arange(-4, 0)
    return x.ravel()


def _directional(load, x, d, h=1e-6):
    e = load.evaluate(x, grad=True)
    fd = (np.log(load.evaluate(x + h * d, grad=False).af)
          - np.log(load.evaluate(x - h * d, grad=False).af)) / (2 * h)
    return (e.daf_dx @ d) / e.af, fd


@pytest.mark.parametrize("af_dt_s", [None, 1e-3])
def test_smoothed_gradient_is_exact_where_a_joint_rests_and_the_exact_one_is_not(paper, af_dt_s):
    robot, motion = paper
    x = _resting(motion)
    e0 = LoadModel(robot, motion, 0.01).evaluate(x, grad=False)
    assert np.abs(e0.qd_rad_s[1, -40:]).max() < 1e-8  # at rest, on the kink
    d = np.zeros(x.size)
    # joint 1's resting control points, tilted back: its speed there changes sign with h
    d[2 * motion.n_free - 4: 2 * motion.n_free] = np.arange(4.0, 0.0, -1.0)
    exact_an, exact_fd = _directional(LoadModel(robot, motion, 0.01, af_dt_s=af_dt_s), x, d)
    assert abs(exact_an[1] - exact_fd[1]) > 0.05 * abs(exact_fd[1])  # the kink, unseen
    eps = SPEED_SMOOTHING * robot.qd_max_rad_s
    an, fd = _directional(LoadModel(robot, motion, 0.01, af_dt_s=af_dt_s, speed_eps_rad_s=eps),
                          x, d)
    tol = 1e-5 if af_dt_s is None else 1e-3  # the fine grid's own approximation
    assert np.max(np.abs(an - fd)) < tol * np.max(np.abs(fd))


def test_smoothed_af_is_just_below_the_exact_one(paper):
    robot, motion = paper
    x = motion.initial_x()
    exact = LoadModel(robot, motion, 0.01).evaluate(x, grad=False).af
    eps = SPEED_SMOOTHING * robot.qd_max_rad_s
    smooth = LoadModel(robot, motion, 0.01, speed_eps_rad_s=eps).evaluate(x, grad=False).af
    # 3.1e-4 below at most, measured (joint 5: its speed passes through eps at both ends)
    assert np.all(smooth <= exact) and np.all(smooth >= exact * (1 - 1e-3))


def test_the_paper_study_keeps_the_exact_speed_and_an_auto_study_smooths():
    paper_p = problem(load_study(PAPER_STUDY))
    assert paper_p.speed_smoothing == 0.0 and paper_p.speed_eps_rad_s is None
    auto_p = problem(load_study(AUTO_STUDY))
    np.testing.assert_allclose(auto_p.speed_eps_rad_s,
                               SPEED_SMOOTHING * auto_p.robot.qd_max_rad_s)
