"""A max-min route whose equal-life solve broke down far from equal life is tried again from
the same relaxation through ``Band`` (``motion.testmode._banded``, issue 15)."""

from dataclasses import replace
from pathlib import Path

import pytest
from conftest import stopped as _stopped

from altplan.tasks import _case
from motion.load import LoadModel
from motion.modes import FINISH_CV, _found, _level
from motion.objective import Shortest
from motion.relaxations import Band, MaxMin
from motion.solver import solve
from motion.testmode import _banded, _maxmin_routes

ROOT = Path(__file__).resolve().parents[1]


def test_only_a_route_that_failed_far_from_equal_life_is_banded(planar_design):
    p, motion, d = planar_design
    sh = d.cases["shortest"]
    assert _found(sh) and not _banded(sh)
    near = _stopped(sh)  # within every limit, at equal life: finish_shortest's, not the band's
    assert near.feasible and near.t_accel_cv <= FINISH_CV and not _banded(near)
    over = replace(near, verification=replace(near.verification, violations=["torque J1"]))
    assert not _found(over) and not _banded(over)  # a limit overrun at equal life: no band
    far = replace(near, x=motion.initial_x(), verification=p.verify(motion, motion.initial_x()))
    assert far.t_accel_cv > FINISH_CV and not _banded(far)  # an iteration limit: no breakdown
    broke = _stopped(far, "More than 3*n iterations in LSQ subproblem")
    assert _banded(broke)


class _Recorded:
    """``p`` whose ``optimize`` records the stages it was given and fails the plain route."""

    def __init__(self, p, failed):
        self.p, self.failed, self.calls = p, failed, []

    def __getattr__(self, name):
        return getattr(self.p, name)

    def optimize(self, motion, stages, **kw):
        self.calls.append([s.__name__ for s in stages])
        c = self.p.optimize(motion, stages, **kw)
        return self.failed if stages == [Shortest] else c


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


@pytest.mark.slow  # a UR5 with collision geometry at m = 17: four solves
def test_the_band_reaches_equal_life_where_shortest_broke_down():
    study, p, motion = _case(str(ROOT / "tests" / "studies" / "ur5_band_route.yaml"), 4.5, 17)
    load = LoadModel(p.robot, motion, p.dt_s)
    relaxed = solve(MaxMin(load, p.T_n_h, p.safeguards), motion.initial_x(), maxiter=200)
    kw = dict(x0=relaxed.x, verify_drake=False)
    plain = p.optimize(motion, [Shortest], **kw)
    assert _banded(plain)  # the failure the route is for: without it this test cannot pass
    banded = p.optimize(motion, [Band, Shortest], **kw)
    assert _found(banded) and _level(banded) > 0
