"""A found case that the auto-m ladder stopped at CLIMB_MAX_M climbs once more after its ranges,
with the bound searched again at the higher m (motion.climb.climb_past_cap; issue 15). The
planar arm at t_f = 1 s with the cap at m = 10 and the ladder (10, 17)."""

import numpy as np
import pytest

import motion.climb as climb_module
import motion.control_points as cp
from motion.modes import _found, _level
from motion.trajectory import SplineMotion


@pytest.fixture
def planar_ladder(planar_design, monkeypatch):
    p, motion, _ = planar_design
    monkeypatch.setattr(cp, "CLIMB_MAX_M", 10)

    def run():
        start = SplineMotion(motion.q0, motion.qf, motion.t_f_s, 10, 3)
        return cp.design_auto(p, start, ["equalize", "shortest"], sequence=(10, 17))
    return p, run


def test_a_capped_case_climbs_after_its_ranges_and_its_bound_is_searched_there(planar_ladder,
                                                                               monkeypatch):
    p, run = planar_ladder
    below = []  # the m = 10 ranges' counts as carried up, before any search at m = 17
    real = climb_module.carried

    def carried(*a):
        r = real(*a)
        below.append((r.solves, list(r.hi_starts)))
        return r
    monkeypatch.setattr(climb_module, "carried", carried)
    d, kept, tried = run()
    assert [t.m for t in tried] == [10, 17] and kept.m == d.m == 17
    assert tried[1].outcome == {"shortest": "found", "equalize": "found"}
    sh = d.cases["shortest"]
    assert _found(sh) and _found(d.cases["equalize"]) and sh.x.size == 2 * (17 - 4)
    assert _level(sh) >= tried[0].level * (1 + climb_module.MIN_GAIN)
    assert d.chosen["shortest"].endswith("then from the m = 10 shortest mode at m = 17")
    r = d.ranges
    assert r.coarse_m == 10  # the m = 10 searches, carried up
    bound, j = r.level_bound(p.T_n_h)
    assert bound >= _level(sh) * (1 - 1e-9)
    # the bound's joint searched again at m = 17, from its carried maximum: one more start
    # than at m = 10, and that search's work counted
    (solves, starts), = below
    assert r.hi_searched[j] and r.hi_starts[j] == starts[j] + 1 and r.solves > solves
    assert r.hi_x[j].size == 2 * (17 - 4)
    # every mode carried: the same curves at 17, verified there
    assert np.all(np.isfinite(r.hi))


def test_a_climb_that_gains_too_little_keeps_the_m_below(planar_ladder, monkeypatch):
    p, run = planar_ladder
    monkeypatch.setattr(climb_module, "MIN_GAIN", 1e6)
    d, kept, tried = run()
    assert [t.m for t in tried] == [10, 17] and kept.m == d.m == 10
    assert tried[1].outcome == {"shortest": "no higher common level"} and tried[1].level is None
    assert d.ranges.coarse_m is None and d.cases["shortest"].x.size == 2 * (10 - 4)
