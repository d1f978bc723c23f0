"""The guard rows of the pairs a solve does not constrain one by one (motion.clearance_guard)."""

from pathlib import Path

import numpy as np

from altplan.study import build_robot, load_study
from motion.clearance_guard import GUARD_M
from motion.collision import ClearanceGrid, robot_scene
from motion.trajectory import SplineMotion

UR5 = Path(__file__).resolve().parents[1] / "studies" / "ur5_payload.yaml"


def _grid():
    study = load_study(UR5)
    robot = build_robot(study)
    q0 = np.radians([j.start_deg for j in study.joints])
    qf = np.radians([j.end_deg for j in study.joints])
    motion = SplineMotion(q0, qf, 2.0, 10)
    return robot_scene(robot), motion, ClearanceGrid(robot_scene(robot), motion, 0.01, 0.02)


def _lowered(motion, x, lift_rad):
    """``x`` with shoulder_lift's interior control points moved by ``lift_rad`` (towards the
    floor for one sign): the pairs far at the start come near."""
    x = np.array(x, float)
    nf = motion.n_free
    x[nf:2 * nf] += lift_rad * np.sin(np.linspace(0, np.pi, nf))
    return x


def test_guard_rows_are_the_capped_distances_of_every_other_pair():
    scene, motion, grid = _grid()
    x0 = motion.initial_x()
    v0 = grid.values(x0)
    W = len(grid.windows)
    guard = grid.guard
    assert guard.pairs.size > 0 and np.allclose(v0[-W:], GUARD_M)  # all far at the start
    assert guard.queries == 0
    near = 0
    for lift in (0.3, 0.8, 1.4, 2.0, -1.5):  # one solve's iterates, drifting from the start
        x = _lowered(motion, x0, lift)
        Q = motion.control_points(x) @ grid.B_all.T
        brute = np.minimum(scene.distances(Q, guard.pairs), guard.cap_m)
        want = np.array([brute[:, w].min() for w in grid.windows]) - grid.required_m
        assert np.allclose(grid.values(x)[-W:], want, atol=1e-12, rtol=0)
        near += int((want < GUARD_M).sum())
    assert near > 0  # some pair came within the guard: the rows were tested below the cap
    assert guard.queries < 5 * guard.pairs.size * grid.t_s.size  # not every distance queried


def test_guard_jacobian_matches_finite_differences():
    scene, motion, grid = _grid()
    grid.values(motion.initial_x())  # the start chooses the pairs
    W = len(grid.windows)
    x = _lowered(motion, motion.initial_x(), 1.4)
    v, J = grid.values(x)[-W:], grid.jacobian(x)[-W:]
    rows = np.flatnonzero(v < GUARD_M - 1e-3)
    assert rows.size > 0
    h = 1e-6
    for i in range(0, x.size, 3):
        e = np.zeros_like(x)
        e[i] = h
        fd = (grid.values(x + e)[-W:] - grid.values(x - e)[-W:]) / (2 * h)
        ok = np.abs(fd[rows] - J[rows, i]) < 1e-4 * max(1.0, np.abs(J).max())
        assert ok.mean() > 0.9, (i, np.abs(fd[rows] - J[rows, i]).max())
    assert np.all(J[np.flatnonzero(v >= GUARD_M)] == 0)  # at the cap: no constraint on the step
