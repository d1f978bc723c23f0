"""AFs on the 1 ms grid from the solve grid's dynamics (motion.quadrature): the interpolation,
the AFs against the 1 ms RNEA, and their gradient against central differences."""

from pathlib import Path

import numpy as np
import pytest

from altplan.study import build_robot, load_study, poses_rad
from motion.load import LoadModel
from motion.quadrature import catmull_rom
from motion.verification import sample_motion
from motion.trajectory import SplineMotion
from reliability.acceleration import acceleration_factor

ROOT = Path(__file__).resolve().parents[1]
PAPER_STUDY = ROOT / "studies" / "yoo2020.yaml"


@pytest.fixture(scope="module")
def paper():
    study = load_study(PAPER_STUDY)
    robot = build_robot(study, PAPER_STUDY)
    q0, qf = poses_rad(study)
    return robot, SplineMotion(q0, qf, 2.0, 17, study.motion.spline_order)


def _wavy(motion, seed=3, scale=0.1):
    """A motion whose joints reverse and whose torques peak between the 10 ms samples."""
    x = motion.initial_x()
    return x + np.random.default_rng(seed).normal(0.0, scale, x.size)


def test_catmull_rom_is_a_partition_of_unity_exact_for_quadratics_inside():
    t_grid, t_fine = np.linspace(0, 1.7, 171), np.linspace(0, 1.7, 1701)
    C = catmull_rom(t_grid, t_fine)
    assert C.shape == (1701, 171) and C.nnz <= 4 * 1701
    assert np.allclose(C.sum(axis=1), 1.0, rtol=0, atol=1e-14)
    f = lambda t: 3 * t**2 - t + 2  # noqa: E731
    err = np.abs(C @ f(t_grid) - f(t_fine))
    assert err[20:-20].max() < 1e-12  # the ends extrapolate a neighbour linearly
    assert np.abs(C @ np.sin(3 * t_grid) - np.sin(3 * t_fine)).max() < 1e-4


def test_fine_afs_match_the_1ms_check_where_the_grid_does_not(paper):
    robot, motion = paper
    x = _wavy(motion)
    s, tau = sample_motion(robot, motion, x, 1e-3)
    ref = acceleration_factor(s.qd_rad_s, tau, robot.alpha, robot.tau_rate_Nm,
                              robot.speed_rate_rad_s, 1e-3)
    grid = LoadModel(robot, motion, 0.01).evaluate(x, grad=False).af
    fine = LoadModel(robot, motion, 0.01, af_dt_s=1e-3)
    err_grid = np.max(np.abs(np.log(grid / ref)))
    err_fine = np.max(np.abs(np.log(fine.evaluate(x, grad=False).af / ref)))
    assert err_grid > 1e-3  # the grid's sum misses what the check sees (else nothing is tested)
    assert err_fine < 1e-4 and err_fine < err_grid / 20
    # the value path and the gradient path give the same AFs
    assert np.allclose(fine.evaluate(x + 0.0, grad=True).af, fine.evaluate(x, grad=False).af,
                       rtol=1e-13, atol=0)


def test_fine_af_gradient_matches_central_differences(paper):
    """Exact but for dM/dx times the interpolation error of qdd: 1e-5-7e-5 relative measured on
    vendor arms; a wrong or missing term is O(1)."""
    robot, motion = paper
    load = LoadModel(robot, motion, 0.01, af_dt_s=1e-3)
    x = _wavy(motion)
    e = load.evaluate(x, grad=True)
    rng = np.random.default_rng(5)
    for _ in range(3):
        d = rng.normal(size=x.size)
        h = 1e-6
        fd = (np.log(load.evaluate(x + h * d, grad=False).af)
              - np.log(load.evaluate(x - h * d, grad=False).af)) / (2 * h)
        an = (e.daf_dx @ d) / e.af
        assert np.max(np.abs(fd - an)) < 1e-3 * np.max(np.abs(fd))


def test_no_finer_grid_keeps_the_paper_sum(paper):
    robot, motion = paper
    x = _wavy(motion)
    a = LoadModel(robot, motion, 0.01).evaluate(x, grad=True)
    b = LoadModel(robot, motion, 0.01, af_dt_s=0.01).evaluate(x, grad=True)
    assert np.array_equal(a.af, b.af) and np.array_equal(a.daf_dx, b.daf_dx)
