"""Iteration budgets of auto-m studies (issue 15): a correction round after the first
settles over at most ``ROUND_SETTLE`` iterations (motion.solver.optimize), and the max-min
relaxations that rank the starts of Shortest's routes stop at the problem's
``relaxation_maxiter`` (motion.testmode._maxmin_routes); equal-life solves stop once their
joints come no closer (tests/test_progress_watch.py). A study that fixes m keeps each as the
paper's runs had it."""

from dataclasses import replace


import motion.solver as solver
import motion.testmode as testmode
from altplan.study import load_study
from conftest import planar_auto_and_fixed
from altplan.tasks import problem
from motion.control_points import PROGRESS_ITERATIONS, RELAXATION_ITERATIONS, SETTLE_ITERATIONS
from motion.objective import Shortest
from motion.problem import Problem
from motion.relaxations import MaxMin



def _recording(monkeypatch, module):
    """Every ``solve`` call of ``module`` as (objective, settle, maxiter)."""
    calls, real = [], module.solve

    def rec(obj, x0, **kw):
        calls.append((obj, kw.get("settle", 0), kw.get("maxiter")))
        return real(obj, x0, **kw)
    monkeypatch.setattr(module, "solve", rec)
    return calls


def test_later_rounds_settle_over_the_shorter_window(planar_design, monkeypatch):
    p, motion, d = planar_design
    calls = _recording(monkeypatch, solver)
    x0 = d.cases["shortest"].x
    for window in (SETTLE_ITERATIONS, 0):
        calls.clear()
        # from the found mode: its first round's 10 ms optimum is corrected at 1 ms again
        c = replace(p, settle_iterations=window).optimize(motion, [Shortest], x0=x0,
                                                          verify_drake=False)
        settles = [s for _, s, _ in calls]
        assert len(settles) == c.rounds >= 2
        assert settles == [window] + [min(window, solver.ROUND_SETTLE)] * (c.rounds - 1)


def test_the_relaxations_stop_at_the_problems_budget(planar_design, monkeypatch):
    p, motion, _ = planar_design
    calls = _recording(monkeypatch, testmode)
    kw = dict(verify_drake=False, maxiter=50)
    for budget in (7, 200):
        calls.clear()
        testmode._maxmin_routes(replace(p, relaxation_maxiter=budget), motion,
                                [("uniform", motion.initial_x())], kw)
        assert [it for obj, _, it in calls if isinstance(obj, MaxMin)] == [budget]


def test_only_an_auto_m_study_gets_the_shorter_budgets(tmp_path):
    auto, fixed = planar_auto_and_fixed(tmp_path)
    assert problem(load_study(auto)).relaxation_maxiter == RELAXATION_ITERATIONS
    assert problem(load_study(fixed)).relaxation_maxiter == Problem.relaxation_maxiter == 200
    assert RELAXATION_ITERATIONS < 200
    # equal-life solves that come no closer (motion.slsqp.ProgressWatch): auto m only
    assert problem(load_study(auto)).progress_iterations == PROGRESS_ITERATIONS > 0
    assert problem(load_study(fixed)).progress_iterations == Problem.progress_iterations == 0
