"""Below an auto-m design's ranges, the max-min route from the uniform motion runs only when the
route from the equalize optimum did not reach equal life (``uniform_maxmin=False``)."""

from dataclasses import replace

from conftest import stopped

from motion.modes import _found
from motion.objective import Shortest
from motion.testmode import design_shortest


class _Recorded:
    """``p`` whose ``optimize`` records each route's stages and solves it; the first plain
    ``Shortest`` solve (the equalize optimum's route) may be replaced by ``first``."""

    def __init__(self, p, first=None):
        self.p, self.first, self.calls = p, first, []

    def __getattr__(self, name):
        return getattr(self.p, name)

    def optimize(self, motion, stages, **kw):
        self.calls.append([s.__name__ for s in stages])
        if stages == [Shortest] and self.first is not None and len(self.calls) == 1:
            return self.first
        return self.p.optimize(motion, stages, **kw)


def _names(routes):
    return [r.name for r in routes]


def test_a_found_equalize_optimum_route_skips_the_uniform_maxmin(planar_design):
    p, motion, d = planar_design
    eq = d.cases["equalize"]
    rec = _Recorded(p)
    sh, routes, _ = design_shortest(rec, motion, eq, uniform_maxmin=False)
    assert _found(sh) and _names(routes) == ["the equalize optimum"]
    assert rec.calls == [["Shortest"]]
    # the default (a study that fixes m, or no ranges after) keeps the route
    both = _Recorded(p)
    _, routes, _ = design_shortest(both, motion, eq)
    assert _names(routes)[:2] == ["the equalize optimum", "max-min from the uniform motion"]


def test_an_equalize_optimum_route_not_found_still_gets_the_uniform_maxmin(planar_design):
    p, motion, d = planar_design
    eq = d.cases["equalize"]
    failed = stopped(d.cases["shortest"], "Positive directional derivative for linesearch")
    failed = replace(failed, x=motion.initial_x(),
                     verification=p.verify(motion, motion.initial_x()))
    assert not _found(failed)
    rec = _Recorded(p, failed)
    sh, routes, _ = design_shortest(rec, motion, eq, uniform_maxmin=False)
    assert "max-min from the uniform motion" in _names(routes) and _found(sh)
