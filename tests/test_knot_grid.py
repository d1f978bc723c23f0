"""Solve grids on the knots (issue 15): an auto-m study's solves sample every knot, where the
cubic's piecewise-linear acceleration puts most torque peaks (motion.trajectory.knot_grid_dt);
a study that fixes m keeps its own grid, as the paper's runs had it."""

import numpy as np
import pytest

from altplan.study import load_study
from altplan.tasks import problem
from conftest import planar_auto_and_fixed
from motion.load import LoadModel
from motion.verification import sample_motion
from motion.trajectory import SplineMotion


@pytest.mark.parametrize("t_f_s, m, dt_s", [(5.8, 31, 0.02), (2.0, 10, 0.01), (3.3, 17, 0.01),
                                             (1.5, 59, 0.02)])
def test_the_knot_grid_hits_every_knot_and_never_steps_longer(t_f_s, m, dt_s):
    motion = SplineMotion(np.zeros(2), np.ones(2), t_f_s, m, 3)
    dt = motion.knot_grid_dt(dt_s)
    t = motion.time_grid(dt)  # divides t_f, or raises
    assert dt <= dt_s * (1 + 1e-12)
    assert dt > dt_s * (1 - 1 / max(1.0, t_f_s / (m - 3) / dt_s))  # the longest such step
    knots = np.unique(motion.knots)
    assert np.abs(t[:, None] - knots[None, :]).min(axis=0).max() < 1e-9


def test_only_an_auto_m_study_solves_on_the_knots(tmp_path):
    auto, fixed = map(load_study, planar_auto_and_fixed(tmp_path))
    motion = SplineMotion(np.zeros(2), np.ones(2), 2.3, 17, 3)
    pa, pf = problem(auto), problem(fixed)
    assert pa.knot_grid and not pf.knot_grid
    assert pf.grid(motion) == fixed.motion.dt_s
    assert pa.grid(motion) == motion.knot_grid_dt(auto.motion.dt_s) < auto.motion.dt_s
    assert pa.grid(motion, 0.02) == motion.knot_grid_dt(0.02)  # the ranges' coarser grid too


def test_the_knot_grid_finds_the_torque_peaks_the_plain_grid_misses(planar_design):
    """A seeded motion of the planar arm: its sampled torque peaks against the 1 ms ones."""
    p, motion, d = planar_design
    rng = np.random.default_rng(3)
    x = d.cases["shortest"].x + 0.05 * rng.standard_normal(d.cases["shortest"].x.size)
    _, tau_1ms = sample_motion(p.robot, motion, x, 1e-3)
    peak = np.abs(tau_1ms).max(axis=1)
    miss = {}
    for name, dt in (("plain", 0.02), ("knots", motion.knot_grid_dt(0.02))):
        tau = LoadModel(p.robot, motion, dt).evaluate(x, grad=False).tau_Nm
        miss[name] = float(np.max(peak / np.abs(tau).max(axis=1) - 1))
    assert miss["knots"] < 1e-3 < miss["plain"], miss
