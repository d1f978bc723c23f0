"""A case not found below the ladder's last m: its ranges there, carried up (motion.verdict).

The two-link planar arm, with the elbow's rated life made a million times the shoulder's: no
motion can give both joints the same accelerated test time, so the ranges do not overlap at any
m (a fixture where the verdict is known, not a tuned case).
"""

import time
from pathlib import Path

import numpy as np
import pytest

from altplan.study import build_robot, load_study, poses_rad
from motion.control_points import _final_ranges, design_auto
from motion.modes import Design
from motion.objective import Safeguards
from motion.problem import Problem
from motion.ranges import reachable
from motion.trajectory import SplineMotion
from motion.verdict import carried, from_extremes

ROOT = Path(__file__).resolve().parents[1]
PLANAR = ROOT / "tests" / "studies" / "planar2.yaml"
T_FAR = np.array([1.0, 1e6])  # the elbow needs a million times the shoulder's hours


@pytest.fixture(scope="module")
def far():
    study = load_study(PLANAR)
    robot = build_robot(study, PLANAR)
    q0, qf = poses_rad(study)
    p = Problem(robot, T_FAR, Safeguards(np.ones(2)), study.motion.dt_s)
    return p, SplineMotion(q0, qf, 2.0, 10, 3), SplineMotion(q0, qf, 2.0, 17, 3)


def test_ranges_carried_up_are_the_same_motions_and_then_only_widen(far):
    """Carried to m = 17 the m = 10 extremes keep their AFs (the same curves, re-verified at
    1 ms); the searches from them there can only widen each joint, and the apart verdict of a
    lower m's band does not carry (no search together at m = 17 yet)."""
    p, coarse, fine = far
    r = reachable(p, coarse, [coarse.initial_x()], lazy=True, perturbed=0)
    assert not r.overlap(T_FAR)[0]
    r.closest_converged = True  # as if a band had converged at m = 10
    up = carried(p, coarse, fine, r)
    assert np.allclose(up.lo, r.lo, rtol=1e-9) and np.allclose(up.hi, r.hi, rtol=1e-9)
    assert up.coarse_m == 10 and up.solves == r.solves and not up.closest_converged
    assert up.lo_x[0].size == fine.initial_x().size
    from_extremes(p, fine, up)
    j_lo, j_hi = r.overlap(T_FAR)[1], r.level_bound(T_FAR)[1]
    assert up.solves >= r.solves + 2  # the two deciding extremes, searched at m = 17
    assert up.hi_starts[j_hi] == r.hi_starts[j_hi] + 1
    assert up.lo_starts[j_lo] == r.lo_starts[j_lo] + 1
    assert np.all(up.hi >= r.hi * (1 - 1e-9)) and np.all(up.lo <= r.lo * (1 + 1e-9))
    assert not up.overlap(T_FAR)[0]


@pytest.mark.slow
def test_a_case_whose_ranges_do_not_overlap_below_the_last_m_skips_its_design(far):
    """The ladder (10, 17): not found at m = 10, its ranges there do not overlap and neither do
    the deciding extremes searched again at m = 17, so m = 17 is tried by its ranges only: the
    modes are m = 10's, carried, and the case says why at m = 17."""
    p, coarse, _ = far
    t0 = time.perf_counter()
    d, mo, tried = design_auto(p, coarse, ["equalize", "shortest"], sequence=(10, 17))
    wall = time.perf_counter() - t0
    assert [t.m for t in tried] == [10, 17] and mo.m == 17 and d.m == 17
    # each second counted once: the range searches are the ranges' wall, not m = 17's
    assert 0 <= tried[-1].wall_s < d.ranges.wall_s
    assert sum(t.wall_s for t in tried) + d.ranges.wall_s <= wall
    assert set(tried[-1].outcome.values()) == {"ranges do not overlap"}
    assert d.ranges.coarse_m == 10 and not d.ranges.overlap(T_FAR)[0]
    for c in d.cases.values():  # carried to m = 17 and verified there
        assert c.x.size == mo.initial_x().size
        assert c.verification.af == pytest.approx(p.verify(mo, c.x).af, rel=1e-12)


def test_the_ranges_searched_below_the_last_m_are_kept_or_widen_the_last_ms(far):
    """What the ladder does with the m below's ranges after the last m's design
    (control_points._final_ranges): that m kept, they are its ranges; the last m kept, their
    motions widen its ranges and their searches count as its work."""
    p, coarse, fine = far
    r = reachable(p, coarse, [coarse.initial_x()], lazy=True, perturbed=0)
    up = carried(p, coarse, fine, r)
    kw = dict(seed=0, minima=True, perturbed=0, maxiter=100, lazy=True)
    kept = Design({})
    _final_ranges(p, coarse, kept, {10: r, 17: up}, kw)
    assert kept.ranges is r
    last, alone = Design({}), Design({})
    _final_ranges(p, fine, last, {10: r, 17: up}, kw)
    _final_ranges(p, fine, alone, None, kw)
    assert np.all(last.ranges.hi >= up.hi * (1 - 1e-9))
    assert np.all(last.ranges.lo <= up.lo * (1 + 1e-9))
    assert last.ranges.solves == alone.ranges.solves + up.solves
