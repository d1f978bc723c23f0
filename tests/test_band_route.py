"""A max-min route whose equal-life solve broke down far from equal life is tried again from
the same relaxation through ``Band`` (``motion.testmode._broke_down``, issue 15)."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import stopped as _stopped

from altplan.tasks import _case
from motion.load import LoadModel
from motion.modes import FINISH_CV, _found, _level
from motion.objective import Shortest
from motion.ranges import JointRanges
from motion.relaxations import Band, MaxMin
from motion.slsqp import solve
from motion.testmode import _broke_down, _maxmin_routes

ROOT = Path(__file__).resolve().parents[1]


def test_only_a_route_that_broke_down_far_from_equal_life_counts(planar_design):
    p, motion, d = planar_design
    sh = d.cases["shortest"]
    assert _found(sh) and not _broke_down(sh)
    near = _stopped(sh)  # within every limit, at equal life: finish_shortest's, not the band's
    assert near.feasible and near.t_accel_cv <= FINISH_CV and not _broke_down(near)
    over = replace(near, verification=replace(near.verification, violations=["torque J1"]))
    assert not _found(over) and not _broke_down(over)  # a limit overrun at equal life: no band
    far = replace(near, x=motion.initial_x(), verification=p.verify(motion, motion.initial_x()))
    assert far.t_accel_cv > FINISH_CV and not _broke_down(far)  # an iteration limit: no breakdown
    broke = _stopped(far, "More than 3*n iterations in LSQ subproblem")
    assert _broke_down(broke)


class _Recorded:
    """``p`` whose ``optimize`` records the stages it was given and returns ``plain`` (in
    turn) for each plain ``Shortest`` route; the band route is solved."""

    def __init__(self, p, *plain):
        self.p, self.plain, self.calls = p, list(plain), []

    def __getattr__(self, name):
        return getattr(self.p, name)

    def optimize(self, motion, stages, **kw):
        self.calls.append([s.__name__ for s in stages])
        if stages == [Shortest]:
            return self.plain.pop(0)
        return self.p.optimize(motion, stages, **kw)


def test_the_band_route_follows_a_failed_route_and_no_other(planar_design):
    p, motion, d = planar_design
    kw = dict(verify_drake=False, af_initial=d.cases["shortest"].af_initial)
    starts = [("max-min from the uniform motion", motion.initial_x())]
    failed = replace(_stopped(d.cases["shortest"], "More than 3*n iterations in LSQ subproblem"),
                     x=motion.initial_x(), verification=p.verify(motion, motion.initial_x()))
    rec = _Recorded(p, failed)
    tried, relaxed = _maxmin_routes(rec, motion, starts, kw)
    assert rec.calls == [["Shortest"], ["Band", "Shortest"]] and len(relaxed) == 1
    assert [n for n, _ in tried] == ["max-min from the uniform motion",
                                     "max-min from the uniform motion, through the narrowest band"]
    assert _found(tried[1][1])
    ok = _Recorded(p, d.cases["shortest"])
    _maxmin_routes(ok, motion, starts, kw)
    assert ok.calls == [["Shortest"]]
    # a relaxation whose weakest joint is below the level already found: no band route
    above = _Recorded(p, failed)
    _maxmin_routes(above, motion, starts, kw, floor=10 * _level(d.cases["shortest"]))
    assert above.calls == [["Shortest"]]
    # ... or ranges that do not overlap: no band brings such joints together
    apart = _Recorded(p, failed)
    _maxmin_routes(apart, motion, starts, kw, ranges=JointRanges(np.ones(2), np.full(2, 1e-3)))
    assert apart.calls == [["Shortest"]]
    # ... found by another plain route of the same call (the band routes come after them)
    sh = d.cases["shortest"]
    high = replace(sh, verification=replace(sh.verification, af=list(10 * np.asarray(
        sh.verification.af))))
    two = _Recorded(p, failed, high)
    tried, _ = _maxmin_routes(two, motion, starts + [("a second start", motion.initial_x())], kw)
    assert two.calls == [["Shortest"], ["Shortest"]] and len(tried) == 2


@pytest.mark.slow  # a UR5 with collision geometry at m = 17: three solves
def test_the_band_and_shortest_reach_equal_life_from_the_relaxation():
    """The vendor case the band route was built on: Shortest from the max-min relaxation broke
    down ("More than 3*n iterations in LSQ subproblem" at CV 1.6 after 221 iterations), then,
    since 88eada9, ended on its iteration limit at CV 0.01 % outside a limit (705 iterations).
    Since 556f0ba (the 1 ms clearance misses sampled in the next round) the routes from the
    relaxation find it, above the case's shortest mode without them (1.29e-7 / h, 9 % of its
    bound). Which route does depends on the machine's last bits: on the machine before, Shortest
    3.24e-7 / h and the band then Shortest 2.71e-7, both found; on an AMD EPYC (2026-12-24)
    Shortest 2.58e-7, found, and the band route stopped 1.27x apart ("came no closer in 60
    iterations") outside its speed limits. Both routes are kept (the design takes the better);
    the rule that picks the band is this file's first tests'."""
    study, p, motion = _case(str(ROOT / "tests" / "studies" / "ur5_band_route.yaml"), 4.5, 17)
    load = LoadModel(p.robot, motion, p.dt_s)
    relaxed = solve(MaxMin(load, p.T_n_h, p.safeguards), motion.initial_x(), maxiter=200)
    kw = dict(x0=relaxed.x, verify_drake=False)
    plain = replace(p, settle_iterations=0).optimize(motion, [Shortest], **kw)
    banded = p.optimize(motion, [Band, Shortest], **kw)
    found = [_level(c) for c in (plain, banded) if _found(c)]
    assert found, (plain.solve.message, banded.solve.message)
    assert max(found) > 1.29e-7
