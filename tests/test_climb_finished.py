"""A climb to the next m that stopped short of converging near equal life is finished by one
equalize solve (motion.climb.climb; issue 15)."""

from dataclasses import replace

import pytest

import motion.problem as problem_module
from conftest import stopped
from motion.climb import climb
from motion.modes import _found, _level
from motion.objective import Equalize, Shortest


@pytest.mark.parametrize("over", [None, "joint1 torque 100.67 % of tau_max (allowed 100.0 %)"])
def test_a_climb_stopped_near_equal_life_is_finished_not_thrown_away(planar_design, monkeypatch,
                                                                     over):
    p, motion, d = planar_design
    fine = motion.with_control_points(17)
    real, calls = problem_module.optimize, []

    def optimize(robot, mo, stages, *a, **kw):
        c = real(robot, mo, stages, *a, **kw)
        # the climb as it ends on vendor arms: on its iteration limit, at equal life
        if stages[-1] is Shortest:
            c = stopped(c)
            if over:  # as seed 22 case01's climb ended: a torque just over at 1 ms
                c = replace(c, verification=replace(c.verification, violations=[over]))
        calls.append((stages[-1], c))
        return c
    monkeypatch.setattr(problem_module, "optimize", optimize)
    up, why = climb(p, d, motion, fine)
    assert [s for s, _ in calls] == [Shortest, Equalize]  # the climb, then one equalize solve
    assert up is not None and why == "", "the stopped climb was thrown away"
    sh = up.cases["shortest"]
    assert _found(sh) and sh.objective == "shortest"
    assert _level(sh) > _level(d.cases["shortest"]) * (1 + 1e-6)
    assert up.chosen["shortest"].endswith("finished to equal life by equalize")
    assert [r.name for r in up.routes["shortest"][-2:]] == [
        "the m = 10 shortest mode, at m = 17",
        "the m = 10 shortest mode, at m = 17, finished to equal life by equalize"]
    # its work counts the mode it started from, the climb and the finishing solve
    assert sh.solve.iterations == d.cases["shortest"].solve.iterations + sum(
        c.solve.iterations for _, c in calls)


def test_a_climb_thrown_away_says_why(planar_design, monkeypatch):
    """A climb not kept names the first limit its end state is over at 1 ms (and how many
    more), else how far from equal life it stopped, else how high it got: not just "no
    higher common level" whatever the cause."""
    from motion.climb import why_not
    p, motion, d = planar_design
    fine = motion.with_control_points(17)
    real = problem_module.optimize
    over = ["clearance a / b 19.4 mm at t = 4.414 s (required 20.0 mm)", "joint1 torque 101 %"]

    def optimize(robot, mo, stages, *a, **kw):  # every solve ends over two limits
        c = real(robot, mo, stages, *a, **kw)
        return replace(c, verification=replace(c.verification, violations=over))
    monkeypatch.setattr(problem_module, "optimize", optimize)
    up, why = climb(p, d, motion, fine)
    assert up is None and why == f"over a limit: {over[0]} (and 1 more)"
    sh = d.cases["shortest"]
    level = _level(sh)
    assert why_not(sh, level * 2) == "no higher common level (0.5x)"
    unequal = replace(stopped(sh), T_n_h=sh.T_n_h * [1.0, 1.5])
    assert why_not(unequal, level).startswith("not equal life: accelerated test times 2")
    assert why_not(unequal, level).endswith("% CV (Iteration limit reached)")
