"""A found shortest mode stands in for an equalize mode not found: an equal-life motion within
every limit is a minimum of Eq. (16) (``motion.modes.shortest_as_equalize``)."""

from dataclasses import replace

from conftest import stopped

from motion.modes import Design, _found
from motion.modes import shortest_as_equalize


def _copy(d: Design) -> Design:
    return Design(dict(d.cases), {k: list(v) for k, v in d.routes.items()}, dict(d.chosen))


def test_a_found_shortest_mode_is_kept_as_the_equalize_mode(planar_design):
    p, motion, d = planar_design
    d2 = _copy(d)
    sh = d2.cases["shortest"]
    # an equalize route that stopped on its iteration limit away from equal life
    eq = replace(stopped(d2.cases["equalize"]), x=motion.initial_x(),
                 verification=p.verify(motion, motion.initial_x()))
    d2.cases["equalize"] = eq
    assert not _found(eq)
    assert shortest_as_equalize(d2)
    kept = d2.cases["equalize"]
    assert _found(kept) and kept.objective == "equalize" and (kept.x == sh.x).all()
    # the work counted stays the equalize routes' own (as equalize_as_shortest keeps shortest's)
    assert kept.solve.iterations == eq.solve.iterations
    assert "the shortest test mode is the equalize found" in kept.solve.message
    assert d2.routes["equalize"][-1].name == "the shortest test mode, as it is"
    assert "kept the shortest test mode" in d2.chosen["equalize"]


def test_nothing_changes_when_equalize_is_found_or_shortest_is_not(planar_design):
    p, motion, d = planar_design
    d2 = _copy(d)
    assert not shortest_as_equalize(d2) and d2.cases["equalize"] is d.cases["equalize"]
    d3 = _copy(d)
    d3.cases["shortest"] = stopped(d3.cases["shortest"], "Positive directional derivative")
    d3.cases["equalize"] = stopped(d3.cases["equalize"])
    assert not shortest_as_equalize(d3) and not _found(d3.cases["equalize"])
