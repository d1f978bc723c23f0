"""What each case *is*, decided once: equal-life status, its reason and advice, the bound from
the joints' reachable ranges, the plan, and which case is recommended.

The CLI and the report only print what this module decides (docs/results.md).

* ``"found"``: converged, CV of the accelerated test times <= 0.05 % at 1 ms (half the paper's
  0.1 %), every limit holds at 1 ms.
* ``"impossible"``: the reachable ranges found for ``a_i = AF_i / T_n,i`` do not overlap: no joint
  got below a level that another could not reach, from several starts per joint; or they
  overlap one by one but not together: the narrowest band of all joints' levels found (auto m,
  :func:`motion.ranges.closest`) stayed :data:`motion.ranges.APART` or more apart, converged at
  the finest m tried (with the joint behind refined, :mod:`motion.refine`); or no motion found
  holds every joint at once below APART times the level the weakest joint reaches at best
  alone (the ceiling, :func:`motion.ranges.ceiling`). (All are local optima: a motion the
  search missed could make a case possible.)
* ``"not found"``: they overlap (or were not computed, or a joint found no feasible motion at
  all), and the solver did not get there; also when the fast path and Drake disagree.
"""

from __future__ import annotations

import math

import numpy as np

import reliability.testplan as tp
from motion.control_points import AUTO_CONTROL_POINTS
from motion.ranges import APART, JointRanges
from motion.robot import RPM_TO_RAD_S
from motion.solver import CV_TARGET, CaseResult
from motion.modes import Design

TIE_TOLERANCE = 0.005  # test hours within 0.5 % count as a tie -> the longer t_f wins
# Fast-path (Pinocchio) torques against Drake's on the returned 1 ms trajectory: measured
# <= 1.2e-15 relative on every shipped robot; anything above this is a model disagreement.
DRAKE_AGREEMENT = 1e-9
FOUND, IMPOSSIBLE, NOT_FOUND = "found", "impossible", "not found"


# a payload is the lever of a case its wrist joints limit; the tool can design one (issue 18)
DESIGN_IT = "robot.payload_design lets altplan design the block"


def _status(c: CaseResult, ranges: JointRanges | None, names: list[str],
            boxes: bool = False, lever=None) -> tuple[str, str, list]:
    """(status, reason, advice) of one test mode; ``lever``: what moving the payload's CoM off
    the flange axis gave (:class:`motion.payload_lever.PayloadLever`), for a case not found."""
    T_n = np.asarray(c.T_n_h, float)
    if c.converged_equal and c.feasible and c.verification.drake_max_rel_diff <= DRAKE_AGREEMENT:
        return FOUND, "equal accelerated test times within every limit, verified at 1 ms", []
    if c.converged_equal and c.feasible:  # the fast path and Drake disagree: trust neither
        return NOT_FOUND, (f"the fast-path torques differ from Drake's by "
                           f"{c.verification.drake_max_rel_diff:.3g} (relative) on this motion"), [
            "report the robot model: the dynamics paths disagree"]
    if ranges is not None and not np.all(np.isfinite(ranges.hi)):
        stuck = [names[j] for j in np.flatnonzero(~np.isfinite(ranges.hi))]
        return NOT_FOUND, (f"no motion within every limit was found for {', '.join(stuck)} "
                           f"(not even the ranges' searches): " +
                           "; ".join(c.verification.violations or [c.solve.message])), [
            "check the limits against the poses and the payload (e.g. the static torque at the "
            "start and end poses against the torque cap)", "another cycle time",
            "other start and end poses"]
    if ranges is not None:
        ok, j_lo = ranges.overlap(T_n)
        bound, j_hi = ranges.level_bound(T_n)
        if not ok:
            reason = (f"the reachable ranges found ({ranges.solves} searches from several starts "
                      f"per joint{_carried_words(ranges)}) do not overlap: {names[j_lo]} got no "
                      f"lower than AF {ranges.lo[j_lo]:.3g} (T_accel {T_n[j_lo] / ranges.lo[j_lo]:.4g} h) while "
                      f"{names[j_hi]} got no higher than AF {ranges.hi[j_hi]:.3g} (T_accel "
                      f"{T_n[j_hi] / ranges.hi[j_hi]:.4g} h)")
            return IMPOSSIBLE, reason, [
                f"load {names[j_hi]}: a payload with inertia about its axis, or a CoM offset "
                f"from it, raises its AF ({DESIGN_IT})",
                f"unload {names[j_lo]} (poses where gravity loads it less, a lighter payload)",
                "other start and end poses, another cycle time, more control points"]
        load_it = (f"load {names[j_hi]}: a payload with inertia about its axis, or a CoM "
                   f"offset from it, raises its AF with less load on the other joints "
                   f"({DESIGN_IT})")
        if ranges.apart():
            return IMPOSSIBLE, _apart_reason(ranges, T_n, names, j_hi), [
                load_it, "other start and end poses, another cycle time"]
        if ranges.held_apart(T_n):
            return IMPOSSIBLE, _held_reason(ranges, T_n, names, j_hi), [
                load_it, "other start and end poses (shorter strokes, poses where gravity loads "
                "the other joints less), another cycle time"]
        reason = (f"the reachable ranges found overlap (up to a level set by {names[j_hi]}, "
                  f"AF {ranges.hi[j_hi]:.3g} at best), but no route reached equal life: ")
        if ranges.closest_starts:
            reason += (f"the closest the joints came together is {_apart(ranges.closest_ratio)} "
                       f"(searched from {ranges.closest_starts} starts"
                       + ("" if ranges.closest_converged else ", no search converged") + "); ")
    else:
        reason = "the joints' ranges were not computed (altplan run --ranges): "
    why = []
    if not c.converged_equal:
        why.append(f"{c.solve.message}, T_accel CV {100 * c.t_accel_cv:.3g} % at 1 ms")
    if not c.feasible:
        why.append("limits violated: " + "; ".join(c.verification.violations))
    advice = ["more control points (motion.control_points: auto tries "
              f"{', '.join(map(str, AUTO_CONTROL_POINTS))})", "another cycle time",
              "other start and end poses"]
    if any(x.startswith("clearance ") for x in c.verification.violations):
        room = "the keep-out boxes (workcell.boxes) or the poses" if boxes else "the poses"
        advice.insert(0, f"more room: move {room} away from the pair named; a smaller "
                         "workcell.clearance_m only if the cell allows it")
    if ranges is not None:
        others = float(np.median(ranges.hi / T_n))
        advice.insert(0, _lever_words(lever, names[j_hi]) or
                      f"a payload that loads {names[j_hi]} (inertia about its axis, or a CoM "
                      f"off it): it reaches at most AF {ranges.hi[j_hi]:.3g}, the joints' "
                      f"median maximum is AF {others * T_n[j_hi]:.3g} ({DESIGN_IT})")
    return NOT_FOUND, reason + "; ".join(why), advice


def _lever_words(lever, joint: str) -> str | None:
    """The advice a case not found gets from its payload's path (motion.payload_lever)."""
    if lever is None or not lever.steps:
        return None
    cm = lambda k: f"{100 * k * lever.offset_m:.1f} cm"  # noqa: E731
    last = lever.steps[-1]
    there = (f"the joints {_apart(last.ratio)} there" if math.isfinite(last.ratio) else
             "no motion within every limit met there")
    if lever.factor is None:
        return (f"a payload that loads {joint} more: not even with the block's CoM "
                f"{last.factor:g}x as far off the flange axis ({cm(last.factor)} instead of "
                f"{cm(1)}, the same mass) was equal life found ({there}); a heavier block, "
                f"or inertia about the axis ({DESIGN_IT})")
    stop = "" if last.found else f", and not at {last.factor:g}x ({there})"
    return (f"a payload that loads {joint} more: with the block's CoM {lever.factor:g}x as far "
            f"off the flange axis ({cm(lever.factor)} instead of {cm(1)}; the same mass and "
            f"inertia about its CoM) equal life was found, T_accel "
            f"{1 / lever.level_per_h:.4g} h{stop} ({DESIGN_IT})")


def _apart(ratio: float) -> str:
    """How far apart the joints' levels are (max / min): "1.13x apart", or in percent below
    1.01x, where three digits read "1x" (robustness seed 37 case24's lever step at 1.8x, 1.004x
    apart and not found, read "the joints 1x apart there")."""
    return f"{100 * (ratio - 1):.2g} % apart" if ratio < 1.01 else f"{ratio:.3g}x apart"


def _carried_words(ranges: JointRanges) -> str:
    """How ranges carried up from a lower m were searched (motion.verdict)."""
    m = getattr(ranges, "coarse_m", None)
    return "" if m is None else f", at m = {m} and then from their extremes"


def _ceiling_json(ranges: JointRanges | None, T_n) -> dict | None:
    """results.json's ``ceiling_together``: for a case searched together or whose ceiling was
    searched (a case not found), the lowest ceiling met; None otherwise."""
    if ranges is None or not (ranges.ceiling_starts or ranges.closest_starts) \
            or not math.isfinite(ranges.ceiling_level):
        return None
    return {"level_per_h": ranges.ceiling_level, "af": ranges.ceiling_af,
            "starts": ranges.ceiling_starts, "held_apart": ranges.held_apart(T_n)}


def _held_reason(ranges: JointRanges, T_n, names, j_hi: int) -> str:
    """Why joints whose ranges overlap one by one cannot meet: the lowest ceiling found."""
    top = int(np.argmax(np.asarray(ranges.ceiling_af) / T_n))
    bound = ranges.level_bound(T_n)[0]
    return (f"each joint's reachable range overlaps the others' (up to a level set by "
            f"{names[j_hi]}, AF {ranges.hi[j_hi]:.3g} at best alone), but not held together: "
            f"from {ranges.ceiling_starts} starts no motion found within every limit holds "
            f"every joint below {names[top]}'s AF {ranges.ceiling_af[top]:.3g}, "
            f"{ranges.ceiling_level / bound:.3g}x the level {names[j_hi]} reaches at best "
            f"(equal life needs every joint at one level; {APART:g}x or more counts as "
            f"impossible)")


def _apart_reason(ranges: JointRanges, T_n, names, j_hi: int) -> str:
    """Why joints whose ranges overlap one by one cannot meet: the closest motion found."""
    a = np.asarray(ranges.closest_af) / T_n
    lo, hi = int(np.argmin(a)), int(np.argmax(a))
    return (f"each joint's reachable range overlaps the others' (up to a level set by "
            f"{names[j_hi]}, AF {ranges.hi[j_hi]:.3g} at best alone), but not together: from "
            f"{ranges.closest_starts} starts the closest motion found within every limit has "
            f"{names[lo]} at AF {ranges.closest_af[lo]:.3g} while {names[hi]} is at AF "
            f"{ranges.closest_af[hi]:.3g}, {ranges.closest_ratio:.3g}x apart in test time "
            f"(equal life needs 1x; a search ending {APART:g}x or more apart counts as "
            f"impossible)")


def _with_m(name: str, status: str, reason: str, advice: list, d: Design,
            names: list[str] | None = None):
    """The reason and advice of a case whose m the tool chose: which m it was found at and
    what the others gave; a case not found was tried at every m, so more are not advised."""
    if not d.m_tried:
        return reason, advice
    others = [t for t in d.m_tried if t.m != d.m or name not in t.outcome]
    words = "; ".join(f"m = {t.m}: " + ("found" if t.outcome.get(name) == "found" else
                                       f"{t.outcome.get(name, 'not tried')}") for t in others)
    at = f"m = {d.m}"
    if getattr(d, "joint_m", None):  # one joint refined beyond the others (motion.refine)
        fine = [n for n, m in zip(names or [], d.joint_m) if m == max(d.joint_m)]
        at += f" for {', '.join(fine) or 'one joint'}, m = {min(d.joint_m)} for the others"
    last = d.m_tried[-1]
    if last.climb_only and last.m == d.m and len(d.m_tried) > 1:  # motion.climb.climb_past_cap
        below = d.m_tried[-2].m
        at += (f", climbed from the m = {below} mode after its ranges" if name == "shortest" else
               f", the m = {below} mode carried up unchanged (the same curve)")
    if status == FOUND:
        return f"{reason}; found at {at}" + (f" ({words})" if words else ""), advice
    tried = ", ".join(str(t.m) for t in d.m_tried)
    below = getattr(d.ranges, "coarse_m", None)
    # decided by its ranges at d.m (motion.verdict); a climbed case's ranges are carried up too,
    # but it has a design of d.m's own
    if below is not None and not last.climb_only:
        at += (f", the m = {below} modes carried up: m = {d.m} was decided by its ranges, "
               "with no design of its own")
    advice = [a.replace(", more control points", "") for a in advice
              if not a.startswith("more control points")]
    return f"{reason} (tried m = {tried}; shown: {at})", advice


def _bound(ranges: JointRanges | None, T_n_h, names) -> dict | None:
    """The best bound found: the weakest joint's largest AF found (None if not computed, or
    if a joint had no feasible motion at all)."""
    if ranges is None or not np.all(np.isfinite(ranges.hi)):
        return None
    level, j = ranges.level_bound(T_n_h)
    return {"level_per_h": level, "joint": names[j], "af": float(ranges.hi[j]),
            "T_accel_h": 1.0 / level}


def found_level(design: Design, objectives, study) -> float | None:
    """The largest common level of equal life (1 / longest T_accel at 1 ms, 1/h) among the
    design's objectives that are ``found``; None if none is. The same figure as the cases'
    records give, without building them (the driver compares cycle times by it)."""
    names = [j.name for j in study.joints]
    levels = []
    for name in objectives:
        c = design.cases[name]
        if _status(c, design.ranges, names, bool(study.workcell.boxes))[0] == FOUND:
            plan = tp.test_plan(c.T_n_h, np.asarray(c.verification.af), c.t_f_s,
                                study.reliability.duty_h_per_day)
            levels.append(1.0 / max(plan.T_accel_h))
    return max(levels, default=None)


def case_record(name: str, design: Design, study, csv: str, csv0: str, point=None) -> dict:
    """One case of results.json (docs/results.md); ``point`` gives its m and start."""
    c = design.cases[name]
    names = [j.name for j in study.joints]
    v = c.verification
    af = np.asarray(v.af)
    af0 = np.asarray(c.af_initial)
    plan = tp.test_plan(c.T_n_h, af, c.t_f_s, study.reliability.duty_h_per_day)
    lever = getattr(design, "payload_lever", None)
    status, reason, advice = _status(c, design.ranges, names, bool(study.workcell.boxes), lever)
    reason, advice = _with_m(name, status, reason, advice, design, names)
    bound = _bound(design.ranges, c.T_n_h, names)
    level = float(np.min(af / c.T_n_h))
    rec = {
        "t_f_s": c.t_f_s, "objective": c.objective,
        "control_points": design.m or (None if point is None else point.m),
        "control_points_chosen": bool(design.m),
        "control_points_tried": [{"m": t.m, "outcome": t.outcome, "level_per_h": t.level,
                                  "wall_s": round(t.wall_s, 3), "climb_only": t.climb_only}
                                 for t in design.m_tried],
        "start": 0 if point is None else point.start,
        "equal_life": status, "status_reason": reason, "advice": advice,
        "converged": bool(c.converged_equal), "feasible": bool(c.feasible),
        "message": c.solve.message if c.converged_equal or not c.solve.converged else
        f"{c.solve.message}, but T_accel CV {100 * c.t_accel_cv:.3f} % > "
        f"{100 * CV_TARGET:g} % at 1 ms",
        "iterations": c.solve.iterations, "nfev": c.solve.nfev, "njev": c.solve.njev,
        "wall_s": round(c.solve.wall_s, 3), "correction_rounds": c.rounds,
        "af_initial": af0.tolist(), "af_optimal": af.tolist(),
        "af_mean": float(af.mean()), "af_std": float(af.std()), "af_cv": float(af.std() / af.mean()),
        "af_initial_mean": float(af0.mean()), "af_initial_std": float(af0.std()),
        "af_initial_cv": float(af0.std() / af0.mean()),
        "T_accel_cv": c.t_accel_cv,
        "af_reachable": None if design.ranges is None or not np.all(
            np.isfinite(design.ranges.hi)) else design.ranges.pairs(),
        "af_reachable_searched": None if design.ranges is None else [
            [bool(a), bool(b)] for a, b in zip(design.ranges.lo_searched,
                                               design.ranges.hi_searched)],
        # from how many starts (ranges pickled before the counts: unknown)
        "af_reachable_starts": None if design.ranges is None or not design.ranges.starts_known
        else [
            [int(a), int(b)] for a, b in zip(design.ranges.lo_starts, design.ranges.hi_starts)],
        # the lower m whose searches the ranges carry (motion.verdict); null: this m's only
        "af_reachable_from_m": None if design.ranges is None else getattr(design.ranges,
                                                                          "coarse_m", None),
        "bound": bound,
        "bound_fraction": None if bound is None or status != FOUND else level / bound["level_per_h"],
        "routes": [vars(r) for r in design.routes.get(name, [])],
        "route_choice": design.chosen.get(name, ""),
        "closest_together": None if design.ranges is None or not design.ranges.closest_starts
        else {"ratio": design.ranges.closest_ratio, "af": design.ranges.closest_af,
              "starts": design.ranges.closest_starts,
              "converged": design.ranges.closest_converged, "apart": design.ranges.apart()},
        "ceiling_together": _ceiling_json(design.ranges, c.T_n_h),
        "payload_lever": None if lever is None else lever.to_json(),
        "ranges_solves": None if design.ranges is None else design.ranges.solves,
        "ranges_wall_s": None if design.ranges is None else round(design.ranges.wall_s, 3),
        "ranges_routes_wall_s": round(design.ranges_routes_wall_s, 3),
        "peak_torque_ratio": v.peak_torque_ratio, "peak_speed_ratio": v.peak_speed_ratio,
        "angle_margin_deg": v.angle_margin_deg, "peak_torque_rate_Nm_s": v.peak_torque_rate_Nm_s,
        "peak_acceleration_rad_s2": v.peak_acceleration_rad_s2,
        "peak_jerk_rad_s3": v.peak_jerk_rad_s3,
        "avg_torque_Nm": v.avg_torque_Nm,
        "avg_speed_rpm": [w / RPM_TO_RAD_S for w in v.avg_speed_rad_s],
        "violations": v.violations, "active_limits": v.active_limits,
        "drake_max_rel_diff": v.drake_max_rel_diff,
        "min_clearance_m": v.min_clearance_m, "clearance_pair": v.clearance_pair,
        "clearance_t_s": v.clearance_t_s, "clearance_required_m": v.clearance_required_m,
        "clearance_pairs_checked": v.clearance_pairs_checked,
        "clearance_by_class": None if v.min_clearance_m is None else [
            {"class": k, "min_m": d, "pair": pair, "t_s": t}
            for k, d, pair, t in v.clearance_by_class],
        "alternative_routes_af_mean": c.alternatives,
        "T_n_h": plan.T_n_h, "T_accel_h": plan.T_accel_h, "test_hours": plan.test_hours,
        "cycles": plan.cycles, "calendar_days": plan.calendar_days,
        "history": {"objective": c.solve.history_objective, "af": c.solve.history_af},
        "trajectory_csv": csv, "initial_trajectory_csv": csv0,
    }
    if getattr(design, "joint_m", None):  # one joint refined beyond the others (motion.refine)
        rec["control_points_per_joint"] = list(design.joint_m)
    return rec


def shortest_found(cases: list[dict]) -> int | None:
    """Index of the shortest "found" test; near-ties go to the longer t_f."""
    ok = [i for i, c in enumerate(cases) if c["equal_life"] == FOUND]
    if not ok:
        return None
    best = min(cases[i]["test_hours"] for i in ok)
    ties = [i for i in ok if cases[i]["test_hours"] <= best * (1 + TIE_TOLERANCE)]
    return max(ties, key=lambda i: (cases[i]["t_f_s"], -cases[i]["test_hours"]))


def recommend(cases: list[dict], max_calendar_days: float = math.inf) -> int | None:
    """The shortest "found" test, if its calendar time fits ``max_calendar_days``."""
    best = shortest_found(cases)
    if best is None or cases[best]["calendar_days"] > max_calendar_days:
        return None
    return best
