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
* while ``shortest`` still gains more than :data:`MIN_GAIN` in its common level, up to
  :data:`CLIMB_MAX_M`: one ``shortest`` solve from the previous optimum at the next m (its
  equalize and shortest modes carry over unchanged).

* at the last m, when not every objective was found below it, first for the joint behind
  only (:mod:`motion.subspace`): the other joints keep curves of the m before, the joint with
  the lowest level in the previous m's mode nearest to equal life gets the last m. If every
  objective is found so, the case is kept there; otherwise the full last m follows, also
  started from what that stage reached. Measured on robustness seed 5 case00 (Panda, 0.75 kg,
  t_f = 5.1 s; not found at m = 17 with joint 7 behind): with joint 7 alone at m = 31 (105
  variables instead of 189) ``equalize`` was found in 4.6 s and ``shortest`` in 38 s from the
  m = 17 modes; the full m = 31 design took 465 s and its ``shortest`` more than 1100 s.

Every m of the sequence nests the knots of the one before (m - 3 spans: 7, 14, 28), so knot
insertion carries a motion over exactly (:meth:`SplineMotion.carry`, 1e-15 rad measured): a
higher m contains every motion of a lower one, its reachable ranges contain theirs, and the
joints' ranges are computed once, at the m kept, from every motion met on the way (for a case
kept with one joint refined, in that restriction: its bound is the bound of those curves).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from .objective import Equalize, Shortest
from .problem import Problem
from .ranges import APART, PERTURBED_STARTS, closest
from .solver import MAXITER, drake_checked
from .subspace import JointControlPoints
from .testmode import (Design, Route, _found, _level, _with_totals, add_ranges, design,
                       equalize_as_shortest, improve_from, range_starts)
from .trajectory import SplineMotion

AUTO_CONTROL_POINTS = (10, 17, 31)
MIN_GAIN = 0.03  # a shortest level gaining less than 3 % at the next m ends the climb
# A found case climbs no higher than this: one shortest solve at m = 31 from a UR5's m = 17
# optimum gained nothing, and Panda cases at m = 31 (189 variables, ~2900 constraint rows)
# ran over 10 min; m = 31 is for cases not found below it.
CLIMB_MAX_M = 17
# Above it the ranges start from the start motion and the modes only (no seeded perturbations):
# a Panda case's ranges at m = 31 with them ran over 10 min.
# Below the last m a solve stops at this many iterations (500 otherwise): a stall there is
# answered by more control points. Converged solves took up to 221 iterations (shortest,
# Panda, m = 17); the UR5 + 4 kg case spent 52 s of its 88 s at m = 10 in 500-iteration stalls.
LOW_M_MAXITER = 250


@dataclass
class Trial:
    """One m tried for a case and how each objective ended there."""

    m: int
    outcome: dict  # objective -> "found" | message of the route shown
    level: float | None  # shortest common level (1 / h) if found
    wall_s: float
    refined: tuple[int, ...] = ()  # only these joints at m, the others at others_m
    others_m: int | None = None


def _trial(m: int, d: Design, wall_s: float | None = None,
           joints: JointControlPoints | None = None) -> Trial:
    outcome = {k: ("found" if _found(c) else _short(c.solve.message)) for k, c in d.cases.items()}
    sh = d.cases.get("shortest")
    level = _level(sh) if sh is not None and _found(sh) else None
    wall = sum(c.solve.wall_s for c in d.cases.values()) if wall_s is None else wall_s
    if joints is None:
        return Trial(m, outcome, level, wall)
    return Trial(m, outcome, level, wall, joints.refined, joints.coarse_m)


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


def design_auto(p: Problem, motion: SplineMotion, objectives, *, ranges: bool | None = None,
                seed: int = 0, sequence=AUTO_CONTROL_POINTS) -> tuple[Design, SplineMotion, list[Trial]]:
    """The design of one case with m chosen along ``sequence``; returns the design kept, its
    motion (its m) and every m tried. ``ranges`` as for :func:`motion.testmode.design`,
    computed once, at the m kept."""
    tried: list[Trial] = []
    best = best_motion = joints = None
    for m in sequence:
        mo = motion.with_control_points(m)
        cap = _maxiter(m, sequence)
        if best is not None and _all_found(best):
            if m > CLIMB_MAX_M:
                break
            d, wall = _climb(p, best, best_motion, mo, cap)
            if d is None:
                tried.append(Trial(m, {"shortest": "no higher common level"}, None, wall))
                break
        else:  # the quick route set: a stall is answered by more m, not more starts
            part = None
            if (best is not None and m == sequence[-1] and mo.nests(best_motion)
                    and _behind(p, best) is not None):
                sub = JointControlPoints.of(mo, best_motion, [_behind(p, best)])
                t0 = time.perf_counter()
                part = _refined(p.restricted(sub), best, best_motion, mo, cap)
                tried.append(_trial(m, part, time.perf_counter() - t0, sub))
                if _all_found(part):
                    best, best_motion, joints = part, mo, sub
                    if "shortest" in part.cases:  # then every joint free, from its optimum
                        full, wall = _climb(p, part, mo, mo, cap)
                        tried.append(Trial(m, {"shortest": "found" if full is not None else
                                               "no higher common level"},
                                           None if full is None else
                                           _level(full.cases["shortest"]), wall))
                        if full is not None:
                            best, joints = full, None
                    break
            d = design(p, mo, objectives, ranges=False, seed=seed, quick=True, maxiter=cap,
                       fallback=False)
            if best is not None:  # also from the previous m's modes: the same curves here
                starts = _carried(best, best_motion, mo) + ([] if part is None else [
                    (f"{name}, one joint at m = {m}", c.x) for name, c in part.cases.items()
                    if c.feasible])
                improve_from(p, mo, d, starts, cap)
                _equalize_from(p, mo, d, best, best_motion, cap)
        tried.append(_trial(m, d))
        gain = _gain(d, best)
        # nothing found anywhere: the highest m tried is shown (its ranges contain the lower
        # m's motions, so "impossible" speaks for every m tried)
        if best is None or _better(d, best) or _score(d) == _score(best) == (0, 0.0):
            best, best_motion = d, mo
        if _all_found(best) and ("shortest" not in best.cases
                                 or (gain is not None and gain < MIN_GAIN)):
            break
    p = p.restricted(joints)  # a case kept with one joint refined: its ranges in those curves
    if ranges or (ranges is None and "shortest" in objectives):
        # only what decides (motion.ranges.reachable, lazy): the bound, and for a case not
        # found the minima until the ranges overlap or the deciding extremes were searched
        add_ranges(p, best_motion, best, seed=seed, minima=not _all_found(best),
                   perturbed=PERTURBED_STARTS if best_motion.m <= CLIMB_MAX_M else 0,
                   maxiter=_maxiter(best_motion.m, sequence),
                   lazy=True)
        if not _all_found(best):
            _together(p, best_motion, best)
    equalize_as_shortest(best)  # after every m and route: a shortest mode is still searched
    best.m, best.m_tried = best_motion.m, tried
    best.m_joints = None if joints is None else joints.per_joint_m(motion.n)
    # "initial" is the uniform motion of the m kept, as its CSV (altplan.tasks) shows: a mode
    # carried up from a lower m still bears that m's (the UR10 + 10 kg report's re-check
    # flagged a 94 % difference in the initial AF)
    af0 = p.verify(best_motion, best_motion.initial_x()).af
    best.cases = {k: replace(c, af_initial=af0) for k, c in best.cases.items()}
    return best, best_motion, tried


def _behind(p: Problem, d: Design) -> int | None:
    """The joint with the lowest level ``a_i`` in ``d``'s mode nearest to equal life (smallest
    T_accel CV; a mode within every limit first); None if ``d`` has no mode."""
    if not d.cases:
        return None
    c = min(d.cases.values(), key=lambda c: (not c.feasible, c.t_accel_cv))
    return int(np.argmin(np.asarray(c.verification.af) / p.T_n_h))


def _refined(p: Problem, prev: Design, coarse: SplineMotion, fine: SplineMotion,
             maxiter: int) -> Design:
    """``prev`` carried to ``fine`` and searched from its modes in ``p``'s restriction
    (:mod:`motion.subspace`): ``shortest`` from each mode, then ``equalize`` from each mode
    and from the shortest mode found."""
    cases = {}
    for name, c in prev.cases.items():
        x = fine.carry(coarse, c.x)
        cases[name] = replace(c, x=x, verification=p.verify(fine, x))
    d = Design(cases, {k: list(v) for k, v in prev.routes.items()}, dict(prev.chosen))
    where = ", ".join(p.robot.joints[j].name for j in p.joints.refined)
    # every mode, within the limits or not (a case whose m = 17 modes all touch an obstacle:
    # robustness seed 5 case02)
    starts = [(f"the m = {coarse.m} {name} mode, {where} alone at m = {fine.m}", c.x)
              for name, c in d.cases.items()]
    if "shortest" in d.cases and not _found(d.cases["shortest"]):
        improve_from(p, fine, d, starts, maxiter)
    if "equalize" in d.cases and not _found(d.cases["equalize"]):
        extra = [("the shortest mode found there", d.cases["shortest"].x)] if (
            "shortest" in d.cases and _found(d.cases["shortest"])) else []
        for name, x0 in starts + extra:  # from the shortest mode last: on robustness seed 5
            # case03 (Panda) equalize ran into its 500-iteration limit from it
            if _equalize_route(p, fine, d, name, x0, maxiter):
                break
    # a mode found below and carried over unchanged needs its Drake check at this m too (seed 5
    # case16: its equalize mode, found at m = 17, showed "differ from Drake's by nan")
    d.cases = {k: drake_checked(p.robot, fine, c) if np.isnan(c.verification.drake_max_rel_diff)
               else c for k, c in d.cases.items()}
    return d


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


def _climb(p: Problem, prev: Design, coarse: SplineMotion, fine: SplineMotion,
           maxiter: int = MAXITER) -> tuple[Design | None, float]:
    """``prev`` (every objective found) carried to ``fine`` unchanged, and ``shortest`` tried
    from its optimum there (only the extra freedom can change it); None if it gained nothing;
    and the solve's wall time."""
    cases = {}
    for name, c in prev.cases.items():
        x = c.x if fine is coarse else fine.carry(coarse, c.x)
        cases[name] = replace(c, x=x, verification=p.verify(fine, x))
    routes = {k: list(v) for k, v in prev.routes.items()}
    chosen = dict(prev.chosen)
    sh = cases.get("shortest")
    if sh is None:
        return None, 0.0
    c = p.optimize(fine, [Shortest], x0=sh.x, verify_drake=False, af_initial=sh.af_initial,
                   maxiter=maxiter)
    name, at = ((f"the m = {coarse.m} shortest mode", f"at m = {fine.m}") if fine is not coarse
                else (f"the mode found with one joint alone at m = {fine.m}", "every joint free"))
    routes["shortest"].append(Route.of(f"{name}, {at}", c))
    if not _found(c) or _level(c) <= _level(sh) * (1 + 1e-6):
        return None, c.solve.wall_s
    cases["shortest"] = drake_checked(p.robot, fine, _with_totals(c, [sh, c]))
    chosen["shortest"] = f"{chosen.get('shortest', '')}; then from {name}, {at}"
    cases = {k: (v if k == "shortest" else drake_checked(p.robot, fine, v)) for k, v in
             cases.items()}
    return Design(cases, routes, chosen), c.solve.wall_s


def _equalize_from(p: Problem, mo, d: Design, prev: Design, coarse: SplineMotion,
                   maxiter: int = MAXITER) -> None:
    """``equalize`` at ``mo`` also from the previous m's modes, if it is not found yet."""
    if "equalize" not in d.cases or _found(d.cases["equalize"]):
        return
    for name, x0 in _carried(prev, coarse, mo):
        if _equalize_route(p, mo, d, name, x0, maxiter):
            return


def _equalize_route(p: Problem, mo, d: Design, name: str, x0, maxiter: int = MAXITER) -> bool:
    """``equalize`` from ``x0``, recorded as route ``name``; kept if found (returned)."""
    current = d.cases["equalize"]
    c = p.optimize(mo, [Equalize], x0=x0, verify_drake=False, af_initial=current.af_initial,
                   maxiter=maxiter)
    d.routes.setdefault("equalize", []).append(Route.of(name, c))
    if _found(c):
        d.cases["equalize"] = drake_checked(p.robot, mo, _with_totals(c, [current, c]))
        d.chosen["equalize"] = f"kept the route from {name}"
        return True
    d.cases["equalize"] = _with_totals(current, [current, c])  # the work counts either way
    return False


def _together(p: Problem, mo: SplineMotion, d: Design) -> None:
    """A case not found, after its ranges: how close the joints come to equal life together
    (:func:`motion.ranges.closest`, from the start motion, the motion that maximises the
    weakest joint and the modes shown), and, if they came within :data:`APART`, each objective
    not found tried again from the closest motion (a band within 15 % gave the UR5 + 4 kg case a found
    shortest mode at m = 17)."""
    r = d.ranges
    weak = r.level_bound(p.T_n_h)[1]
    starts, keys = [], set()
    for x in range_starts(mo, d) + [r.hi_x[weak]]:
        if x is not None and x.tobytes() not in keys:
            keys.add(x.tobytes())
            starts.append(x)
    closest(p, mo, starts, r)
    if r.closest_x is None or r.closest_ratio >= APART:  # converged or not: too far to polish
        return
    name = f"the closest motion found (levels within {r.closest_ratio:.3g}x)"
    if "shortest" in d.cases and not _found(d.cases["shortest"]):
        improve_from(p, mo, d, [(name, r.closest_x)])
    if "equalize" in d.cases and not _found(d.cases["equalize"]):
        _equalize_route(p, mo, d, name, r.closest_x)
