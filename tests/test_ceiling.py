"""The joints' ceiling (issue 15): how low every joint can be held at once.

``motion.ranges.ceiling`` runs ``motion.relaxations.MinMax`` (``min u`` s.t. ``log a_i <= u``)
and keeps the lowest ceiling of a motion within every limit; an equal-life motion at level L
holds every joint at L, so a ceiling ``APART`` or more above the bound (the weakest joint's
maximum alone) makes a case ``impossible`` although its ranges overlap one by one.
"""

import numpy as np

from altplan.results import IMPOSSIBLE, NOT_FOUND, _status
from conftest import not_equal, planar2_case
from motion.ranges import APART, JointRanges, ceiling, witnessed

NAMES = ["shoulder", "elbow"]


def _ranges(ceiling_over_bound: float, starts: int = 2) -> JointRanges:
    """Ranges that overlap joint by joint (bound 0.01, set by the elbow), with a ceiling
    ``ceiling_over_bound`` times the bound searched from ``starts`` starts."""
    r = JointRanges(np.array([1e-4, 1e-4]), np.array([1.0, 0.01]), [None] * 2, [None] * 2,
                    [True] * 2, [True] * 2, solves=9)
    level = 0.01 * ceiling_over_bound
    r.lower_ceiling(np.zeros(2), [level, 0.2 * level], np.ones(2))
    r.ceiling_starts = starts
    return r




def test_a_ceiling_apart_above_the_bound_is_impossible_and_says_why():
    r = _ranges(3.0)
    assert r.overlap(np.ones(2))[0] and r.held_apart(np.ones(2)) and not r.apart()
    status, reason, advice = _status(not_equal(), r, NAMES)
    assert status == IMPOSSIBLE
    assert "not held together" in reason and "2 starts" in reason
    assert "below shoulder's AF 0.03" in reason and "3x the level elbow reaches" in reason
    assert any(a.startswith("load elbow") for a in advice)


def test_a_ceiling_closer_than_apart_or_never_searched_decides_nothing():
    assert not _ranges(0.9 * APART).held_apart(np.ones(2))
    assert _status(not_equal(), _ranges(0.9 * APART), NAMES)[0] == NOT_FOUND
    # motions met only (no search of the ceiling): they say nothing about how low it goes
    assert not _ranges(10.0, starts=0).held_apart(np.ones(2))
    assert _status(not_equal(), _ranges(10.0, starts=0), NAMES)[0] == NOT_FOUND


def test_the_ceiling_is_the_lowest_highest_level_met():
    r = _ranges(3.0)
    r.lower_ceiling(np.ones(2), [0.05, 0.06], np.ones(2))  # higher: not kept
    assert r.ceiling_level == 0.03
    r.lower_ceiling(np.ones(2), [0.02, 0.025], np.ones(2))
    assert r.ceiling_level == 0.025 and r.ceiling_af == [0.02, 0.025]




def test_the_ceiling_where_equal_life_exists_falls_below_the_bound(tmp_path):
    """planar2 at 1 s (both objectives found there), ranges of the start motion alone: its
    levels are 2.4x apart, so the ceiling is searched, and it comes below APART times the
    bound, where it stops: it decides nothing (a search that did not lower the ceiling would
    call the case impossible)."""
    problem, motion = planar2_case(tmp_path)
    x0 = motion.initial_x()
    r = witnessed(problem, motion, [x0])
    start, bound = r.ceiling_level, r.level_bound(problem.T_n_h)[0]
    assert start > APART * bound
    ceiling(problem, motion, [x0], r)
    assert r.ceiling_starts == 1 and r.ceiling_level < APART * bound < start
    assert not r.held_apart(problem.T_n_h)


def test_the_ceiling_where_the_ranges_do_not_overlap_is_held_apart(tmp_path):
    """An elbow gearbox rated 100x higher (the ranges' own impossible case): no motion holds
    the shoulder down to the elbow's best level either; the ceiling's motion is within every
    limit, its highest level is the ceiling and it is below the start's."""
    problem, motion = planar2_case(tmp_path, elbow_rated_Nm=2000)
    x0 = motion.initial_x()
    r = witnessed(problem, motion, [x0])
    start = r.ceiling_level
    ceiling(problem, motion, [x0], r)
    v = problem.verify(motion, r.ceiling_x)
    assert v.feasible
    a = np.asarray(v.af) / problem.T_n_h
    assert a.max() == r.ceiling_level < start
    assert r.held_apart(problem.T_n_h) and r.ceiling_level > 100 * r.level_bound(problem.T_n_h)[0]


def test_results_json_gives_the_ceiling_of_a_case_searched_together_or_held_apart():
    from altplan.results import _ceiling_json

    held = _ceiling_json(_ranges(3.0), np.ones(2))
    assert held == {"level_per_h": 0.03, "af": [0.03, 0.006], "starts": 2, "held_apart": True}
    met_only = _ranges(3.0, starts=0)
    assert _ceiling_json(met_only, np.ones(2)) is None  # neither searched nor searched together
    met_only.closest_starts = 3  # a case searched together: the ceiling its motions met
    assert _ceiling_json(met_only, np.ones(2))["starts"] == 0
    assert not _ceiling_json(met_only, np.ones(2))["held_apart"]
    assert _ceiling_json(None, np.ones(2)) is None
