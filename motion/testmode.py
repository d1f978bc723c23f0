"""Designing the test modes of one cycle time: starts, routes, and why a result was kept.

Both objectives have many local optima (the equal-life set is a manifold, Section 4), so where a
solve starts decides where it ends. Every route below is deterministic (seeded starts).

* ``equalize`` starts from the paper's uniform motion. If that stalls: the uniform-start
  solution of a shorter cycle time (0.8 t_f, then 0.6 t_f; measured on the paper robot, t_f = 9
  and 10 s converged from there in 4-6 iterations), then the least-squares :class:`Spread`
  motion from the uniform and seeded starts, and last the ``shortest`` result of the same cycle
  time (an equal-life motion is a minimum of Eq. 16).
* ``shortest`` keeps the largest common level among the routes that reach equal life: from the
  ``equalize`` optimum, the max-min relaxation from the uniform motion and from the motion that
  maximises the weakest joint (:mod:`motion.ranges`; a max-min route that broke down far from
  equal life again through :class:`Band`), and :class:`Spread` starts. On the paper
  robot no single route wins everywhere (t_f = 2 s: 0.235 from equalize, 0.213 via max-min; at
  5 s 0.018 and 0.139).
* The per-joint ranges (:func:`motion.ranges.reachable`) are computed whenever ``shortest`` is
  asked for (or on request); every feasible motion the design meets widens them.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from .objective import Equalize, Shortest
from .problem import Problem
from .relaxations import Band, MaxMin, Spread
from .ranges import PERTURBED_STARTS, JointRanges, perturbed_starts, reachable
from .robot import Robot
from .load import LoadModel
# Design and Route live in motion.modes; importing them here also keeps the partial results of
# earlier runs (pickled as motion.testmode.Design) loadable by --resume
from .modes import FINISH_CV, Design, Route, _found, _level, _with_totals, distinct, stand_ins
from .slsqp import UNFINISHED, solve
from .solver import MAXITER, CaseResult, drake_checked
from .trajectory import SplineMotion

FALLBACK_FRACTIONS = (0.8, 0.6)
# Converged uniform starts took 9-63 iterations in every run measured; a stalling one is cut off
# here and handed to the fallbacks, and only if those fail too is it resumed to the full limit.
FIRST_TRY_MAXITER = 70
SPREAD_STARTS = 2  # seeded starts of the least-squares route, besides the uniform motion
MAXMIN_KEPT = 3  # max-min results (best first) that go on to the equal-life solve


def _the(route: str) -> str:
    """A route's name as the object of "from" (route names may start with "the")."""
    return route if route.startswith("the ") else f"the {route}"


def _motion(like: SplineMotion, t_f_s: float) -> SplineMotion:
    return SplineMotion(like.q0, like.qf, t_f_s, like.m, like.k)


def _spread_routes(p: Problem, motion, polish, seed, kw, seeded=True):
    """Least-squares equal-life starts, each polished by ``polish`` (Equalize or Shortest);
    ``seeded=False``: from the start motion only."""
    starts = [("uniform", motion.initial_x())]
    starts += [(f"seed {k}", x) for k, x in
               enumerate(perturbed_starts(p.robot, motion, SPREAD_STARTS if seeded else 0,
                                          (seed, 7)))]
    for name, x0 in starts:
        yield f"least squares from the {name} motion", p.optimize(
            motion, [Spread, polish], x0=x0, **kw)


def design_equalize(p: Problem, motion: SplineMotion, af_initial=None, seed: int = 0,
                    quick: bool = False,
                    maxiter: int = MAXITER) -> tuple[CaseResult, list[Route]]:
    """Drake's check is left to :func:`design`, which runs it on the results it returns.
    ``quick``: the least-squares route from the start motion only, no auxiliary cycle times
    and no resumed solve (a lower m of an auto-m case, where a stall is answered by more
    control points instead)."""
    kw = dict(verify_drake=False, af_initial=af_initial, maxiter=maxiter)
    first = p.optimize(motion, [Equalize], **dict(kw, maxiter=min(maxiter, FIRST_TRY_MAXITER)))
    attempts, routes = [first], [Route.of("uniform motion (the paper's start)", first)]
    if _found(first):
        return first, routes
    for frac in () if quick else FALLBACK_FRACTIONS:
        t_short = round(frac * motion.t_f_s / p.dt_s) * p.dt_s
        if t_short < 20 * p.dt_s:
            break
        short = p.optimize(_motion(motion, t_short), [Equalize], maxiter=FIRST_TRY_MAXITER,
                           verify_drake=False)
        attempts.append(short)
        if not short.converged_equal:
            continue
        cont = p.optimize(motion, [Equalize], x0=short.x, **kw)
        attempts.append(cont)
        name = f"equalized motion of the internal auxiliary cycle time {t_short:g} s"
        routes.append(Route.of(name, cont))
        if _found(cont):
            return _with_totals(cont, attempts, f"; the uniform start stalled "
                                f"({first.solve.message}), continued from the {name}"), routes
    for name, c in _spread_routes(p, motion, Equalize, seed, kw, seeded=not quick):
        attempts.append(c)
        routes.append(Route.of(name, c))
        if _found(c):
            return _with_totals(c, attempts, f"; the uniform start stalled, found via the {name}"), \
                routes
    if quick:
        return _with_totals(first, attempts), routes
    last = p.optimize(motion, [Equalize], x0=first.x, **kw)
    attempts.append(last)
    routes.append(Route.of("uniform motion, resumed to the full iteration limit", last))
    return _with_totals(last, attempts), routes


def _maximisers(robot, ranges: JointRanges | None, seen: list) -> list[tuple[str, np.ndarray]]:
    """The motions that maximise each joint (each once: one can maximise several joints)."""
    if ranges is None:
        return []
    keys, out = {x.tobytes() for x in seen}, []
    for j, x in enumerate(ranges.hi_x):
        if x is not None and x.tobytes() not in keys:
            keys.add(x.tobytes())
            out.append((f"max-min from the motion maximising {robot.joints[j].name}", x))
    return out


def _maxmin_routes(p: Problem, motion, starts, kw, floor: float = 0.0,
                   ranges: JointRanges | None = None):
    """Max-min relaxations from ``starts``; the MAXMIN_KEPT best go on to ``Shortest``. Then a
    route whose solve broke down far from equal life (:func:`_broke_down`) is tried again from
    its relaxation through ``Band``, while that relaxation's weakest joint is above the best
    common level found so far (``floor`` or a route's, 1 / h), unless ``ranges`` do not overlap
    (no band can bring such joints together: the planar arm with a 100x elbow gearbox ran three
    band routes for nothing). Returns the (name, result) routes and the relaxations' solver
    results (work counters)."""
    load = LoadModel(p.robot, motion, p.grid(motion))
    T_n = p.T_n_h
    relaxed = [(name, solve(MaxMin(load, T_n, p.safeguards), x0, maxiter=p.relaxation_maxiter,
                            stall=p.stall_iterations))
               for name, x0 in starts]
    # each relaxation's weakest joint, 1 / h on the solve grid (1 ms levels differ by 0.1-0.3 %)
    relaxed = sorted(((name, r, float(np.min(load.evaluate(r.x, grad=False).af / T_n)))
                      for name, r in relaxed), key=lambda nrw: -nrw[2])
    kept = relaxed[:MAXMIN_KEPT]
    tried = [(name, p.optimize(motion, [Shortest], x0=r.x, **kw)) for name, r, _ in kept]
    floor = max(floor, _best_level(c for _, c in tried))
    apart = ranges is not None and not ranges.overlap(T_n)[0]
    for (name, r, weakest), (_, c) in zip(kept, tried[:]):  # a copy: bands are appended
        if not apart and _broke_down(c) and weakest > floor * (1 + 1e-3):
            tried.append((f"{name}, through the narrowest band",
                          p.optimize(motion, [Band, Shortest], x0=r.x, **kw)))
            floor = max(floor, _best_level([tried[-1][1]]))
    return tried, [r for _, r, _ in relaxed]


def _best_level(results) -> float:
    """The largest common level (1 / h) of the results that reached equal life; 0 if none."""
    return max([0.0] + [_level(c) for c in results if _found(c)])


def _broke_down(c: CaseResult) -> bool:
    """Whether a max-min route's equal-life solve broke down far from equal life: SLSQP ended
    unconverged on anything but its iteration limit (its subproblem or line search) more than
    :data:`FINISH_CV` from equal life. A relaxation leaves the joints above its weakest where
    they are, up to decades apart, and ``Shortest``'s equalities from there can break SLSQP's
    subproblem; the band brings the joints together by inequalities first. Robustness seed 10
    case02 (UR5, 2.59 kg, 4.5 s, m = 17): the uniform motion's relaxation had its weakest joint
    at 95 % of the bound, the others up to 30x above; Shortest from it stopped "More than 3*n
    iterations in LSQ subproblem" at CV 1.6, Band then Shortest reached equal life at 23 % of
    the bound, where the case's mode had 9 %. Routes stopped by the iteration limit at CV
    0.12-0.65 (six, in seed 8 case00, seed 9 case03, seed 10 case02 and case07) gained nothing
    through the band and added 12-100 % to their cases' solver evaluations, so they are left as
    they are; one near equal life is :func:`finish_shortest`'s. A stalled solve
    (:data:`motion.slsqp.STALL_STEP`), or one whose joints came no closer
    (:class:`motion.slsqp.ProgressWatch`), is one the iteration limit would have stopped
    later."""
    return (not _found(c) and not c.solve.converged and not c.t_accel_cv <= FINISH_CV
            and not c.solve.message.startswith(UNFINISHED))


def design_shortest(p: Problem, motion: SplineMotion, equalized: CaseResult,
                    ranges: JointRanges | None = None, seed: int = 0, quick: bool = False,
                    maxiter: int = MAXITER, unfinished: "Design | None" = None,
                    uniform_maxmin: bool = True) -> tuple[CaseResult, list[Route], str]:
    """``unfinished``: a design that remembers the best route short of equal life.
    ``uniform_maxmin=False``: the max-min route from the uniform motion only if the route from
    the equalize optimum did not reach equal life (an auto-m design whose ranges are searched:
    :func:`motion.control_points.design_auto` says why)."""
    kw = dict(verify_drake=False, af_initial=equalized.af_initial, maxiter=maxiter)
    tried = [("the equalize optimum", p.optimize(motion, [Shortest], x0=equalized.x, **kw))]
    # Max-min starts: the uniform motion and the motion that maximises each joint. Paper robot,
    # m = 10, the best of these reached 0.390 at t_f = 2 s (J3's; bound 0.524), 0.203 at 5 s
    # (J4's; 0.294), 0.077 at 8 s (J2's; 0.125), where equalize-optimum and uniform max-min
    # reached 0.236, 0.154, 0.053. The max-min level bounds what Shortest reaches from it, so
    # only the MAXMIN_KEPT best go on to the equal-life solve.
    starts = [("max-min from the uniform motion", motion.initial_x())] + _maximisers(
        p.robot, ranges, [motion.initial_x()])
    if not uniform_maxmin and _found(tried[0][1]):
        starts = starts[1:]
    more, relaxed = _maxmin_routes(p, motion, starts, kw, _best_level(c for _, c in tried),
                                   ranges)
    tried += more
    if not any(_found(c) for _, c in tried):
        tried += list(_spread_routes(p, motion, Shortest, seed, kw, seeded=not quick))
    routes = [Route.of(name, c) for name, c in tried]
    good = [(n, c) for n, c in tried if _found(c)]
    if good:
        name, best = max(good, key=lambda nc: _level(nc[1]))
        why = (f"kept the route from {name}: the largest common level of the "
               f"{len(good)} of {len(tried)} routes that reached equal life")
    else:  # nothing equal: keep the closest to equal, and say so
        name, best = min(tried, key=lambda nc: nc[1].t_accel_cv)
        why = f"no route reached equal life; shown: the route from {name}, the closest (CV)"
    other = [c for n, c in tried if c is not best]
    relaxed_work = [replace(best, solve=r) for r in relaxed]  # their solver work counts too
    if unfinished is not None:
        for n, c in tried:
            unfinished.note_unfinished(n, c)
    return replace(_with_totals(best, [c for _, c in tried] + relaxed_work),
                   alternatives=[float(np.mean(c.verification.af)) for c in other]), routes, why


def seeded(robot: Robot, motion: SplineMotion, start: int) -> SplineMotion:
    """The motion of start ``start``: 0 is ``motion`` (routes from the uniform motion); k >= 1
    starts every route from a seeded perturbation of it instead (:func:`perturbed_starts`)."""
    if start == 0:
        return motion
    x = perturbed_starts(robot, motion, 1, (101, int(start)))[0]
    return SplineMotion(motion.q0, motion.qf, motion.t_f_s, motion.m, motion.k, x_start=x)


def design(p: Problem, motion: SplineMotion, objectives, *, ranges: bool | None = None,
           seed: int = 0, quick: bool = False, maxiter: int = MAXITER,
           fallback: bool = True, uniform_maxmin: bool = True) -> Design:
    """Test modes of one cycle time for the requested objectives (shortest needs equalize).
    Each joint's reachable AF range is computed when ``ranges`` is True, or when it is None and
    ``shortest`` is asked for; False skips it (a design search adds them later, where they
    matter: :func:`add_ranges`). ``fallback``: :func:`finish` and :func:`motion.modes.stand_ins`
    at the end (an auto-m design applies them per m and after its last m instead).
    ``uniform_maxmin``: see :func:`design_shortest`."""
    af_initial = p.verify(motion, motion.initial_x()).af  # once per cycle time
    eq, eq_routes = design_equalize(p, motion, af_initial, seed, quick, maxiter)
    out = Design({})
    if ranges or (ranges is None and "shortest" in objectives):
        starts = [motion.initial_x()] + ([eq.x] if eq.feasible else [])
        out.ranges = reachable(p, motion, starts, seed=seed, af_initial=af_initial)
    if "shortest" in objectives:
        sh, routes, why = design_shortest(p, motion, eq, out.ranges, seed, quick, maxiter, out,
                                         uniform_maxmin)
        out.cases["shortest"], out.routes["shortest"], out.chosen["shortest"] = sh, routes, why
        if not _found(eq) and _found(sh):  # an equal-life motion is a minimum of Eq. (16)
            polished = p.optimize(motion, [Equalize], x0=sh.x, verify_drake=False,
                                  af_initial=af_initial)
            eq_routes.append(Route.of("the shortest test mode", polished))
            if _found(polished):
                eq = _with_totals(polished, [eq, polished],
                                  "; the uniform start stalled, started from the shortest mode")
    if "equalize" in objectives:
        out.cases["equalize"], out.routes["equalize"] = eq, eq_routes
        reached = next((r.name for r in eq_routes if r.equal and r.feasible), None)
        out.chosen["equalize"] = (f"kept the route from {_the(reached)}" if _found(eq) and reached
                                  else "no route reached equal life; shown: the last attempt")
    if fallback:
        finish(p, motion, out, maxiter)
        stand_ins(out, eq)
    # Drake's check once per mode: a mode kept by finish already has it (NaN: not checked yet)
    out.cases = {name: c if np.isfinite(c.verification.drake_max_rel_diff)
                 else drake_checked(p.robot, motion, c) for name, c in out.cases.items()}
    if out.ranges is not None:
        for c in out.cases.values():
            if c.feasible:
                out.ranges.add(c.x, c.verification.af)
    return out


def finished_by_equalize(p: Problem, motion: SplineMotion, x0, af_initial,
                         maxiter: int = MAXITER) -> CaseResult:
    """A shortest route that stopped near equal life at ``x0``, finished by one equalize solve
    (named ``shortest``): equalize from there converges like a feasibility solve."""
    c = p.optimize(motion, [Equalize], x0=x0, verify_drake=False, af_initial=af_initial,
                   maxiter=maxiter)
    return replace(c, objective="shortest")


def finish_shortest(p: Problem, motion: SplineMotion, d: Design, maxiter: int = MAXITER) -> bool:
    """The best shortest route that stopped short of equal life (``d.unfinished``), finished by
    one equalize solve from where it stopped, kept as the shortest mode if that reaches equal
    life at a higher common level than the mode found (or none was). SLSQP's ``Shortest`` creeps
    at m = 31 (500 iterations of 0.1-0.7 s, the level still rising) while equalize from a motion
    near equal life converges like a feasibility solve. Returns whether ``d`` changed."""
    if "shortest" not in d.cases or d.unfinished is None:
        return False
    name, x0, level = d.unfinished
    current = d.cases["shortest"]
    if _found(current) and level <= _level(current) * (1 + 1e-6):
        return False
    c = finished_by_equalize(p, motion, x0, current.af_initial, maxiter)
    changed = _keep_if_better(p.robot, motion, d, f"{name}, finished to equal life by equalize",
                              c)
    d.unfinished = None  # finished once, whatever came of it (its own result not again)
    if changed:
        d.finished_only = not _found(current)
    return changed


def finish(p: Problem, motion: SplineMotion, d: Design, maxiter: int = MAXITER) -> bool:
    """:func:`finish_shortest`; if that changed the shortest mode, an equalize mode not found
    yet is then also tried from it (an equal-life motion within every limit is a minimum of
    Eq. 16). Returns whether the shortest mode changed."""
    if not finish_shortest(p, motion, d, maxiter):
        return False
    if "equalize" in d.cases and not _found(d.cases["equalize"]):
        equalize_route(p, motion, d, "the finished shortest test mode", d.cases["shortest"].x,
                       maxiter)
    return True


def equalize_route(p: Problem, mo, d: Design, name: str, x0, maxiter: int = MAXITER) -> bool:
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


def improve_from(p: Problem, motion: SplineMotion, d: Design,
                 starts: list[tuple[str, np.ndarray]], maxiter: int = MAXITER) -> bool:
    """Try ``shortest`` from other motions (e.g. the optima of neighbouring cycle times: the
    same control points, played slower or faster); keep a found result with a higher common
    level. Paper robot, m = 10: 6 s from the 5 s optimum 0.122 -> 0.158, 7 s from the 8 s one
    0.097 -> 0.117, 9 s from 8 s 0.050 -> 0.055. Returns whether ``d`` changed."""
    if "shortest" not in d.cases:
        return False
    current = d.cases["shortest"]
    kw = dict(verify_drake=False, af_initial=current.af_initial, maxiter=maxiter)
    changed = False
    for name, x0 in starts:
        c = p.optimize(motion, [Shortest], x0=x0, **kw)
        changed |= _keep_if_better(p.robot, motion, d, name, c)
    return changed


def range_starts(motion: SplineMotion, d: Design) -> list[np.ndarray]:
    """The motions the ranges of a design start from: the start motion and its test modes,
    each once (a shortest case may be the equalize mode:
    :func:`motion.modes.equalize_as_shortest`); and the uniform motion too when the auto-m
    ladder started the routes elsewhere (outside a limit, it is still a start for the
    extremes: ``SplineMotion.start_carried_from_m``)."""
    own = [motion.uniform_x()] if getattr(motion, "start_carried_from_m", None) else []
    return distinct([motion.initial_x()] + own + [c.x for c in d.cases.values() if c.feasible])


def add_ranges(p: Problem, motion: SplineMotion, d: Design, seed: int = 0,
               ranges: JointRanges | None = None,
               minima: bool = True, perturbed: int = PERTURBED_STARTS,
               maxiter: int = MAXITER, lazy: bool = False, witnesses=()) -> bool:
    """The joints' reachable ranges of a design found without them (the design search's best
    cycle times; ``ranges`` if they were computed elsewhere, e.g. one task per joint), and
    ``shortest`` tried again by max-min from the motions that maximise each joint (the routes
    that won at 2 s on the paper robot; :func:`_maxmin_routes`, with its band routes). Returns
    whether ``shortest`` changed. ``witnesses``: more motions that widen the ranges (e.g. a
    lower m's extremes carried up)."""
    modes = range_starts(motion, d)[1:]
    d.ranges = ranges if ranges is not None else reachable(
        p, motion, range_starts(motion, d), seed=seed, minima=minima, perturbed=perturbed,
        lazy=lazy, witnesses=witnesses)
    for c in d.cases.values():
        if c.feasible:
            d.ranges.add(c.x, c.verification.af)
    if "shortest" not in d.cases:
        return False
    kw = dict(verify_drake=False, af_initial=d.cases["shortest"].af_initial, maxiter=maxiter)
    t0 = time.perf_counter()
    tried, relaxed = _maxmin_routes(p, motion, _maximisers(p.robot, d.ranges, modes), kw,
                                    _best_level([d.cases["shortest"]]), d.ranges)
    changed = False
    for name, c in tried:
        changed |= _keep_if_better(p.robot, motion, d, name, c)
    best = d.cases["shortest"]
    d.cases["shortest"] = _with_totals(best, [best] + [replace(best, solve=r) for r in relaxed])
    d.ranges_routes_wall_s += time.perf_counter() - t0
    return changed


def _keep_if_better(robot, motion, d: Design, name: str, c: CaseResult) -> bool:
    """Record route ``c`` of ``shortest``; keep it if it is found with a higher common level."""
    d.routes.setdefault("shortest", []).append(Route.of(name, c))
    d.note_unfinished(name, c)
    if d.ranges is not None and c.feasible:
        d.ranges.add(c.x, c.verification.af)
    best = d.cases["shortest"]
    if _found(c) and (not _found(best) or _level(c) > _level(best) * (1 + 1e-6)):
        d.finished_only = False
        d.cases["shortest"] = drake_checked(robot, motion, _with_totals(c, [best, c]))
        d.chosen["shortest"] = (f"kept the route from {name}: the largest common level of "
                                "every route that reached equal life")
        return True
    d.cases["shortest"] = _with_totals(best, [best, c])  # the work counts either way
    return False
