"""Control points per joint (motion.subspace): the restriction is exact and its derivatives
are those of the objective it wraps."""

from pathlib import Path

import numpy as np
import pytest

from altplan.study import build_robot, load_study, poses_rad
from motion.load import LoadModel
from motion.objective import Safeguards, Shortest
from motion.subspace import JointControlPoints, Restricted
from motion.trajectory import SplineMotion

ROOT = Path(__file__).resolve().parents[1]
PAPER_STUDY = ROOT / "studies" / "yoo2020.yaml"
FINE, COARSE = 17, 10  # 14 spans nest 7


def _pair(t_f_s=2.0):
    q0, qf = np.radians([0, -30, 60, 0, 45, 0]), np.radians([90, 10, -20, 45, -30, 80])
    return SplineMotion(q0, qf, t_f_s, FINE), SplineMotion(q0, qf, t_f_s, COARSE)


def test_coarse_joints_keep_their_coarse_curve_exactly():
    fine, coarse = _pair()
    sub = JointControlPoints.of(fine, coarse, [5])
    rng = np.random.default_rng(3)
    xc = coarse.initial_x() + rng.normal(0, 0.2, coarse.n * coarse.n_free)
    own = rng.normal(0, 0.2, fine.n_free)  # the refined joint's fine control points
    yc = xc.reshape(fine.n, -1)
    y = np.concatenate([*yc[:5], own])
    x = sub.x(y)
    t = fine.time_grid(1e-3)
    q_fine, q_coarse = fine.sample(x, t).q_rad, coarse.sample(xc, t).q_rad
    assert np.max(np.abs(q_fine[:5] - q_coarse[:5])) < 1e-12
    assert np.allclose(x.reshape(fine.n, -1)[5], own, rtol=0, atol=1e-15)
    assert np.allclose(sub.y(x), y, rtol=0, atol=1e-12)  # exact for a curve of the restriction
    assert sub.per_joint_m(fine.n) == [COARSE] * 5 + [FINE]
    assert sub.ny == 5 * coarse.n_free + fine.n_free


def test_every_joint_refined_is_the_fine_motion_itself():
    fine, coarse = _pair()
    sub = JointControlPoints.of(fine, coarse, range(fine.n))
    assert np.array_equal(sub.M, np.eye(fine.n * fine.n_free)) and not np.any(sub.c)


def test_knots_that_do_not_nest_are_refused():
    fine, _ = _pair()
    other = SplineMotion(fine.q0, fine.qf, fine.t_f_s, 12)
    with pytest.raises(ValueError, match="does not nest"):
        JointControlPoints.of(fine, other, [0])


@pytest.fixture(scope="module")
def paper():
    study = load_study(PAPER_STUDY)
    robot = build_robot(study, PAPER_STUDY)
    q0, qf = poses_rad(study)
    fine, coarse = SplineMotion(q0, qf, 2.0, FINE), SplineMotion(q0, qf, 2.0, COARSE)
    return robot, fine, coarse


def test_restricted_values_and_jacobians(paper):
    robot, fine, coarse = paper
    sub = JointControlPoints.of(fine, coarse, [4])
    load = LoadModel(robot, fine, 0.01)
    inner = Shortest(load, np.full(6, 1e4), Safeguards(np.full(6, 0.9)))
    o = Restricted(inner, sub)
    v = o.initial(fine.carry(coarse, coarse.initial_x()))
    z = np.concatenate([sub.x(v[:sub.ny]), v[sub.ny:]])
    assert o.x_of(v).shape == (fine.n * fine.n_free,)
    assert o.fun(v) == inner.fun(z)
    rng = np.random.default_rng(0)
    d = rng.normal(0, 1, v.size)
    for con, raw in zip(o.constraints(), inner.constraints()):
        assert np.array_equal(con["fun"](v), raw["fun"](z))  # values: the fine motion's
        J = np.atleast_2d(con["jac"](v))
        h = 2e-6  # central differences along a random direction (tests/test_gradients.py)
        fd = (np.asarray(con["fun"](v + h * d)) - np.asarray(con["fun"](v - h * d))) / (2 * h)
        scale = max(np.abs(J @ d).max(), 1e-12)
        assert np.abs(J @ d - fd).max() <= 1e-5 * scale
    assert len(o.bounds()) == v.size
    # each variable is bounded by its own joint's angle limits (joint by joint, m - 4 each)
    j_of = np.repeat(np.arange(6), [fine.n_free if j == 4 else coarse.n_free for j in range(6)])
    lo = np.array([b[0] for b in o.bounds()[:sub.ny]])
    assert np.array_equal(lo, robot.q_min_rad[j_of])


def test_a_restricted_solve_stays_in_the_restriction(paper):
    from motion.problem import Problem

    robot, fine, coarse = paper
    sub = JointControlPoints.of(fine, coarse, [0])
    p = Problem(robot, np.full(6, 1e4), Safeguards(np.full(6, 0.9)), 0.01)
    c = p.optimize(fine, [sub.stage(Shortest)], x0=fine.initial_x(), maxiter=20,
                   verify_drake=False)
    assert c.solve.iterations > 0
    # the joints not refined moved along m = 10 curves: an m = 10 fit of the result (least
    # squares on 1 ms samples) reproduces them, not the refined joint
    t = fine.time_grid(1e-3)
    q = fine.sample(c.x, t).q_rad
    fit = coarse.sample(coarse.carry(fine, c.x), t).q_rad
    err = np.abs(q - fit).max(axis=1)
    assert np.all(err[1:] < 1e-9) and err[0] > 1e-6, err

