"""The joint behind at a finer m: the last step of the auto-m ladder for a case not found.

A case whose joints' ranges overlap but that no route brought to equal life at the ladder's
last m (31) is most often held back by one joint: the closest motion found together has every
joint at one level but that one below it (the wrist about the flange axis, loaded only by its
block's inertia and CoM offset). Its AF grows with how often it can reverse within t_f, which
its control points set, while the others' torques do not need finer curves. So that joint alone
gets the finer m (59: 56 spans, nesting 28, so its m = 31 curve is an exact m = 59 one) and the
others keep their m = 31 curves (:mod:`motion.subspace`: 190 variables on a UR, where every
joint at m = 59 would be 330). From the closest motion found, :class:`Band` and then
``Shortest`` over those variables, and ``Equalize`` from a shortest mode found, else from the
band's motion if the band came closer than its start.

Measured (robustness seed 10 case11: UR5, 2.94 kg 0.8 cm off the flange axis, t_f = 1.9 s; not
found at m = 10, 17, 31, the closest motion with wrist_3 1.42x below the others): the band
with wrist_3 at m = 59 narrowed to 1.26x in 500 iterations, and ``Shortest`` from there reached
equal life within every limit at 1 ms; end to end both objectives were found, 969 636 h, at 35 %
of the bound searched over the refined variables (82 % of the m = 31 one), the step 391 s of the
run's 1246 s. A UR10 case (seed 12 case00): the band narrowed from 3.14x to 2.27x, not found.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .modes import FINISH_CV, Design, Route, _found, _with_totals
from .objective import Equalize, Shortest
from .problem import Problem
from .relaxations import Band, Reach
from .solver import MAXITER, drake_checked
from .subspace import JointControlPoints
from .trajectory import SplineMotion

REFINED_M = 59  # 56 spans: twice the 28 of m = 31, so m = 31 curves carry over exactly
# The 1 ms torque correction of motion.solver.optimize settles in more rounds over restricted
# curves (two-link arm, the shoulder refined from m = 10 to 17: 4 rounds left the elbow on its
# coarse curve 0.35 % over its torque cap, 6 settled it; every joint at m = 17 took 2)
ROUNDS = 6


def behind(d: Design, T_n_h) -> int | None:
    """The joint lowest in the closest motion found together, if the design is one to refine:
    some objective not found, the ranges overlapping, a closest motion.

    A band converged :data:`motion.ranges.APART` or more apart at the coarse m does not stop
    it: that is a local optimum over the coarse curves, not a proof. Robustness seed 29 case03
    (UR10, 3.19 kg 5.0 cm off the flange axis, 5.2 s) came out impossible on this machine
    (AMD EPYC), its band from 2 starts converged 3.48x apart at m = 31 with wrist_3 behind, and
    found with both objectives by the same code (10c52f6) on the machine of the session before.
    Refined, its band narrowed to 2.14x (unconverged), as seed 29 case11's from 5.19x to 3.49x:
    the case is decided apart only by a band converged so with the finer joint
    (:func:`_carry_design`)."""
    r = d.ranges
    if (r is None or r.closest_x is None or all(_found(c) for c in d.cases.values())
            or not r.undecided(T_n_h)):
        return None
    return int(np.argmin(np.asarray(r.closest_af) / np.asarray(T_n_h, float)))


def refine_behind(p: Problem, mo: SplineMotion, d: Design, fine_m: int = REFINED_M,
                  maxiter: int = MAXITER, fine: SplineMotion | None = None) -> SplineMotion | None:
    """Try the objectives ``d`` has not found with the joint behind (:func:`behind`) at
    ``fine_m`` and the others on their curves of ``mo``. Every mode of ``d`` and its ranges'
    motions are carried to the finer motion, which is returned (None: nothing to refine, or
    ``fine_m`` does not nest ``mo``'s knots); ``d.joint_m`` then says each joint's m. A
    shortest mode found so has that joint's maximum searched again over the same variables, so
    its bound is the finer parametrisation's. ``fine``: the finer motion (its start motion
    chosen by the caller, motion.control_points.ladder_motion); by default ``mo``'s at
    ``fine_m``."""
    j = behind(d, p.T_n_h)
    fine = mo.with_control_points(fine_m) if fine is None else fine
    fine_m = fine.m
    if j is None or fine_m <= mo.m or not fine.nests(mo):
        return None
    sub = JointControlPoints.of(fine, mo, [j])
    _carry_design(coarse=mo, fine=fine, d=d)
    kw = dict(verify_drake=False, maxiter=maxiter, max_rounds=ROUNDS)
    name = f"the closest motion, {p.robot.joints[j].name} at m = {fine_m}"
    x0 = d.ranges.closest_x
    sh = d.cases.get("shortest")
    if sh is not None and not _found(sh):
        # the band with its own full budget (a stage before Shortest gets 200 iterations: seed
        # 10 case11 then stopped at CV 0.2 %, where 500 narrowed it from 1.42x to 1.26x)
        band = p.optimize(fine, [sub.stage(Band)], x0=x0, af_initial=sh.af_initial, **kw)
        # one more search of the joints together: a band converged 2x or more apart with the
        # finer joint shows the case apart at that m as well (motion.ranges.APART); its work
        # goes to the shortest route's totals below, not to the ranges' counters too
        d.ranges.searched_together(band, p.T_n_h)
        c = p.optimize(fine, [sub.stage(Shortest)], x0=band.x if band.feasible else x0,
                       af_initial=sh.af_initial, **kw)
        c = _with_totals(c, [band, c])
        if not _found(c) and c.feasible and c.t_accel_cv <= FINISH_CV:  # as finish_shortest
            done = p.optimize(fine, [sub.stage(Equalize)], x0=c.x, af_initial=sh.af_initial,
                              **kw)
            c = _with_totals(done, [c, done])
        if _keep(p, fine, d, "shortest", f"{name}, through the narrowest band", c):
            x0, name = c.x, f"the shortest mode with {p.robot.joints[j].name} at m = {fine_m}"
            for start in (d.ranges.hi_x[j], c.x):  # its bound over the same variables
                r = p.optimize(fine, [sub.stage(Reach.of(j, 1.0))], x0=start,
                               af_initial=sh.af_initial, **kw)
                d.ranges.count(r)
                if r.feasible:
                    d.ranges.add(r.x, r.verification.af)
        elif d.ranges.closest_x is not x0:
            # the band came closer than where it started: equalize starts there. Robustness
            # seed 30 case38 (UR10, 6.33 kg 7.1 cm off the flange axis, 5.5 s): the band
            # converged to equal life within every limit at 1 ms (levels within 1e-8), Shortest
            # from it stopped over two torque caps, and equalize, started from the motion the
            # band had started from (1.16x apart), came no closer than that (T_accel CV 14 %):
            # not found, with an equal-life motion in hand
            x0 = d.ranges.closest_x
            name = f"the narrowest band, {p.robot.joints[j].name} at m = {fine_m}"
    eq = d.cases.get("equalize")
    if eq is not None and not _found(eq):
        c = p.optimize(fine, [sub.stage(Equalize)], x0=x0, af_initial=eq.af_initial, **kw)
        _keep(p, fine, d, "equalize", name, c)
    d.joint_m = sub.per_joint_m(mo.n)
    return fine


def _keep(p: Problem, fine: SplineMotion, d: Design, objective: str, name: str, c) -> bool:
    """Record route ``c``; keep it as the mode of ``objective`` if it reached equal life."""
    c = replace(c, objective=objective)
    current = d.cases[objective]
    d.routes.setdefault(objective, []).append(Route.of(name, c))
    if c.feasible and d.ranges is not None:
        d.ranges.add(c.x, c.verification.af)
    if not _found(c):
        d.cases[objective] = _with_totals(current, [current, c])  # the work counts either way
        return False
    d.cases[objective] = drake_checked(p.robot, fine, _with_totals(c, [current, c]))
    d.chosen[objective] = f"kept the route from {name}"
    d.finished_only = False
    return True


def _carry_design(*, coarse: SplineMotion, fine: SplineMotion, d: Design) -> None:
    """``d``'s modes and its ranges' motions as motions of ``fine`` (the same curves)."""
    d.cases = {k: replace(c, x=fine.carry(coarse, c.x)) for k, c in d.cases.items()}
    r = d.ranges
    r.lo_x = [None if x is None else fine.carry(coarse, x) for x in r.lo_x]
    r.hi_x = [None if x is None else fine.carry(coarse, x) for x in r.hi_x]
    r.closest_x = None if r.closest_x is None else fine.carry(coarse, r.closest_x)
    # a band converged at the coarse m shows nothing about the finer curves (as
    # motion.verdict.carried): only the band searched here can show the joints apart
    r.closest_converged = False
    d.unfinished = None  # a coarse route's motion: finish_shortest ran at the coarse m
