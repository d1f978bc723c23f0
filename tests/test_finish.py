"""A shortest route that stopped short of equal life is finished by one equalize solve
(``motion.testmode.finish_shortest``, issue 15): SLSQP's ``Shortest`` at m = 31 often ends on
its iteration limit within every limit and within a fraction of a percent of equal life, at a
level well above the equalize mode that would otherwise stand in for it."""

from dataclasses import replace

import pytest
from conftest import stopped as _stopped

from motion.control_points import _settled
from motion.modes import FINISH_CV, Design, _found, _level
from motion.testmode import finish, finish_shortest


def test_a_stopped_route_near_equal_life_is_finished_and_kept(planar_design):
    p, motion, d = planar_design
    sh, eq = d.cases["shortest"], d.cases["equalize"]
    stopped = _stopped(sh)
    assert not _found(stopped) and stopped.feasible and stopped.t_accel_cv <= FINISH_CV
    d2 = Design({"equalize": eq, "shortest": stopped}, {"shortest": []}, {})
    d2.note_unfinished("max-min from the uniform motion", stopped)
    assert d2.unfinished is not None
    assert finish_shortest(p, motion, d2)
    kept = d2.cases["shortest"]
    assert _found(kept) and kept.objective == "shortest"
    assert _level(kept) == pytest.approx(_level(sh), rel=1e-3)  # it was nearly there
    assert d2.routes["shortest"][-1].name == ("max-min from the uniform motion, finished to "
                                             "equal life by equalize")
    assert "finished to equal life" in d2.chosen["shortest"]
    assert d2.finished_only  # found only by finishing: the auto-m ladder goes on
    assert not _settled(d2)
    assert d2.unfinished is None and not finish_shortest(p, motion, d2)  # once


def test_a_found_mode_beaten_by_a_finished_route_still_settles_the_ladder(planar_design):
    p, motion, d = planar_design
    sh, eq = d.cases["shortest"], d.cases["equalize"]
    if _level(eq) >= _level(sh):
        pytest.skip("the equalize mode is not below the shortest one here")
    d2 = Design({"equalize": eq, "shortest": replace(eq, objective="shortest")},
                {"shortest": []}, {})
    d2.note_unfinished("the equalize optimum", _stopped(sh))
    assert finish_shortest(p, motion, d2)
    assert _level(d2.cases["shortest"]) > _level(eq)
    assert not d2.finished_only and _settled(d2)  # a route of its own had found it


def test_only_routes_within_every_limit_and_near_equal_life_are_remembered(planar_design):
    p, motion, d = planar_design
    d2 = Design({"shortest": _stopped(d.cases["shortest"])}, {"shortest": []}, {})
    uniform = replace(d.cases["shortest"], x=motion.initial_x(),
                      verification=p.verify(motion, motion.initial_x()))
    assert uniform.t_accel_cv > FINISH_CV
    d2.note_unfinished("uniform", _stopped(uniform))
    assert d2.unfinished is None
    d2.note_unfinished("found", d.cases["shortest"])  # found: nothing to finish
    assert d2.unfinished is None


def test_a_found_mode_is_not_replaced_by_a_lower_one(planar_design):
    p, motion, d = planar_design
    sh = d.cases["shortest"]
    d2 = Design({"shortest": sh}, {"shortest": []}, {})
    lower = _stopped(d.cases["equalize"])
    if _level(lower) >= _level(sh):
        pytest.skip("the equalize mode is not below the shortest one here")
    d2.note_unfinished("lower", lower)
    assert d2.unfinished is not None
    assert not finish_shortest(p, motion, d2)  # nothing to gain: no solve
    assert d2.cases["shortest"] is sh and d2.routes["shortest"] == []


def test_an_equalize_mode_not_found_is_tried_from_the_finished_shortest_mode(planar_design):
    """The fixed-m path (``design``) and the auto-m ladder share :func:`finish`: a finished
    shortest mode is also an equalize start (an equal-life motion is a minimum of Eq. 16)."""
    p, motion, d = planar_design
    sh, eq = d.cases["shortest"], d.cases["equalize"]
    uniform = replace(eq, x=motion.initial_x(), verification=p.verify(motion, motion.initial_x()))
    d2 = Design({"equalize": _stopped(uniform), "shortest": _stopped(sh)},
                {"shortest": [], "equalize": []}, {})
    d2.note_unfinished("max-min from the uniform motion", _stopped(sh))
    assert not _found(d2.cases["equalize"])
    assert finish(p, motion, d2)
    assert _found(d2.cases["shortest"]) and _found(d2.cases["equalize"])
    assert d2.routes["equalize"][-1].name == "the finished shortest test mode"
    assert d2.chosen["equalize"] == "kept the route from the finished shortest test mode"


def test_finish_tries_no_equalize_route_when_nothing_was_finished(planar_design):
    p, motion, d = planar_design
    eq = _stopped(d.cases["equalize"])
    d2 = Design({"equalize": eq, "shortest": d.cases["shortest"]}, {"equalize": []}, {})
    assert not finish(p, motion, d2)  # nothing remembered: no solve at all
    assert d2.routes["equalize"] == [] and d2.cases["equalize"] is eq
    # a route remembered but below the mode found: finish_shortest solves nothing, nor does
    # the equalize route that would follow a finished mode
    sh = d.cases["shortest"]
    lower = _stopped(d.cases["equalize"])
    if _level(lower) >= _level(sh):
        pytest.skip("the equalize mode is not below the shortest one here")
    d2.note_unfinished("lower", lower)
    assert d2.unfinished is not None and not finish(p, motion, d2)
    assert d2.routes["equalize"] == [] and d2.cases["equalize"] is eq


def test_design_at_a_fixed_m_finishes_only_with_its_fallback(planar_design, monkeypatch):
    """``design`` calls :func:`finish` (the fixed-m path); an auto-m design (``fallback=False``)
    leaves it to the ladder."""
    import motion.testmode as tm
    p, motion, _ = planar_design
    calls = []
    monkeypatch.setattr(tm, "finish", lambda *a, **k: calls.append(a[2]) or False)
    d = tm.design(p, motion, ["equalize", "shortest"], ranges=False)
    assert calls == [d]
    tm.design(p, motion, ["equalize", "shortest"], ranges=False, fallback=False)
    assert len(calls) == 1


def test_a_later_pass_returns_the_csvs_of_the_modes_it_finished(planar_design):
    """A searched series' later passes (``altplan.tasks``) finish too: the shortest mode and
    the equalize mode tried from it, each with its 1 ms CSV."""
    from altplan.tasks import _finished
    p, motion, d = planar_design
    uniform = replace(d.cases["equalize"], x=motion.initial_x(),
                      verification=p.verify(motion, motion.initial_x()))
    d2 = Design({"equalize": _stopped(uniform), "shortest": _stopped(d.cases["shortest"])},
                {"shortest": [], "equalize": []}, {})
    d2.note_unfinished("max-min from the uniform motion", _stopped(d.cases["shortest"]))
    got = _finished(p, motion, d2, False)
    assert got.changed and got.csvs == ("shortest", "equalize")
    assert set(got.files) == {"shortest", "equalize"}
    assert _found(got.design.cases["equalize"])
    nothing = _finished(p, motion, got.design, False)  # nothing left to finish
    assert not nothing.changed and nothing.csvs == () and nothing.files == {}
