"""Joints searched together (issue 15): ranges that overlap joint by joint can still not meet.

``motion.ranges.closest`` runs the narrowest-band search (``motion.relaxations.Band``) and keeps
the closest motion within every limit; ``altplan.results`` calls a case whose joints stay
``APART`` or more apart ``impossible``, and one closer than that ``not found`` with the ratio
in its reason.
"""

from pathlib import Path

import numpy as np
import pytest
import yaml

from altplan.results import FOUND, IMPOSSIBLE, NOT_FOUND, _status
from conftest import not_equal, planar2_case
from motion.ranges import APART, JointRanges, closest, witnessed

ROOT = Path(__file__).resolve().parents[1]
NAMES = ["shoulder", "elbow"]


def _ranges(ratio: float) -> JointRanges:
    """Ranges that overlap joint by joint, searched together to ``ratio`` apart."""
    r = JointRanges(np.array([1e-4, 1e-4]), np.array([1.0, 0.01]), [None] * 2, [None] * 2,
                    [True] * 2, [True] * 2, solves=9)
    r.closest_ratio, r.closest_af, r.closest_starts = ratio, [0.01 * ratio, 0.01], 3
    r.closest_converged = True
    return r




def test_apart_is_impossible_with_the_closest_motion_in_the_reason():
    r = _ranges(4.5)
    assert r.overlap(np.ones(2))[0] and r.apart()
    status, reason, advice = _status(not_equal(), r, NAMES)
    assert status == IMPOSSIBLE
    assert "not together" in reason and "4.5x apart" in reason and "3 starts" in reason
    assert "elbow at AF 0.01" in reason and "shoulder is at AF 0.045" in reason
    assert any(a.startswith("load elbow") for a in advice)


def test_closer_than_apart_stays_not_found_and_says_how_close():
    r = _ranges(0.9 * APART)
    assert not r.apart()
    status, reason, _ = _status(not_equal(), r, NAMES)
    assert status == NOT_FOUND and f"{0.9 * APART:.3g}x apart" in reason
    r.closest_starts, r.closest_af = 0, None  # not searched together: nothing to say
    assert "apart" not in _status(not_equal(), r, NAMES)[1]


def test_apart_needs_a_converged_search():
    """Searches stopped by their iteration limit may still have been closing in."""
    r = _ranges(4.5)
    r.closest_converged = False
    assert not r.apart()
    status, reason, _ = _status(not_equal(), r, NAMES)
    assert status == NOT_FOUND and "4.5x apart" in reason and "no search converged" in reason




def test_closest_meets_where_equal_life_exists(tmp_path):
    """planar2 at 1 s (both objectives found there): the band closes to equal life."""
    problem, motion = planar2_case(tmp_path)
    r = witnessed(problem, motion, [motion.initial_x()])
    closest(problem, motion, [motion.initial_x()], r)
    assert r.closest_starts == 1 and r.closest_converged and not r.apart()
    a = np.asarray(r.closest_af) / problem.T_n_h
    assert a.max() / a.min() == pytest.approx(r.closest_ratio) and r.closest_ratio < 1.01
    # the closest motion is within every limit, so it lies inside (and widened) the ranges
    assert np.all(r.lo <= np.asarray(r.closest_af)) and np.all(np.asarray(r.closest_af) <= r.hi)


def test_closest_stays_apart_where_the_ranges_do_not_overlap(tmp_path):
    """An elbow gearbox rated 100x higher (the ranges' own impossible case): apart as well."""
    problem, motion = planar2_case(tmp_path, elbow_rated_Nm=2000)
    r = witnessed(problem, motion, [motion.initial_x()])
    closest(problem, motion, [motion.initial_x()], r)
    assert r.closest_converged and r.apart() and r.closest_ratio > 100


def test_found_is_unaffected_by_the_together_search():
    c = not_equal()
    c.converged_equal = True
    c.verification.drake_max_rel_diff = 0.0
    assert _status(c, _ranges(10.0), NAMES)[0] == FOUND


@pytest.mark.slow  # every m up to 31 and the band there: about a minute
def test_auto_m_case_not_found_is_searched_together_and_says_so(tmp_path):
    """planar2 with the elbow's gearbox rated 100x higher and m left to the tool: every m is
    tried, the ranges stay disjoint, and the joints were also searched together (the band's
    figure is in results.json) before the case is called impossible."""
    import json

    from altplan.cli import main

    data = yaml.safe_load((ROOT / "tests/studies/planar2.yaml").read_text())
    data["robot"]["urdf"] = str((ROOT / "tests/robots/planar2.urdf").resolve())
    data["joints"][1]["gearbox"]["rated_torque_Nm"] = 2000
    data["motion"].pop("control_points")
    data["motion"]["objectives"] = ["equalize", "shortest"]
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out), "--no-pdf", "--cycle-times", "1"]) == 1
    for c in json.loads((out / "results.json").read_text())["cases"]:
        assert c["equal_life"] == "impossible", c["status_reason"]
        assert [t["m"] for t in c["control_points_tried"]] == [10, 17, 31]
        together = c["closest_together"]
        assert together["starts"] >= 1 and together["ratio"] > APART  # impossible by the ranges
        (lo0, _), (_, hi1) = c["af_reachable"]
        assert hi1 < lo0  # disjoint even with the band's motions added


def test_an_equalize_mode_found_stands_for_a_shortest_mode_not_found():
    """motion.modes.equalize_as_shortest: only when shortest failed and equalize did not;
    the shortest case then is the equalize motion, named so, with shortest's routes kept."""
    from dataclasses import replace

    from altplan.study import build_robot, load_study, poses_rad
    from altplan.plan import zero_failure_hours
    from motion.objective import Safeguards
    from motion.problem import Problem
    from motion.modes import Design, _found
    from motion.modes import equalize_as_shortest
    from motion.testmode import design
    from motion.trajectory import SplineMotion

    study = load_study(ROOT / "tests" / "studies" / "planar2.yaml")
    q0, qf = poses_rad(study)
    p = Problem(build_robot(study), zero_failure_hours(study), Safeguards(np.ones(2)), 0.01)
    d = design(p, SplineMotion(q0, qf, 1.0, 10, 3), ["equalize", "shortest"], ranges=False)
    eq, sh = d.cases["equalize"], d.cases["shortest"]
    assert _found(eq) and _found(sh)
    assert not equalize_as_shortest(d)  # both found: nothing to do
    failed = replace(sh, solve=replace(sh.solve, converged=False, message="Iteration limit"))
    d2 = Design({"equalize": eq, "shortest": failed}, {"shortest": []}, {})
    assert equalize_as_shortest(d2)
    kept = d2.cases["shortest"]
    assert _found(kept) and kept.objective == "shortest"
    np.testing.assert_array_equal(kept.x, eq.x)
    assert "no shortest route reached equal life" in kept.solve.message
    assert kept.solve.iterations == failed.solve.iterations  # the shortest routes' work
    assert d2.routes["shortest"][-1].name == "the equalize test mode, as it is"
    d3 = Design({"equalize": replace(eq, solve=replace(eq.solve, converged=False)),
                 "shortest": failed}, {}, {})
    assert not equalize_as_shortest(d3)  # neither found: stays not found


def _not_overlapping() -> JointRanges:
    """Ranges that do not overlap yet: the shoulder's minimum above the elbow's maximum."""
    return JointRanges(np.array([0.05, 1e-4]), np.array([1.0, 0.01]), [None] * 2, [None] * 2,
                       [True] * 2, [True] * 2, solves=9)


def test_ranges_that_overlap_only_with_the_bands_motions_get_their_ceiling(tmp_path,
                                                                           monkeypatch):
    """The band's motions widen every joint's range: ranges that overlap only then get their
    ceiling searched, which may decide the case."""
    import motion.control_points as cp
    from motion.modes import Design

    p, mo = planar2_case(tmp_path)
    r = _not_overlapping()
    calls = []

    def band(p, mo, starts, r, **kw):  # its motion brings the shoulder below the elbow's max
        calls.append("closest")
        r.lo[0], r.closest_ratio, r.closest_af = 1e-3, 3.0, [0.03, 0.01]
        r.closest_x = mo.initial_x()

    def held(p, mo, starts, r, **kw):
        calls.append("ceiling")
        r.ceiling_level, r.ceiling_af, r.ceiling_starts = 0.05, [0.05, 0.001], 1

    monkeypatch.setattr(cp, "closest", band)
    monkeypatch.setattr(cp, "ceiling", held)
    d = Design({}, ranges=r)
    cp._together(p, mo, d)
    assert calls == ["closest", "ceiling"]
    assert r.held_apart(p.T_n_h)
    status = _status(not_equal(), r, NAMES)[0]
    assert status == IMPOSSIBLE


def test_the_payloads_lever_runs_on_overlapping_ranges_not_held_apart_even_if_the_band_was(
        tmp_path, monkeypatch):
    """A band converged APART or more apart does not stop the lever (nor the refinement of the
    joint behind, which may leave the case not found); ranges held apart or not overlapping do."""
    import motion.control_points as cp
    from motion.modes import Design

    p, mo = planar2_case(tmp_path)
    asked = []
    monkeypatch.setattr(cp, "follow_lever", lambda p, mo, starts: asked.append(len(starts)))
    r = _ranges(4.5)
    r.closest_x = mo.initial_x()
    assert r.apart()
    cp._lever(p, mo, Design({}, ranges=r))
    assert asked == [2]  # from the closest motion and the start motion
    held = _ranges(1.5)
    held.ceiling_level, held.ceiling_af, held.ceiling_starts = 0.05, [0.05, 0.001], 1
    assert held.held_apart(p.T_n_h)
    cp._lever(p, mo, Design({}, ranges=held))
    cp._lever(p, mo, Design({}, ranges=_not_overlapping()))
    assert asked == [2]
