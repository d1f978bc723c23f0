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
    real, real_climb = climb_module.carried, climb_module.climb
    routes_s = []  # the m = 10 design's wall of its ranges' routes

    def carried(*a):
        r = real(*a)
        below.append((r.solves, list(r.hi_starts), r.wall_s))
        return r

    def climb(p, d, *a):
        routes_s.append(d.ranges_routes_wall_s)
        return real_climb(p, d, *a)
    monkeypatch.setattr(climb_module, "carried", carried)
    monkeypatch.setattr(climb_module, "climb", climb)
    d, kept, tried = run()
    assert [t.m for t in tried] == [10, 17] and kept.m == d.m == 17
    assert tried[1].outcome == {"shortest": "found", "equalize": "found"}
    assert [t.climb_only for t in tried] == [False, True]
    # the m = 10 design's routes from its ranges' maximisers still count, once
    assert routes_s[0] > 0 and d.ranges_routes_wall_s == routes_s[0]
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
    (solves, starts, wall_s), = below
    assert r.hi_searched[j] and r.hi_starts[j] == starts[j] + 1 and r.solves > solves
    assert r.wall_s > wall_s  # that search's wall is the ranges', not the climb's trial
    assert r.hi_x[j].size == 2 * (17 - 4)
    # every mode carried: the same curves at 17, verified there
    assert np.all(np.isfinite(r.hi))


def test_a_climb_that_gains_too_little_keeps_the_m_below(planar_ladder, monkeypatch):
    p, run = planar_ladder
    monkeypatch.setattr(climb_module, "MIN_GAIN", 1e6)
    d, kept, tried = run()
    assert [t.m for t in tried] == [10, 17] and kept.m == d.m == 10
    # the level it reached is recorded, and why it was not kept
    assert tried[1].climb_only and tried[1].level > tried[0].level
    gain = 100 * (tried[1].level / tried[0].level - 1)
    assert tried[1].outcome["shortest"] == f"{gain:.1f} % higher, under the 1e+08 % a climb must gain"
    assert d.ranges.coarse_m is None and d.cases["shortest"].x.size == 2 * (10 - 4)


def test_a_climbed_case_is_not_said_to_have_no_design_of_its_own(planar_design):
    """Its ranges carry the m below's (``coarse_m``) as an impossible case's do, but it has a
    design at the m kept: a status other than found (e.g. the Drake re-check disagreeing) must
    not say "decided by its ranges, with no design of its own"."""
    import copy

    from altplan.results import FOUND, NOT_FOUND, _with_m
    from motion.control_points import Trial
    from motion.ranges import witnessed
    p, motion, d = planar_design
    d = copy.deepcopy(d)
    d.ranges = witnessed(p, motion, [d.cases["shortest"].x])
    d.ranges.coarse_m = 10
    d.m = 17
    both = {"shortest": "found", "equalize": "found"}
    d.m_tried = [Trial(10, both, 1e-6, 1.0), Trial(17, both, 2e-6, 1.0, climb_only=True)]
    reason, _ = _with_m("shortest", NOT_FOUND, "not equal", [], d)
    assert reason == ("not equal (tried m = 10, 17; shown: m = 17, climbed from the m = 10 mode "
                      "after its ranges)")
    reason, _ = _with_m("shortest", FOUND, "equal", [], d)
    assert reason == ("equal; found at m = 17, climbed from the m = 10 mode after its ranges "
                      "(m = 10: found)")
    reason, _ = _with_m("equalize", FOUND, "equal", [], d)
    assert reason == ("equal; found at m = 17, the m = 10 mode carried up unchanged (the same "
                      "curve) (m = 10: found)")
    d.m_tried[-1] = Trial(17, {"shortest": "ranges do not overlap"}, None, 1.0)  # impossible_at
    reason, _ = _with_m("shortest", NOT_FOUND, "not equal", [], d)
    assert "was decided by its ranges, with no design of its own" in reason
