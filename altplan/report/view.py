"""Report part: the view model -- every table as strings and every figure as SVG, so the
template only lays them out."""

from __future__ import annotations

import datetime as _dt
import importlib.metadata
import math
from pathlib import Path

import matplotlib
from markupsafe import Markup

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from .fmt import DASH, NBSP, _b_label, wrap_name, _bad, _count_word, fmt_days, fmt_fixed, fmt_g, fmt_hours, fmt_int, fmt_pct, fmt_sci, fmt_tf  # noqa: E402
from .load import ReportError, _check_csvs_exist, _csv_path, load_trajectory  # noqa: E402
from altplan.results import TIE_TOLERANCE  # noqa: E402
from motion.limits import JOINT_LIMITS  # noqa: E402
from motion.limits import state as limit_state  # noqa: E402

from .recheck import recheck_case  # noqa: E402
from .statistics import statistics_view  # noqa: E402
from .payload import payload_view  # noqa: E402
from .strobe import strobe_view  # noqa: E402
from .. import strokes  # noqa: E402
from .figures import _QUANTITIES, _RC, _new_fig, _svg, fig_convergence, fig_motion, fig_tradeoff  # noqa: E402

from .clearance import clearance_row  # noqa: E402
from .inputs import inputs_view  # noqa: E402
from .status import equal_life, fig_ranges, status_rows  # noqa: E402


OBJECTIVE_TEXT = {
    "equalize": "equalize: minimise log(AM/GM) of the joint AFs, Eq. (16) — equal life of all gearboxes",
    "shortest": "shortest: minimise the accelerated test time (largest T_accel of the joints)",
}


def case_flags(c: dict) -> dict:
    words, classes = [], []
    if equal_life(c) == "impossible":  # no equal-life motion exists (altplan.results)
        words.append("IMPOSSIBLE")
        classes.append("status-impossible")
    if not c["converged"]:
        words.append("NOT CONVERGED")
        classes.append("status-notconverged")
    if not c["feasible"]:
        words.append("INFEASIBLE")
        classes.append("status-infeasible")
    if words:
        classes.append("bad")
    return {"ok": not words, "words": words or ["OK"], "status": " + ".join(words) or "OK",
            "classes": " ".join(classes) or "status-ok"}


def recommendable(cases: list[dict], max_calendar_days: float = math.inf) -> set[int]:
    """Indices the docs/results.md rule allows: equal life found, least test hours, ties
    (within 0.5 %) to the longest t_f, within the calendar limit. A re-check of the runner."""
    ok = [i for i, c in enumerate(cases) if equal_life(c) == "found"
          and not _bad(c["test_hours"])]
    if not ok:
        return set()
    best = min(float(cases[i]["test_hours"]) for i in ok)
    ties = [i for i in ok if float(cases[i]["test_hours"]) <= best * (1 + TIE_TOLERANCE)]
    longest = max(float(cases[i]["t_f_s"]) for i in ties)
    return {i for i in ties if float(cases[i]["t_f_s"]) == longest
            and float(cases[i]["calendar_days"]) <= max_calendar_days}


def _variant_words(c: dict, cases: list[dict]) -> list[str]:
    """["m = 15", "start 1"]: what tells the case apart when a study varies m or starts."""
    words = []
    if len({x.get("control_points") for x in cases}) > 1:
        words.append(f"m = {c.get('control_points')}")
    if len({x.get("start", 0) for x in cases}) > 1:
        words.append(f"start {c.get('start', 0)}")
    return words


def _variant(c: dict, cases: list[dict]) -> str:
    """" (m = 15, start 1)", or nothing when the study varies neither."""
    words = _variant_words(c, cases)
    return f" ({', '.join(words)})" if words else ""


def _case_view(i: int, c: dict, rec: int | None, joints: list[dict], variant: str = "") -> dict:
    f = case_flags(c)
    t_acc = c.get("T_accel_h") or []
    gov = int(np.argmax(t_acc)) if len(t_acc) == len(joints) else None
    return {
        "index": i, "label": f"Case {i + 1}{variant}", "objective": c["objective"],
        "t_f": fmt_tf(c["t_f_s"]), "recommended": i == rec, **f,
        "message": c.get("message") or "", "violations": list(c["violations"] or []),
        "active_limits": list(c["active_limits"] or []),
        "iterations": fmt_g(c.get("iterations")), "nfev": fmt_g(c.get("nfev")),
        # the history plotted is the kept route's (its solve and correction rounds); the
        # iteration count is every route's and round's together
        "history_points": len((c.get("history") or {}).get("objective") or []),
        "route_choice": c.get("route_choice") or "",
        "wall_s": fmt_fixed(c.get("wall_s"), 1),
        "af_initial": [fmt_sci(x) for x in c["af_initial"]],
        "af_optimal": [fmt_sci(x) for x in c["af_optimal"]],
        "stats": {
            "initial": {"mean": fmt_sci(c["af_initial_mean"]), "std": fmt_sci(c["af_initial_std"]),
                        "cv": fmt_pct(c["af_initial_cv"])},
            "optimal": {"mean": fmt_sci(c["af_mean"]), "std": fmt_sci(c["af_std"]),
                        "cv": fmt_pct(c["af_cv"])}},
        "af_mean": fmt_sci(c["af_mean"]), "af_min": fmt_sci(min(c["af_optimal"])),
        "hours": fmt_hours(c["test_hours"]), "cycles": fmt_int(c["cycles"]),
        "days": fmt_days(c["calendar_days"]),
        "governing": joints[gov]["name"] if gov is not None else DASH,
    }


_NOTE = {"viol": "VIOLATED: ", "active": "active: "}


_SHOW = {"pct2": lambda v: fmt_fixed(100 * v, 2), "pct1": lambda v: fmt_fixed(100 * v, 1),
         "fixed2": lambda v: fmt_fixed(v, 2), "fixed0": lambda v: fmt_fixed(v, 0), "g": fmt_g,
         "pct_of_bound": fmt_g}  # without a bound: the value itself


def _limit_cell(lim, c: dict, jt: dict, j: int) -> tuple[str, float | None]:
    """One joint's cell of limit ``lim`` (motion.limits), as the limit says it is shown: its
    text and the share of its bound used (None: no bound)."""
    v = c.get(lim.value_key)
    if v is None:
        return DASH, None
    v = float(v[j])
    text = _SHOW[lim.show](v)
    if lim.margin:  # a distance to the nearer limit, against the joint's range
        return text, 1.0 - v / (float(jt["q_max_deg"]) - float(jt["q_min_deg"]))
    if lim.bound_key is None:  # a ratio to 100 %
        return text, v
    bound = jt.get(lim.bound_key, lim.bound_default)
    if bound is None:  # a share of no bound: nothing to show in a "[%]" column
        return (DASH if lim.show == "pct_of_bound" else text), None
    if lim.show == "g" and not lim.bound_header:  # the bound in the cell itself
        text = f"{text} / {fmt_g(bound)}"
    if lim.show == "pct_of_bound":  # the share of the bound, its value in Table 2.1
        text = fmt_fixed(100 * v / float(bound), 2)
    return text, v / float(bound)


LIMIT_COLUMNS_WIDTH = 74  # % of the page for the limit columns of Table 7.1


def shown_limits(joints: list[dict]) -> list:
    """The limits of the limit table: every shown one, an optional one (the robot's own
    acceleration and jerk) only when some joint has its bound."""
    return [lim for lim in JOINT_LIMITS if lim.shown and (
        not lim.optional or any(jt.get(lim.bound_key) is not None for jt in joints))]


def limit_columns(joints: list[dict]) -> list[dict]:
    """The limit table's columns: each shown limit, and its bound where it has a column; widths
    in % of the page (a "value / bound" cell is the widest)."""
    cols = []
    for lim in shown_limits(joints):
        wide = lim.show == "g" and not lim.bound_header
        cols.append({"key": lim.key, "header": lim.header, "cell": True,
                     "width": 12 if wide else 8 if lim.optional else 9})
        if lim.bound_header:
            cols.append({"key": lim.key, "header": lim.bound_header, "cell": False,
                         "width": 7})
    # the joint (11 %) and result (15 %) columns keep their room: the optional columns (the
    # robot's acceleration and jerk) narrow the others instead of pushing the table off the page
    total = sum(c["width"] for c in cols)
    if total > LIMIT_COLUMNS_WIDTH:
        for c in cols:
            c["width"] = round(c["width"] * LIMIT_COLUMNS_WIDTH / total, 1)
    return cols


def _limit_rows(c: dict, joints: list[dict]) -> list[dict]:
    rows = []
    for j, jt in enumerate(joints):
        cells, bounds, notes = {}, {}, []
        for lim in shown_limits(joints):
            text, used = _limit_cell(lim, c, jt, j)
            st = "" if used is None else limit_state(used)
            cells[lim.key] = {"text": text, "state": st}
            if lim.bound_header:
                b = jt.get(lim.bound_key)
                bounds[lim.key] = DASH if b is None else _SHOW[lim.bound_show](float(b))
            if st:
                notes.append(_NOTE[st] + lim.name)
        viol = any(n.startswith("VIOLATED") for n in notes)
        rows.append({"joint": wrap_name(jt["name"]), "cells": cells, "bounds": bounds,
                     "status": "; ".join(notes) or "OK", "viol": viol})
    return rows


def focus_index(res: dict) -> int | None:
    """The case the detail sections show: the recommended one, else the shortest found."""
    if res.get("recommended") is not None:
        return res["recommended"]["index"]
    return (res.get("shortest_found") or {}).get("index")


def _summary_view(res: dict, views: list[dict], rec: int | None) -> dict:
    cases = res["cases"]
    joints = res["inputs"]["joints"]
    rel = res["inputs"]["reliability"]
    count = {st: sum(equal_life(c) == st for c in cases)
             for st in ("found", "impossible", "not found")}
    scan = (f"{len(cases)} cases evaluated: equal life found in {count['found']}, impossible in "
            f"{count['impossible']}, not found in {count['not found']}"
            f" ({sum(not c['feasible'] for c in cases)} violate a limit).")
    best = focus_index(res)
    too_long = None
    if rec is None:
        if best is None:
            return {"recommended": None, "shown": None, "scan": scan, "too_long": None}
        sf = res["shortest_found"]
        c = cases[best]
        n_fit = sf.get("samples_within_limit")
        too_long = {
            "case": views[best], "hours": fmt_hours(c["test_hours"]),
            "days": fmt_days(c["calendar_days"]), "limit": fmt_g(sf.get("max_calendar_days")),
            "n": DASH if n_fit is None else fmt_g(n_fit)}
    shown = rec if rec is not None else best
    c, v = cases[shown], views[shown]
    lives = {(float(j["life_h"]), float(j["life_p"])) for j in joints}
    if len(lives) == 1:
        (life, p), = lives
        target = f"{_b_label(p)} = {fmt_g(life)}{NBSP}h"
    else:
        target = "the rated lives of Table 2.1"
    n = int(rel["samples"])
    robots = f"{n} robot" + ("" if n == 1 else "s tested in parallel")
    r = int(rel.get("failures_allowed") or 0)
    if r:
        robots += f" (at most {r} failure{'' if r == 1 else 's'} per joint)"
    conf = fmt_pct(rel["confidence"], 0)
    days = float(c["calendar_days"])
    years = f" (≈{NBSP}{fmt_fixed(days / 365.25, 1)} years)" if days > 365.25 else ""
    # Markup.format escapes every argument; only the <sub> tag is ours.
    verb = ("Run test mode t<sub>f</sub> = {} s ({}) for {} h" if rec is not None else
            "As it is, test mode t<sub>f</sub> = {} s ({}) would need {} h")
    sentence = Markup(
        verb + " ({} cycles, {} days at {} h/day{}) "
        "on {} to demonstrate {} at {} confidence for all {} gearboxes.").format(
        v["t_f"], ", ".join([c["objective"], *_variant_words(c, cases)]),
        v["hours"], v["cycles"], v["days"],
        fmt_g(rel["duty_h_per_day"]), years, robots, target, conf, _count_word(len(joints)))
    tn = c.get("T_n_h") or []
    tn_txt = (DASH if not tn else fmt_hours(tn[0]) + NBSP + "h per gearbox"
              if max(tn) - min(tn) <= 1e-9 * max(tn) else
              f"{fmt_hours(min(tn))}…{fmt_hours(max(tn))}{NBSP}h")
    af = float(c["af_mean"])
    af_note = None if af >= 1 else (
        f"The common AF is {fmt_g(af)} < 1: this test mode loads the gearboxes less than their "
        f"rating does, so the system test takes 1/AF = {fmt_fixed(1 / af, 1)}× the zero-failure "
        "time T_n. Check the rated torque and speed in Table 2.1 (catalogue rated torque is "
        "usually well below the maximum torque; the paper sets them equal), or test more "
        "samples (Section 8).")
    return {
        "recommended": v if rec is not None else None, "shown": v, "too_long": too_long,
        "sentence": sentence, "scan": scan, "af_note": af_note,
        "t_f": v["t_f"], "objective": c["objective"],
        "objective_text": OBJECTIVE_TEXT.get(c["objective"], c["objective"]),
        "af": v["af_mean"], "af_min": v["af_min"], "cv": v["stats"]["optimal"]["cv"],
        "hours": v["hours"], "cycles": v["cycles"], "days": v["days"], "years": years,
        "duty": fmt_g(rel["duty_h_per_day"]), "samples": fmt_g(rel["samples"]),
        "failures_short": "zero failures" if not r else
        f"at most {r} failure{'' if r == 1 else 's'} per joint",
        "failures": "zero failures allowed" if not r else
        f"at most {r} failure{'' if r == 1 else 's'} per joint allowed",
        "sized": _sized_words(joints, rel),
        "confidence": conf, "target": target, "t_n": tn_txt, "governing": v["governing"],
    }


def _sized_words(joints: list[dict], rel: dict) -> str:
    """", beta = 1.2, the conservative end of its range" and prior hours, when they apply."""
    words = ""
    if any(j.get("weibull_beta_range") for j in joints):
        sized = sorted({fmt_g(j.get("beta_sized")) for j in joints})
        words += f", β = {', '.join(sized)}: " + ("the conservative end of its range"
                                                  if rel.get("size_at") == "conservative"
                                                  else "nominal")
    if rel.get("prior_units"):
        words += ", after the hours already run (Section 8)"
    return words


def _dist_version(name: str) -> str:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return DASH


def _provenance_view(res: dict) -> list[tuple[str, str]]:
    p = res.get("provenance") or {}
    rows = [
        ("altplan version", str(p.get("altplan_version") or DASH)),
        ("Git commit", str(p.get("git_commit") or "not recorded")),
    ]
    files = p.get("input_files")
    if files:  # relative to the study's folder
        rows += [(f"{f['role'][:1].upper()}{f['role'][1:]}: {f['path']} (SHA-256)", f["sha256"])
                 for f in files]
    else:  # results.json before input_files
        rows += [("Study file", str(p.get("study_file") or DASH)),
                 ("Study file SHA-256", str(p.get("study_sha256") or DASH)),
                 ("Robot file", str(p.get("robot_file") or DASH)),
                 ("Robot file SHA-256", str(p.get("robot_sha256") or DASH))]
    rows.append(("results.json SHA-256", res["_sha256"]))
    reused = p.get("solves_reused")
    rows.append(("Resumed", "no: every solve ran in this run" if not reused else
                 f"yes: {reused} solves of a stopped run re-used (altplan run --resume)"))
    nice = {"python": "Python", "drake": "Drake", "scipy": "SciPy", "numpy": "NumPy"}
    # not versions: the machine, and whether its numbers are any x86-64-v3 machine's (held)
    plain = {"cpu": "Machine and NumPy SIMD level", "kernels": "Numerical kernels"}
    for k, val in (p.get("versions") or {}).items():
        rows.append((plain.get(str(k)) or f"{nice.get(str(k), str(k))} version", str(val)))
    rows += [
        ("Run date (UTC)", str(p.get("run_date") or DASH)),
        ("Run wall time (load to results.json, as the CLI prints it)",
         DASH if _bad(p.get("wall_s")) else fmt_fixed(p["wall_s"], 1) + NBSP + "s"),
        ("Parallel jobs / host cores", f"{p.get('jobs', DASH)} / {p.get('host_cores', DASH)}"),
        ("Report rendered (UTC)", _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")),
        ("Report renderer", f"altplan.report, Jinja2 {_dist_version('jinja2')}, "
                            f"Matplotlib {_dist_version('matplotlib')}, "
                            f"WeasyPrint {_dist_version('weasyprint')}"),
    ]
    return rows


def build_view(res: dict, outdir: Path) -> dict:
    """All tables as strings and all figures as SVG: the template only lays them out."""
    outdir = Path(outdir)
    _check_csvs_exist(res, outdir)
    joints = res["inputs"]["joints"]
    dof = len(joints)
    cases = res["cases"]
    rec = res["recommended"]["index"] if res["recommended"] is not None else None
    views = [_case_view(i, c, rec, joints, _variant(c, cases)) for i, c in enumerate(cases)]
    objectives = list(dict.fromkeys(c["objective"] for c in cases))
    blocks = [{"objective": o, "objective_text": OBJECTIVE_TEXT.get(o, o),
               "cases": sorted((v for v in views if v["objective"] == o),
                               key=lambda v: float(cases[v["index"]]["t_f_s"]))}
              for o in objectives]
    warnings = []
    limit = float(res["inputs"]["reliability"].get("max_calendar_days") or math.inf)
    allowed = recommendable(cases, limit)
    if (rec is None and allowed) or (rec is not None and rec not in allowed):
        warnings.append(
            "Re-applying the selection rule of docs/results.md (equal life found, least "
            "test hours, ties within 0.5 % to the longer t_f, within the calendar limit) selects "
            + (" or ".join(f"Case {i + 1}" for i in sorted(allowed)) or "no case")
            + ", but results.json recommends "
            + (f"Case {rec + 1}" if rec is not None else "none") + ". Check the run.")

    warnings += [f"the study's inputs: {w}" for w in res["inputs"].get("warnings") or []]
    shown_case = focus_index(res)
    small = None if shown_case is None else strokes.words(cases[shown_case], joints)
    if small:
        warnings.append(f"Case {shown_case + 1}: {small}.")
    focus = focus_index(res)
    figures = {"tradeoff": fig_tradeoff(cases, rec), "convergence": None, "motion": [],
               "ranges": []}
    names = [str(j["name"]) for j in joints]
    for key in sorted({(float(c["t_f_s"]), c.get("control_points") or 0, c.get("start", 0))
                       for c in cases}):
        group = [c for c in cases if (float(c["t_f_s"]), c.get("control_points") or 0,
                                      c.get("start", 0)) == key]
        svg_r = fig_ranges(group, names, new_fig=_new_fig, svg=_svg,
                           rc=lambda: matplotlib.rc_context(_RC), fmt_g=fmt_g)
        if svg_r is not None:
            figures["ranges"].append({"t_f": fmt_tf(key[0]) + NBSP + "s" + _variant(group[0], cases),
                                      "svg": svg_r})
    recheck = None
    if focus is not None:  # the recommended case, else the shortest found (not recommended)
        c = cases[focus]
        op = _csv_path(outdir, c["trajectory_csv"], f"cases[{focus}].trajectory_csv")
        if op is None:
            raise ReportError(f"results.json: cases[{focus}].trajectory_csv is null, but the "
                              f"case the report details needs its trajectory")
        opt = load_trajectory(op, names)
        ip = _csv_path(outdir, c["initial_trajectory_csv"],
                       f"cases[{focus}].initial_trajectory_csv")
        init = load_trajectory(ip, names) if ip is not None else None
        figures["convergence"] = fig_convergence(c)
        for q in ("angle", "speed", "torque"):
            figures["motion"].append({"key": q, "title": _QUANTITIES[q][0],
                                      "svg": fig_motion(q, opt, init, joints)})
        recheck = recheck_case(c, opt, init, joints)
        if not recheck["ok"]:
            warnings.append("The independent re-check of the detailed case against its "
                            "trajectory CSV found a mismatch (Section 7.2).")

    return {
        "study": str(res["study"]), "description": str(res.get("description") or ""),
        "doc_id": res["_sha256"][:12],
        "run_date": str((res.get("provenance") or {}).get("run_date") or DASH),
        "summary": _summary_view(res, views, rec), "warnings": warnings,
        "inputs": inputs_view(res), "dof": dof, "joint_names": [str(j["name"]) for j in joints],
        "af_blocks": blocks, "cases": views, "status_rows": status_rows(cases, fmt_g, fmt_pct, fmt_hours),
        "figures": figures, "recheck": recheck,
        "limit_columns": limit_columns(joints),
        "limits": [{"case": views[i], "rows": _limit_rows(c, joints), "clearance": clearance_row(c)}
                   for i, c in enumerate(cases)],
        "statistics": statistics_view(res),
        "payload": payload_view(res),
        "programs": None if focus is None else cases[focus].get("programs"),
        "strobe": strobe_view(None if focus is None else cases[focus],
                              res["inputs"].get("workcell")),
        "replay": (res.get("motion_html") or {}).get("path"),
        "provenance": _provenance_view(res),
        "recommended_case": views[rec] if rec is not None else None,
        "focus_case": views[focus] if focus is not None else None,
    }


# ------------------------------------------------------------------------------ rendering
