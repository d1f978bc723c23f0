"""motion.control_points: auto (issue 15): exact knot insertion, the m climb, and what a case
records of the m it tried."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from altplan.schema import AUTO, MotionSpec
from motion.control_points import AUTO_CONTROL_POINTS, FINE_AF_DT_S, _problem_at
from motion.load import LoadModel
from motion.objective import Equalize
from motion.trajectory import SplineMotion

ROOT = Path(__file__).resolve().parents[1]


def _motion(m=10):
    return SplineMotion(np.array([0.1, -0.5, 1.0]), np.array([1.0, 0.2, -0.3]), 2.0, m)


@pytest.mark.parametrize("m", AUTO_CONTROL_POINTS[1:])
def test_carry_is_exact_on_nested_knots(m):
    coarse, fine = _motion(), _motion().with_control_points(m)
    assert fine.nests(coarse)
    x = coarse.uniform_x() + np.random.default_rng(3).normal(0, 0.3, coarse.uniform_x().size)
    t = coarse.time_grid(1e-3)
    a, b = coarse.sample(x, t), fine.sample(fine.carry(coarse, x), t)
    for u, v in ((a.q_rad, b.q_rad), (a.qd_rad_s, b.qd_rad_s), (a.qdd_rad_s2, b.qdd_rad_s2)):
        assert np.max(np.abs(u - v)) < 1e-9 * max(1.0, np.max(np.abs(u)))


def test_carry_is_only_approximate_when_knots_do_not_nest():
    coarse, fine = _motion(), _motion(15)
    assert not fine.nests(coarse)
    x = coarse.uniform_x() + np.random.default_rng(3).normal(0, 0.3, coarse.uniform_x().size)
    t = coarse.time_grid(1e-3)
    err = np.abs(coarse.sample(x, t).q_rad - fine.sample(fine.carry(coarse, x), t).q_rad).max()
    assert 1e-6 < err < 0.05  # close, not the same curve


def test_sequence_nests_each_step():
    ms = AUTO_CONTROL_POINTS
    assert ms[0] == 10
    for a, b in zip(ms, ms[1:]):
        assert _motion(b).nests(_motion(a))


def test_auto_is_the_default_and_numbers_mean_what_they_did():
    assert MotionSpec(cycle_times_s=[2]).control_points == "auto"
    assert MotionSpec(cycle_times_s=[2]).control_points_list() == [AUTO]
    assert MotionSpec(cycle_times_s=[2], control_points=10).control_points_list() == [10]
    assert MotionSpec(cycle_times_s=[2], control_points=[15, 10]).control_points_list() == [10, 15]


def test_auto_run_records_the_m_tried(tmp_path):
    """The planar arm with m left to the tool: every case says which m it used and what each
    m tried gave; a found case's reason names its m."""
    data = yaml.safe_load((ROOT / "tests/studies/planar2.yaml").read_text())
    data["robot"]["urdf"] = str((ROOT / "tests/robots/planar2.urdf").resolve())
    del data["motion"]["control_points"]
    data["motion"]["cycle_times_s"] = [2]
    data["motion"]["objectives"] = ["equalize", "shortest"]
    study = tmp_path / "auto.yaml"
    study.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "altplan.cli", "run", str(study), "-o",
                           str(out), "--no-pdf", "--jobs", "1"], cwd=ROOT, capture_output=True,
                          text=True)
    assert proc.returncode in (0, 1), proc.stderr
    doc = json.loads((out / "results.json").read_text())
    for c in doc["cases"]:  # the time split the robustness benchmark reports, within the run
        parts = [t["wall_s"] for t in c["control_points_tried"]]
        assert all(w > 0 for w in parts) and c["ranges_routes_wall_s"] >= 0
        parts += [c["ranges_wall_s"] or 0.0, c["ranges_routes_wall_s"]]
        assert sum(parts) <= doc["provenance"]["wall_s"]
    for c in doc["cases"]:
        tried = [t["m"] for t in c["control_points_tried"]]
        assert tried and tried[0] == 10 and tried == sorted(tried)
        assert set(tried) <= set(AUTO_CONTROL_POINTS)
        assert c["control_points"] in tried and c["control_points_chosen"]
        if c["equal_life"] == "found":
            assert f"found at m = {c['control_points']}" in c["status_reason"]
        else:
            assert "tried m = " in c["status_reason"]
            assert not any(a.startswith("more control points") for a in c["advice"])
    for c in doc["cases"]:  # the trajectory is that of the m used
        csv = np.loadtxt(out / c["trajectory_csv"], delimiter=",", skiprows=1)
        assert csv.shape[0] == 2001


def _planar_at(p, motion, t_f_s, m=10):
    return SplineMotion(motion.q0, motion.qf, t_f_s, m, motion.k)


def test_a_start_outside_the_limits_at_a_higher_m_is_the_first_m_start(planar_design):
    """The two-link arm at 1 s: the uniform start is within every limit at m = 10 and over the
    shoulder's torque cap at m = 17 and 31 (146 %, 271 %); the ladder starts there from the
    m = 10 uniform motion, the same curve at 1 ms, and keeps a uniform start that is within."""
    from motion.control_points import ladder_motion
    from motion.modes import Design
    from motion.testmode import range_starts
    p, motion, _ = planar_design
    assert p.verify(motion, motion.initial_x()).feasible
    t = motion.time_grid(1e-3)
    for m in AUTO_CONTROL_POINTS[1:]:
        assert not p.verify(motion.with_control_points(m),
                            motion.with_control_points(m).initial_x()).feasible
        mo = ladder_motion(p, motion, m)
        assert mo.m == m and mo.x_start is not None and p.verify(mo, mo.initial_x()).feasible
        a, b = motion.sample(motion.initial_x(), t), mo.sample(mo.initial_x(), t)
        assert np.max(np.abs(a.q_rad - b.q_rad)) < 1e-9
        # the ranges search from both: the routes' start and m's own uniform motion
        starts = range_starts(mo, Design({}))
        assert len(starts) == 2 and np.array_equal(starts[1], mo.uniform_x())
    slow = _planar_at(p, motion, 4.0)  # slow enough: every m's uniform start is within
    assert ladder_motion(p, slow, 17).x_start is None
    assert len(range_starts(ladder_motion(p, slow, 17), Design({}))) == 1
    assert ladder_motion(p, motion, 10) is motion


def test_a_seeded_start_is_carried_and_an_infeasible_first_start_is_not(planar_design):
    from motion.control_points import ladder_motion
    from motion.testmode import seeded
    p, motion, _ = planar_design
    s = seeded(p.robot, motion, 1)
    mo = ladder_motion(p, s, 17)
    assert np.allclose(mo.initial_x(), mo.carry(s, s.initial_x()))
    fast = _planar_at(p, motion, 0.6)  # the uniform start over the cap at every m
    assert ladder_motion(p, fast, 17).x_start is None


def test_the_kept_motion_of_a_design_has_the_ladder_start(planar_design):
    """A run's "initial" CSV and its later passes use the start the design had (altplan.tasks)."""
    from altplan.tasks import _kept
    from motion.control_points import ladder_motion
    from motion.modes import Design
    p, motion, _ = planar_design
    d = Design({}, m=17)
    assert _kept(p, motion, d).x_start is not None
    assert np.array_equal(_kept(p, motion, d).initial_x(),
                          ladder_motion(p, motion, 17).initial_x())
    assert _kept(p, motion, Design({})) is motion


def test_the_last_m_solves_take_their_afs_at_1ms(planar_design):
    """From the last m of the ladder on, every solve's AFs come from motion.quadrature: a
    solve there ends equal at 1 ms, not only on its grid. Below it, the grid's own sum."""
    p, motion, _ = planar_design
    seq = AUTO_CONTROL_POINTS
    assert _problem_at(p, seq[0], seq) is p and _problem_at(p, seq[-2], seq) is p
    top = _problem_at(p, seq[-1], seq)
    assert top.af_dt_s == FINE_AF_DT_S and _problem_at(p, 59, seq).af_dt_s == FINE_AF_DT_S
    mo = motion.with_control_points(seq[-1])
    c = top.optimize(mo, [Equalize], verify_drake=False, max_rounds=1)
    grid = p.optimize(mo, [Equalize], verify_drake=False, max_rounds=1)
    own = LoadModel(top.robot, mo, top.dt_s, af_dt_s=top.af_dt_s).evaluate(c.x, grad=False).af
    assert np.max(np.abs(np.log(own / np.asarray(c.verification.af)))) < 1e-4  # 2.6e-5
    seen = LoadModel(p.robot, mo, p.dt_s).evaluate(grid.x, grad=False).af  # 7.0e-3 measured
    assert np.max(np.abs(np.log(seen / np.asarray(grid.verification.af)))) > 1e-3
