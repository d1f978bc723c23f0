"""A found case's shortest mode climbed to a higher m, from its optimum (issue 15).

Every m of the auto-m ladder nests the knots of the one before, so a mode carried up is the
same curve (:meth:`SplineMotion.carry`), and one ``shortest`` solve from it can only use the
extra freedom. :func:`climb` is that step; :func:`climb_past_cap` takes it once more after the
ranges of the m kept, for a found case the ladder did not take above
:data:`motion.control_points.CLIMB_MAX_M`.
"""

from __future__ import annotations

from dataclasses import replace

from .modes import FINISH_CV, Design, Route, _found, _level, _with_totals
from .objective import Shortest
from .problem import Problem
from .solver import MAXITER, drake_checked
from .testmode import finished_by_equalize
from .trajectory import SplineMotion
from .verdict import carried, from_extremes

MIN_GAIN = 0.03  # a shortest level gaining less than 3 % at the next m ends the climb


def climb(p: Problem, prev: Design, coarse: SplineMotion, fine: SplineMotion,
          maxiter: int = MAXITER) -> tuple[Design | None, str]:
    """``prev`` (every objective found) carried to ``fine`` unchanged, and ``shortest`` tried
    from its optimum there (only the extra freedom can change it); None if it gained
    nothing, with why (:func:`why_not`; "" when kept).

    A climb that stopped unconverged within :data:`FINISH_CV` of equal life and above ``prev``'s
    level is finished by one equalize solve from where it stopped, as
    :func:`motion.testmode.finish_shortest` finishes a design's routes, kept if that is found.
    Measured on robustness seed 22's two cases found at m = 10 (each climb at m = 17 ended on its
    250-iteration limit and was thrown away as not found, "no higher common level"):

    * case00 (Panda 1.83 kg, 4.8 s): T_accel CV 0.03 %, within every limit, level 4.99e-6 1 / h
      against 8.48e-7 at m = 10 (the case kept 1.35e-6); equalize from there converged in 80
      iterations (4.6 s) to 4.97e-6;
    * case01 (UR10 9.98 kg, 3.4 s): CV 0.09 %, level 9.82e-7 against 2.20e-7 (kept), but an
      elbow torque 0.67 % over its limit at 1 ms (an unconverged round is not corrected); equalize,
      whose torque limit is a penalty, converged in 34 iterations (1.2 s) within every limit at
      9.78e-7. So the finish does not ask the climb to be within the limits."""
    cases = {}
    for name, c in prev.cases.items():
        x = fine.carry(coarse, c.x)
        cases[name] = replace(c, x=x, verification=p.verify(fine, x))
    routes = {k: list(v) for k, v in prev.routes.items()}
    chosen = dict(prev.chosen)
    sh = cases.get("shortest")
    if sh is None:
        return None, "no shortest mode to climb from"
    c = p.optimize(fine, [Shortest], x0=sh.x, verify_drake=False, af_initial=sh.af_initial,
                   maxiter=maxiter)
    name = f"the m = {coarse.m} shortest mode"
    routes["shortest"].append(Route.of(f"{name}, at m = {fine.m}", c))
    attempts, how = [sh, c], ""
    if not _found(c) and c.t_accel_cv <= FINISH_CV and _level(c) > _level(sh) * (1 + 1e-6):
        c = finished_by_equalize(p, fine, c.x, sh.af_initial, maxiter)
        how = ", finished to equal life by equalize"
        routes["shortest"].append(Route.of(f"{name}, at m = {fine.m}{how}", c))
        attempts.append(c)
    if not _found(c) or _level(c) <= _level(sh) * (1 + 1e-6):
        return None, why_not(c, _level(sh))
    cases["shortest"] = drake_checked(p.robot, fine, _with_totals(c, attempts))
    chosen["shortest"] = f"{chosen.get('shortest', '')}; then from {name} at m = {fine.m}{how}"
    cases = {k: (v if k == "shortest" else drake_checked(p.robot, fine, v)) for k, v in
             cases.items()}
    return Design(cases, routes, chosen), ""


def why_not(c, level: float) -> str:
    """Why a climb's end state ``c`` is not kept over a mode at ``level``: the first limit it
    is over at 1 ms, else how far from equal life it stopped, else that it is no higher. (It
    had read "no higher common level" whatever the cause; seed 25's three climbs thrown away at
    622dd20 were each over a limit, two of them equal at 1.8-3.6x the level.)"""
    v = c.verification
    if not c.feasible:
        more = len(v.violations) - 1
        return f"over a limit: {v.violations[0]}" + (f" (and {more} more)" if more > 0 else "")
    if not c.converged_equal:
        return (f"not equal life: accelerated test times {100 * c.t_accel_cv:.2g} % CV "
                f"({c.solve.message})")
    return f"no higher common level ({_level(c) / level:.3g}x)"


def climb_past_cap(p: Problem, d: Design, coarse: SplineMotion, fine: SplineMotion,
                   maxiter: int = MAXITER) -> tuple[Design | None, float | None, str]:
    """``d`` (every objective found at ``coarse``, its ranges searched there with their routes)
    climbed to ``fine`` by :func:`climb`: the design at ``fine`` if its level gains
    :data:`MIN_GAIN` (else None), the level the climb reached (None: none found) and why none
    was (:func:`why_not`; "" if one was). The
    ranges are ``d``'s carried up (:func:`motion.verdict.carried`: the same curves, their
    searches counted as ``coarse.m``'s), widened by the modes, and the bound is searched again
    at ``fine``, each joint from its carried maximum (:func:`motion.verdict.from_extremes`), so
    the bound fraction compares the mode with ``fine``'s bound, not ``coarse``'s.

    A climb gaining less than MIN_GAIN is not kept, where the ladder below the cap keeps it and
    stops: keeping it here costs that search of the bound at ``fine`` for a test under 3 %
    shorter.

    Why after the ranges and not instead of them: the ladder stops at CLIMB_MAX_M because the
    ranges and their routes at m = 31 cost minutes (robustness seed 24 case01, UR5: 865 s
    against 40 s at m = 17); the climb is one solve and the bound's searches from the carried
    maxima. Measured on robustness seed 24's UR10 cases found at m = 17 at 13-16 % of their
    bound (case03 at 5.8 s, case05 at 5.6 s, case13 at 4.2 s; no torque limit active, the wrists
    at their speed limits): the climb converged at 2.53x, 1.94x and 4.6x the level, in 21 s,
    20 s and 17 s. The bound rises with m too: searched again it rose 1.78x and 2.16x (case03,
    case05), so their fractions are 23 % and 15 %."""
    up, why = climb(p, d, coarse, fine, maxiter)
    if up is None:
        return None, None, why
    level = _level(up.cases["shortest"])
    if level < _level(d.cases["shortest"]) * (1 + MIN_GAIN):
        return None, level, ""
    r = carried(p, coarse, fine, d.ranges)
    for c in up.cases.values():
        if c.feasible:
            r.add(c.x, c.verification.af)
    from_extremes(p, fine, r, minima=False)
    return replace(up, ranges=r, ranges_routes_wall_s=d.ranges_routes_wall_s), level, ""
