"""The joint behind at a finer m (motion.refine, issue 15): only for a design not found whose
ranges overlap, and then over that joint's fine control points with the others' curves kept."""

import copy
from dataclasses import replace

import numpy as np
from conftest import stopped

from motion.modes import _found
from motion.ranges import closest, witnessed
from motion.refine import _carry_design, behind, refine_behind
from motion.subspace import JointControlPoints


def _not_found(p, motion, d):
    """``d`` with its shortest mode as a stopped route, its ranges and closest motion."""
    d = copy.deepcopy(d)
    d.cases["shortest"] = stopped(d.cases["shortest"])
    d.ranges = witnessed(p, motion, [motion.initial_x(), d.cases["equalize"].x])
    closest(p, motion, [motion.initial_x()], d.ranges, maxiter=50)
    return d


def test_only_a_design_not_found_with_overlapping_ranges_is_refined(planar_design):
    p, motion, d = planar_design
    assert behind(d, p.T_n_h) is None  # no ranges
    nf = _not_found(p, motion, d)
    j = behind(nf, p.T_n_h)
    a = np.asarray(nf.ranges.closest_af) / p.T_n_h
    assert j == int(np.argmin(a))
    found = copy.deepcopy(nf)
    found.cases["shortest"] = d.cases["shortest"]
    assert behind(found, p.T_n_h) is None  # every objective found
    apart = copy.deepcopy(nf)
    apart.ranges.lo[:] = 1e3 * apart.ranges.hi.max()  # ranges that do not overlap
    assert behind(apart, p.T_n_h) is None
    assert refine_behind(p, motion, copy.deepcopy(nf), fine_m=12) is None  # knots do not nest


def test_a_band_apart_at_the_coarse_m_is_refined_and_only_the_fine_band_can_show_it_apart(
        planar_design):
    """A band converged 2x or more apart is a local optimum over the coarse curves: the joint
    behind is still refined, and whether the joints are apart is then the fine band's to say
    (robustness seed 29 case03: impossible at m = 31 on one machine, found on another)."""
    p, motion, d = planar_design
    nf = _not_found(p, motion, d)
    nf.ranges.closest_converged, nf.ranges.closest_ratio = True, 5.0  # as if converged 5x apart
    assert nf.ranges.apart() and behind(nf, p.T_n_h) is not None
    _carry_design(coarse=motion, fine=motion.with_control_points(17), d=nf)
    assert not nf.ranges.closest_converged and not nf.ranges.apart()


def test_the_joint_behind_alone_moves_on_the_finer_knots(planar_design):
    p, motion, d = planar_design
    nf = _not_found(p, motion, d)
    j = behind(nf, p.T_n_h)
    starts, ratio = nf.ranges.closest_starts, nf.ranges.closest_ratio
    fine = refine_behind(p, motion, nf, fine_m=17, maxiter=200)
    assert fine is not None and fine.m == 17
    # its band is one more search of the joints together: counted, and no wider than before
    assert nf.ranges.closest_starts == starts + 1 and nf.ranges.closest_ratio <= ratio
    assert nf.joint_m == [17 if i == j else 10 for i in range(motion.n)]
    sub = JointControlPoints.of(fine, motion, [j])
    for c in nf.cases.values():  # every mode is a motion of the finer m, on the restricted curves
        assert c.x.size == fine.n * fine.n_free
        assert np.allclose(sub.project(c.x), c.x, atol=1e-9)
    sh = nf.cases["shortest"]
    route = nf.routes["shortest"][-1]
    assert "at m = 17, through the narrowest band" in route.name
    # the two-link arm reaches equal life from its closest motion; its equalize mode carried over
    assert _found(sh) and sh.verification.af == p.verify(fine, sh.x).af
    assert _found(nf.cases["equalize"])
    eq_before = d.cases["equalize"]
    assert np.allclose(fine.sample(nf.cases["equalize"].x, fine.time_grid(1e-3)).q_rad,
                       motion.sample(eq_before.x, motion.time_grid(1e-3)).q_rad, atol=1e-12)
    # its bound was searched over the same variables: no lower than the mode's own level
    assert nf.ranges.hi[j] >= sh.verification.af[j] * (1 - 1e-12)


def test_a_refined_result_is_kept_only_if_found(planar_design):
    p, motion, d = planar_design
    nf = _not_found(p, motion, d)
    before = nf.cases["shortest"]
    refine_behind(p, motion, nf, fine_m=17, maxiter=1)  # one iteration: not found
    sh = nf.cases["shortest"]
    assert not _found(sh) and sh.solve.iterations > before.solve.iterations
    assert nf.chosen.get("shortest") == d.chosen.get("shortest")


def test_the_reason_names_the_refined_joint(planar_design):
    from altplan.results import FOUND, _with_m
    from motion.control_points import Trial
    _, _, d = planar_design
    d = copy.deepcopy(d)
    d.m, d.joint_m = 17, [10, 17]
    d.m_tried = [Trial(10, {"shortest": "iteration limit reached"}, None, 1.0),
                 Trial(17, {"shortest": "found"}, 1e-6, 1.0)]
    reason, _ = _with_m("shortest", FOUND, "equal", [], d, ["shoulder", "elbow"])
    assert reason == ("equal; found at m = 17 for elbow, m = 10 for the others "
                      "(m = 10: iteration limit reached)")


def test_a_motion_met_together_is_kept_only_if_narrower_and_within_limits(planar_design):
    p, motion, d = planar_design
    r = witnessed(p, motion, [])
    eq = d.cases["equalize"]
    r.met(eq.x, eq.verification, p.T_n_h)
    assert r.closest_ratio < 1.01 and np.array_equal(r.closest_x, eq.x)
    v0 = p.verify(motion, motion.initial_x())
    r.met(motion.initial_x(), v0, p.T_n_h)  # wider apart: widens the ranges only
    assert np.array_equal(r.closest_x, eq.x)
    assert np.all(r.hi >= np.asarray(v0.af)) and np.all(r.lo <= np.asarray(v0.af))
    out = replace(v0, violations=["shoulder torque 101 % of tau_max"])
    r2 = witnessed(p, motion, [])
    r2.met(motion.initial_x(), out, p.T_n_h)
    assert r2.closest_x is None and not np.isfinite(r2.hi).any()


class _ShortestFails:
    """``p`` whose Shortest solves stop over a torque cap (as robustness seed 30 case38's did
    from its band's motion), every other solve as ``p``'s; the Equalize starts recorded."""

    def __init__(self, p):
        self.p, self.equalize_starts = p, []

    def __getattr__(self, name):
        return getattr(self.p, name)

    def optimize(self, motion, stages, **kw):
        c = self.p.optimize(motion, stages, **kw)
        name = stages[-1].name
        if name == "equalize":
            self.equalize_starts.append(np.asarray(kw["x0"], float))
        if name == "shortest":
            over = replace(c.verification, violations=["elbow torque 160 % of tau_max"])
            c = replace(stopped(c), verification=over)
        return c


def test_equalize_starts_from_the_band_when_the_band_came_closer(planar_design):
    """Shortest from the refined band failed: equalize starts from the band's motion, the
    closest found together, not from the motion the band started from (seed 30 case38 ended
    not found with an equal-life motion within every limit in hand)."""
    p, motion, d = planar_design
    nf = _not_found(p, motion, d)
    nf.cases["equalize"] = stopped(nf.cases["equalize"])
    ratio = nf.ranges.closest_ratio
    fails = _ShortestFails(p)
    fine = refine_behind(fails, motion, nf, fine_m=17, maxiter=200)
    assert fine is not None and not _found(nf.cases["shortest"])
    narrowest = nf.ranges.closest_x
    assert nf.ranges.closest_ratio < min(ratio, 1.01)  # the band came closer
    [x0] = fails.equalize_starts
    assert np.array_equal(x0, narrowest)
    assert _found(nf.cases["equalize"])
    assert nf.routes["equalize"][-1].name.startswith("the narrowest band, ")
