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
    up = climb(p, d, motion, fine)
    assert [s for s, _ in calls] == [Shortest, Equalize]  # the climb, then one equalize solve
    assert up is not None, "the stopped climb was thrown away"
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
