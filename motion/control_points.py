"""How many control points a case needs: ``motion.control_points: auto`` (issue 15).

The paper's m = 10 is too stiff for vendor arms: measured, a UR5 with 4 kg 3 cm off the flange
axis at t_f = 2 s was `not found` with both objectives at m = 10 (the equalize route stalled at
T_accel CV 0.055 % with the payload through the floor) and `found` at m = 17 (common AF 0.0297,
77 % of its bound). So each case starts at the smallest m of :data:`AUTO_CONTROL_POINTS` and
goes up

* while an objective is not found: the next m's design, also started from the previous m's
  motions (the same curves: see below), so raising m never loses what was found. Every m uses
  the quick route set of :func:`motion.testmode.design` (one least-squares route, from the
  start motion): the seeded least-squares starts of the full set cost minutes per route at
  m = 31 (Panda, 189 variables);
* while ``shortest`` still gains more than :data:`motion.climb.MIN_GAIN` in its common level,
  up to :data:`CLIMB_MAX_M`: one ``shortest`` solve from the previous optimum at the next m (its
  equalize and shortest modes carry over unchanged, :func:`motion.climb.climb`); a case that
  stopped there because of the cap climbs once more after its ranges
  (:func:`motion.climb.climb_past_cap`).

Every m of the sequence nests the knots of the one before (m - 3 spans: 7, 14, 28), so knot
insertion carries a motion over exactly (:meth:`SplineMotion.carry`, 1e-15 rad measured): a
higher m contains every motion of a lower one, its reachable ranges contain theirs, and the
joints' ranges are computed at the m kept, from every motion met on the way; a case not found
below the last m has them searched at the m below first and carried up (:mod:`motion.verdict`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

from . import climb as climbing
from .payload_lever import follow as follow_lever
from .problem import Problem
from .ranges import APART, PERTURBED_STARTS, ceiling, closest
from .refine import REFINED_M, refine_behind
from .solver import MAXITER
from .modes import Design, _found, _level, stand_ins
from .testmode import add_ranges, design, equalize_route, finish, improve_from, range_starts
from .trajectory import SplineMotion
from .verdict import ceiling_starts, decided_below, impossible_at, together_starts

AUTO_CONTROL_POINTS = (10, 17, 31)
# A found case is designed (its ranges and their routes) at no higher m than this: Panda
# cases' ranges at m = 31 (189 variables, ~2900 constraint rows) ran over 10 min; a UR5 case
# (robustness seed 24 case01) designed at m = 31 took 865 s against 40 s at m = 17. Above it
# such a case only climbs, after its ranges (motion.climb.climb_past_cap); m = 31's design is
# for cases not found below it.
CLIMB_MAX_M = 17
# Above it the ranges start from the start motion and the modes only (no seeded perturbations):
# a Panda case's ranges at m = 31 with them ran over 10 min.
# Below the last m a solve stops at this many iterations (500 otherwise): a stall there is
# answered by more control points. Converged solves took up to 221 iterations (shortest,
# Panda, m = 17); the UR5 + 4 kg case spent 52 s of its 88 s at m = 10 in 500-iteration stalls.
LOW_M_MAXITER = 250
# An auto-m case's Shortest solves stop once their level moved less than 0.1 % in this many
# iterations, within every constraint (motion.slsqp.solve's ``settle``; a study that fixes m
# runs them to SLSQP's own test). Levels climb in steps as the active set changes: the paper
# robot at 5 s from the uniform motion was flat within 0.1 % over iterations 165-210 and then
# rose 2.6 % by iteration 300; 30 stopped it on that step, 60 at iteration 350 of 393 with the
# level 0.013 % lower. On another machine (AMD EPYC, 2026-12-24: the last bits of BLAS and SIMD
# differ) the same solve ran 343 iterations to SLSQP's test, and 60 stopped it at iteration 245,
# 2.6 % lower, on a longer plateau; 80 ran it to the end. Measured with 80 there on 8 found cases
# of robustness seed 29 (m = 31, both objectives found either way): shortest test hours -17 % to
# +22 % (median 1.00x), walls +22 % in all (364 -> 445 s): not adopted.
SETTLE_ITERATIONS = 60
# An auto-m case's solves (every objective) stop once their iterates stopped moving over this
# many iterations (motion.slsqp.solve's ``stall``). Measured with 30 (robustness seed 17, four
# cases): see motion.slsqp.STALL_STEP.
STALL_ITERATIONS = 30
# An auto-m case's equal-life solves stop once their joints came no closer over this many
# iterations (motion.slsqp.solve's ``progress``; measured: motion.slsqp.PROGRESS_SHRINK).
# Plateaus of 25-50 iterations before a drop were common in the recorded solves (seed 22 case01,
# UR10: the route that found it sat at its start's spread for 25-50 iterations); replayed on the
# records of seven seed-22 cases, 40 would have cut 0-47 % of the five found cases' equal-life
# iterations, 60 0-29 % (docs/benchmarks.md).
PROGRESS_ITERATIONS = 60
# An auto-m case's max-min relaxations (motion.testmode._maxmin_routes: a start and a rank for
# Shortest's routes from the ranges' maximisers, not a bound) stop at this many iterations, not
# their own test. Robustness seed 21's 7 cases found at m = 17 (the design alone, both budgets at
# once): they had run 13-200 iterations each, 212 s of the designs' 1220 s; at 80, 141 s of
# 1157 s (-5 %), and the shortest levels the same in 4 cases, +1.2 %, +0.8 % and -0.6 % in the
# others (the same 3 starts kept in 6 cases, ranked otherwise in 4 of them). At 40 case03's level
# came out 4.8 % lower.
RELAXATION_ITERATIONS = 80
# From the last m on, every solve takes its AFs on this grid from the solve grid's dynamics
# (motion.quadrature). There the 10 ms grid's AFs are 1-2 % off the 1 ms check, more than the
# correction rounds fold in: robustness seed 19 case00 (UR10, 9.41 kg, 1.7 s) at m = 31, the
# uniform-start equalize solve converged on the grid at a 1 ms CV of 0.96 % and its second round
# stopped at 0.40 %, unconverged; both Shortest routes broke down in their second round. With
# the AFs at 1 ms: CV 6e-5 after the first round, and the equalize route and the Shortest routes
# from the uniform motion and from the equalize mode found (2.58e-7 and 2.38e-7 1 / h). Below the
# last m the grid's error is 0.1-0.5 % and the rounds fold it in; there the finer AFs cost
# 1.5x per iteration for 7 % fewer iterations (eight routes at m = 17, seed 19: 54 s against
# 39 s), and are not used.
FINE_AF_DT_S = 1e-3


@dataclass
class Trial:
    """One m tried for a case and how each objective ended there."""

    m: int
    outcome: dict  # objective -> "found" | message of the route shown
    level: float | None  # shortest common level (1 / h) if found
    # wall clock of everything tried at this m: every route with its 1 ms verification and
    # checks (the summed solver walls of its modes left those out)
    wall_s: float
    # only the climb of a found mode after the ranges of the m below, no design of this m's
    # own (motion.climb.climb_past_cap)
    climb_only: bool = False


def _trial(m: int, d: Design, wall_s: float) -> Trial:
    outcome = {k: ("found" if _found(c) else _short(c.solve.message)) for k, c in d.cases.items()}
    sh = d.cases.get("shortest")
    level = _level(sh) if sh is not None and _found(sh) else None
    return Trial(m, outcome, level, wall_s)


def _short(message: str) -> str:
    return message.split(";")[0].strip().rstrip(".").lower()


def _carried(d: Design, coarse: SplineMotion, fine: SplineMotion) -> list:
    """The test modes of ``d`` as motions of ``fine`` (named for the route table)."""
    out = []
    for name, c in d.cases.items():
        if c.feasible:
            out.append((f"the m = {coarse.m} {name} mode", fine.carry(coarse, c.x)))
    return out


def _all_found(d: Design) -> bool:
    return all(_found(c) for c in d.cases.values())


def _settled(d: Design) -> bool:
    """Every objective found, and ``shortest`` not only by finishing a stopped route
    (:func:`motion.testmode.finish_shortest`): such a design does not end the ladder, the next
    m's full design still runs. Measured (robustness seed 5 case09, Panda 3.0 s): the finished
    m = 10 mode ended the ladder after one climbing solve at 0.17x the level that the m = 17
    design had found without it."""
    return _all_found(d) and not d.finished_only


def design_auto(p: Problem, motion: SplineMotion, objectives, *, ranges: bool | None = None,
                seed: int = 0, sequence=AUTO_CONTROL_POINTS) -> tuple[Design, SplineMotion, list[Trial]]:
    """The design of one case with m chosen along ``sequence``; returns the design kept, its
    motion (its m) and every m tried. ``ranges`` as for :func:`motion.testmode.design`,
    computed at the m designed last, and for a case not found below the last m first there
    (:mod:`motion.verdict`: if they do not overlap at the last m either, it has no design); a
    found case that climbs past :data:`CLIMB_MAX_M` after them carries them up
    (:func:`motion.climb.climb_past_cap`)."""
    tried: list[Trial] = []
    best = best_motion = None
    settled = False  # some m's design found every objective by its own routes
    want = bool(ranges or (ranges is None and "shortest" in objectives))
    below = None  # m -> the ranges of the m below the last, there and carried up (motion.verdict)
    capped = None  # the m a found case did not go on to because of CLIMB_MAX_M
    for m in sequence:
        mo = ladder_motion(p, motion, m)
        cap = _maxiter(m, sequence)
        if want and m == sequence[-1] and best is not None and not _all_found(best):
            t0 = time.perf_counter()
            r, up, why = decided_below(p, best_motion, mo, range_starts(best_motion, best),
                                       seed=seed, perturbed=_perturbed(best_motion))
            below = {best_motion.m: r, m: up}
            if why is not None:  # impossible at the last m without its design
                best, best_motion = impossible_at(p, best, best_motion, mo, up), mo
                # its wall: what is not its ranges' (carrying, verifying): their searches, here
                # and at the m below, are the ranges' wall (``up`` counts both), as for any m
                # (seed 17 case06: 264 s counted twice had made the time shares add up to 113 %)
                tried.append(Trial(m, {k: why for k in best.cases}, None,
                                   time.perf_counter() - t0 - up.wall_s))
                break
        t_stage = time.perf_counter()  # the m's own work: every route tried there
        pm = _problem_at(p, m, sequence)
        if settled and _all_found(best):
            if m > CLIMB_MAX_M:
                capped = m  # climbed once more after the ranges (motion.climb.climb_past_cap)
                break
            d, why = climbing.climb(pm, best, best_motion, mo, cap)
            if d is None:
                tried.append(Trial(m, {"shortest": why}, None, time.perf_counter() - t_stage))
                break
        else:  # the quick route set: a stall is answered by more m, not more starts
            # A found shortest route from the equalize optimum is enough here when the ranges
            # are searched: the routes from their maximisers at the m kept decide the level.
            # Robustness seed 20, 9 found shortest cases: those routes won in 7; the max-min
            # route from the uniform motion won at m = 10 in 3 and in the end in none (seed 20
            # case01, UR5: it was 13 s of the case's 73 s, and broke down). Without it when the
            # equalize optimum's route is found, seed 21's 7 cases found (paired, one core
            # each): the same shortest levels in all 7, walls 631 s against 706 s (-11 %).
            d = design(pm, mo, objectives, ranges=False, seed=seed, quick=True, maxiter=cap,
                       fallback=False, uniform_maxmin=not want)
            if best is not None:  # also from the previous m's modes: the same curves here
                improve_from(pm, mo, d, _carried(best, best_motion, mo), cap)
                _equalize_from(pm, mo, d, best, best_motion, cap)
            finish(pm, mo, d, cap)
        tried.append(_trial(m, d, time.perf_counter() - t_stage))
        settled |= _settled(d)
        gain = _gain(d, best)
        # nothing found anywhere: the highest m tried is shown (its ranges contain the lower
        # m's motions, so "impossible" speaks for every m tried)
        if best is None or _better(d, best) or _score(d) == _score(best) == (0, 0.0):
            best, best_motion = d, mo
        if settled and _all_found(best) and ("shortest" not in best.cases
                                             or (gain is not None and gain < climbing.MIN_GAIN)):
            break
    if want and best.ranges is None:
        # only what decides (motion.ranges.reachable, lazy): the bound, and for a case not
        # found the minima until the ranges overlap or the deciding extremes were searched;
        # the m below's, searched before the last m (motion.verdict), are kept at that m and
        # widen the last m's, carried up
        kw = dict(seed=seed, minima=not _all_found(best), perturbed=_perturbed(best_motion),
                  maxiter=_maxiter(best_motion.m, sequence), lazy=True)
        pm = _problem_at(p, best_motion.m, sequence)
        _final_ranges(pm, best_motion, best, below, kw)
        if not _all_found(best):
            _together(pm, best_motion, best)
        finish(pm, best_motion, best, _maxiter(best_motion.m, sequence))  # the ranges' routes
        if not any(map(_found, best.cases.values())):
            _lever(pm, best_motion, best)
        _ended_after_ranges(best, best_motion, tried)
        if not _all_found(best) and best_motion.m == sequence[-1]:
            t0, ranges_s = time.perf_counter(), best.ranges.wall_s
            fine = refine_behind(pm, best_motion, best,
                                 fine=ladder_motion(p, motion, REFINED_M))
            if fine is not None:
                best_motion = fine
                # its wall: what is not its ranges' (the bound searched again at the finer m
                # counts there, as for any m; seed 21 case00's parts summed to 160 s over its wall)
                tried.append(_trial(fine.m, best, time.perf_counter() - t0
                                    - (best.ranges.wall_s - ranges_s)))
    if capped is not None and want and best.ranges is not None and _all_found(best) \
            and "shortest" in best.cases:
        best, best_motion = _past_cap(p, motion, best, best_motion, capped, sequence, tried)
    stand_ins(best)  # after every m and route: each objective not found takes the other's mode
    best.m, best.m_tried = best_motion.m, tried
    # "initial" is the uniform motion of the m kept, as its CSV (altplan.tasks) shows: a mode
    # carried up from a lower m still bears that m's (the UR10 + 10 kg report's re-check
    # flagged a 94 % difference in the initial AF)
    af0 = p.verify(best_motion, best_motion.initial_x()).af
    best.cases = {k: replace(c, af_initial=af0) for k, c in best.cases.items()}
    return best, best_motion, tried


def _ended_after_ranges(d: Design, mo: SplineMotion, tried: list) -> None:
    """The trial of the m kept says how its objectives ended there in the end: the routes from
    the ranges' maximisers (and finishing), after the trial was recorded, may have raised the
    shortest level or found an objective."""
    at = [i for i, t in enumerate(tried) if t.m == mo.m]
    if at:
        t = tried[at[-1]]
        tried[at[-1]] = replace(_trial(mo.m, d, t.wall_s), climb_only=t.climb_only)


def _past_cap(p: Problem, motion: SplineMotion, best: Design, coarse: SplineMotion, m: int,
              sequence, tried: list) -> tuple[Design, SplineMotion]:
    """:func:`motion.climb.climb_past_cap` to ``m``, recorded in ``tried``; the design and
    motion kept."""
    fine = ladder_motion(p, motion, m)
    t0, ranges_s = time.perf_counter(), best.ranges.wall_s
    up, level, why = climbing.climb_past_cap(_problem_at(p, m, sequence), best, coarse, fine,
                                             _maxiter(m, sequence))
    wall = time.perf_counter() - t0
    if up is None:  # a level is one the climb found above the mode's (motion.climb.climb)
        why = (why if level is None else
               f"{100 * (level / _level(best.cases['shortest']) - 1):.1f} % higher, under the "
               f"{100 * climbing.MIN_GAIN:g} % a climb must gain")
        tried.append(Trial(m, {"shortest": why}, level, wall, climb_only=True))
        return best, coarse
    # its wall: what is not its ranges' (the bound searched again counts there)
    t = _trial(m, up, wall - (up.ranges.wall_s - ranges_s))
    tried.append(replace(t, climb_only=True))
    return up, fine


def _problem_at(p: Problem, m: int, sequence) -> Problem:
    """``p`` for the solves at ``m``: from the last m of ``sequence`` on, with their AFs at
    :data:`FINE_AF_DT_S` (unless ``p`` already has a finer grid of its own)."""
    return replace(p, af_dt_s=FINE_AF_DT_S) if m >= sequence[-1] and p.af_dt_s is None else p


def _perturbed(mo: SplineMotion) -> int:
    """Seeded perturbed starts of the ranges at ``mo``'s m (none above CLIMB_MAX_M)."""
    return PERTURBED_STARTS if mo.m <= CLIMB_MAX_M else 0


def _final_ranges(p: Problem, mo: SplineMotion, d: Design, below, kw: dict) -> None:
    """The ranges of the design kept (:func:`motion.testmode.add_ranges`); ``below`` (m ->
    ranges, or None) holds what :func:`motion.verdict.decided_below` searched before the last m:
    at the m below, if that m is kept, they are its ranges (unless only the last m's searches
    made them overlap: then searched afresh); at the last m, their motions widen its ranges and
    their searches count as its work."""
    if below is None:
        add_ranges(p, mo, d, **kw)
        return
    top = below[max(below)]
    if mo.m != max(below):
        r = below[mo.m]
        own = r if r.overlap(p.T_n_h)[0] or not top.overlap(p.T_n_h)[0] else None
        add_ranges(p, mo, d, ranges=own, **kw)
        return
    add_ranges(p, mo, d, witnesses=_motions(top), **kw)
    for k in ("solves", "iterations", "wall_s"):
        setattr(d.ranges, k, getattr(d.ranges, k) + getattr(top, k))


def _motions(r) -> list:
    """The motions of ranges ``r``: each joint's extremes, the closest motion together and the
    ceiling's."""
    return [x for x in r.lo_x + r.hi_x + [r.closest_x, r.ceiling_x] if x is not None]


def ladder_motion(p: Problem, motion: SplineMotion, m: int) -> SplineMotion:
    """``motion`` (the ladder's first m) at ``m``. Its start there is the uniform motion of
    ``m``, unless that is outside a limit and ``motion``'s own start is within every one: then
    ``motion``'s start carried over (the same curve, :meth:`SplineMotion.carry`).

    Why: the uniform start speeds up over its first and last spans, t_f / (m - 3), so its end
    accelerations grow with m (UR5 at 1.9 s, shoulder_pan's peak torque 23 %, 46 %, 92 % of its
    cap at m = 10, 17, 31). In robustness seeds 10 and 12, 4 of the 13 cases that went to
    m = 31 had that start outside a torque limit while m = 10's was within every limit; every
    route and range search of such a case then began outside the limits, and one (seed 12
    case03, Panda) ended "no motion within every limit" after 58 min at m = 31, although the
    m = 10 uniform motion is one. The ranges still search from m's uniform motion too
    (:func:`motion.testmode.range_starts`): from it seed 12 case09's wrist_3 reached AF 0.042,
    from the carried start 0.0078."""
    mo = motion.with_control_points(m)
    if mo is motion or motion.x_start is not None or p.verify(mo, mo.initial_x()).feasible:
        return mo
    if not p.verify(motion, motion.initial_x()).feasible:
        return mo
    out = SplineMotion(mo.q0, mo.qf, mo.t_f_s, mo.m, mo.k,
                       x_start=mo.carry(motion, motion.initial_x()))
    out.start_carried_from_m = motion.m
    return out


def _maxiter(m: int, sequence) -> int:
    """A solve's iteration limit at ``m``: :data:`LOW_M_MAXITER` below the last m."""
    return LOW_M_MAXITER if m < sequence[-1] else MAXITER


def _gain(d: Design, prev: Design | None) -> float | None:
    """Relative gain of the shortest level over ``prev`` (None: nothing to compare)."""
    a, b = d.cases.get("shortest"), None if prev is None else prev.cases.get("shortest")
    if a is None or b is None or not (_found(a) and _found(b)):
        return None
    return _level(a) / _level(b) - 1.0


def _score(d: Design) -> tuple:
    found = sum(_found(c) for c in d.cases.values())
    sh = d.cases.get("shortest")
    return found, (_level(sh) if sh is not None and _found(sh) else 0.0)


def _better(d: Design, prev: Design) -> bool:
    a, b = _score(d), _score(prev)
    return a[0] > b[0] or (a[0] == b[0] and a[1] > b[1] * (1 + 1e-6))


def _equalize_from(p: Problem, mo, d: Design, prev: Design, coarse: SplineMotion,
                   maxiter: int = MAXITER) -> None:
    """``equalize`` at ``mo`` also from the previous m's modes, if it is not found yet."""
    if "equalize" not in d.cases or _found(d.cases["equalize"]):
        return
    for name, x0 in _carried(prev, coarse, mo):
        if equalize_route(p, mo, d, name, x0, maxiter):
            return


def _together(p: Problem, mo: SplineMotion, d: Design) -> None:
    """A case not found, after its ranges: if they overlap, how low every joint can be held at
    once (:func:`motion.ranges.ceiling`; held apart, the case is decided and nothing more is
    searched); how close the joints come to equal life together (:func:`motion.ranges.closest`,
    from the start motion, the motion that maximises the weakest joint and the modes shown),
    then the ceiling if the motions met there made the ranges overlap only now, and, if the
    joints came within :data:`APART`, each objective not found tried again from the closest
    motion (a band within 15 % gave the UR5 + 4 kg case a found shortest mode at m = 17)."""
    r, starts = d.ranges, range_starts(mo, d)
    overlapped = r.overlap(p.T_n_h)[0]
    if _held(p, mo, starts, r):  # decided: no motion found holds every joint that low
        return
    closest(p, mo, together_starts(p, starts, r), r)
    if not overlapped and _held(p, mo, starts, r):
        # ranges that overlap only with the band's motions (they widen every joint's) had no
        # ceiling searched, and such a case could end not found without it
        return
    if r.closest_x is not None and r.closest_ratio < APART:  # near enough to polish
        name = f"the closest motion found (levels within {r.closest_ratio:.3g}x)"
        if "shortest" in d.cases and not _found(d.cases["shortest"]):
            improve_from(p, mo, d, [(name, r.closest_x)])
        if "equalize" in d.cases and not _found(d.cases["equalize"]):
            equalize_route(p, mo, d, name, r.closest_x)


def _held(p: Problem, mo: SplineMotion, starts: list, r) -> bool:
    """If the ranges overlap, the ceiling searched (:func:`motion.ranges.ceiling`); whether
    it holds the joints apart."""
    if not r.overlap(p.T_n_h)[0]:
        return False
    ceiling(p, mo, ceiling_starts(p, starts, r), r)
    return r.held_apart(p.T_n_h)


def _lever(p: Problem, mo: SplineMotion, d: Design) -> None:
    """A case still not found after its ranges and their routes, whose ranges overlap and are
    not held apart: equal life with the payload's CoM further off the flange axis, followed
    back towards the block's own (:func:`motion.payload_lever.follow`, from the closest motion
    together and the start motion); kept in ``d.payload_lever`` for the advice. A path that
    reaches the block's own offset is a route of the case.

    A band converged :data:`APART` or more apart does not stop it, as it does not stop
    :func:`motion.refine.refine_behind`, which runs after it at the last m: such a case may end
    not found. (Robustness seed 37 case04, UR10 9.79 kg 2.1 cm: its band converged 28.7x apart
    at m = 31, the refined band did not converge, and it ended not found with no lever.)"""
    r = d.ranges
    if not r.undecided(p.T_n_h):
        return
    starts = [x for x in (r.closest_x, mo.initial_x()) if x is not None]
    d.payload_lever = lever = follow_lever(p, mo, starts)
    if lever is None or lever.factor != 1.0:
        return
    name = "the payload's path (equal life followed from the CoM further off the flange axis)"
    if "equalize" in d.cases:
        equalize_route(p, mo, d, name, lever.x)
    improve_from(p, mo, d, [(name, lever.x)])
