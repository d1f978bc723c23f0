"""``altplan run``: optimize every cycle time in parallel, write results, trajectories and report.

Everything is first written to a staging folder next to OUTDIR and moved in only when the whole
run (results, CSVs, report) has succeeded, so a failed run never leaves half-written output.
Cases that did not converge or violate a limit are kept, flagged, and never recommended.
"""

from __future__ import annotations

import copy
import heapq
import io
import json
import os
import platform
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

import reliability.testplan as tp
from motion.collision import robot_scene
from motion.control_points import AUTO_CONTROL_POINTS, design_auto
from motion.objective import Safeguards
from motion.solver import sample_motion
from motion.ranges import merged, reach_joint, witnessed
from motion.testmode import Design, add_ranges, design, improve_from, range_starts, seeded
from motion.trajectory import SplineMotion

from . import __version__
from . import results as res
from . import search
from .errors import RunError
from .bundle import Bundle, bundle_of, materialise
from .execute import Stopped, stop_signals, workers
from .lock import OutdirLock
from .resume import Partial
from .schema import AUTO
from .search import Point
from .study import (MIN_SAMPLES, Study, StudyError, build_robot, load_study, on_grid,
                    poses_rad, robot_file, sha256)



def zero_failure_hours(study: Study) -> np.ndarray:
    """T_n per joint gearbox, Eq. (7); bad reliability inputs raise one-line errors."""
    g = [j.gearbox for j in study.joints]
    r = study.reliability
    return np.atleast_1d(tp.zero_failure_test_time_h(
        [x.life_h for x in g], [x.life_p for x in g], [x.weibull_beta for x in g],
        r.confidence, r.samples,
        fields={"life_h": "joints[{i}].gearbox.life_h", "p": "joints[{i}].gearbox.life_p",
                "beta": "joints[{i}].gearbox.weibull_beta",
                "confidence": "reliability.confidence", "n": "reliability.samples"}))


def _safeguards(study: Study) -> Safeguards:
    rate = study.per_joint("torque_rate_max_Nm_s")
    return Safeguards(study.per_joint("torque_margin"), None if np.all(np.isinf(rate)) else rate)


# Passes of "shortest from the neighbouring cycle times' optima": paper robot, m = 10, the first
# pass raised 4 of 9 cycle times (e.g. 6 s: 46 -> 59 % of the bound), later ones fewer.
NEIGHBOUR_PASSES = 3
# Bisection rounds of a cycle-time search: [2, 10] s in steps of 2 s reaches 0.25 s in 3.
MAX_REFINE_ROUNDS = 8


def _case(study_path: str, t_f_s: float, control_points: int | None = None, start: int = 0):
    """Study, robot and spline motion of one case, rebuilt in a worker process."""
    study = load_study(study_path)
    q0, qf = poses_rad(study)
    robot = build_robot(study)
    m = control_points if control_points is not None else study.motion.control_points_list()[0]
    motion = SplineMotion(q0, qf, t_f_s, AUTO_CONTROL_POINTS[0] if m == AUTO else m,
                          study.motion.spline_order)
    return study, robot, seeded(robot, motion, start)


def _design(study, robot, motion, objectives: list[str], ranges: bool | None = None,
            auto: bool = False) -> Design:
    """One case's design; ``auto``: the tool chooses m (:func:`design_auto`)."""
    if auto:
        return design_auto(robot, motion, objectives, zero_failure_hours(study),
                           _safeguards(study), study.motion.dt_s, ranges=ranges)[0]
    return design(robot, motion, objectives, zero_failure_hours(study), _safeguards(study),
                  study.motion.dt_s, ranges=ranges)


def _kept(motion: SplineMotion, d: Design) -> SplineMotion:
    """The motion of design ``d``: the case's, or the m the tool chose for it."""
    return motion.with_control_points(d.m) if d.m else motion


def _worker(study_path: str, t_f_s: float, objectives: list[str],
            control_points: int | None = None, ranges: bool = False) -> Design:
    """One cycle time's design from a study file (the benchmarks' entry point)."""
    study, robot, motion = _case(study_path, t_f_s, control_points)
    auto = (control_points or study.motion.control_points_list()[0]) == AUTO
    return _design(study, robot, motion, objectives, True if ranges else None, auto)


def _task(bundle: Bundle, p: Point, objectives: list[str], ranges: bool | None, starts=()):
    """One case's design on any worker: the study is loaded from the task's own files; then
    ``shortest`` is tried from ``starts`` too (a searched cycle time: its neighbours' optima).
    Returns the design and its 1 ms CSVs as bytes (formatted here, in parallel, so that the
    driver takes no CPU from the workers, which may also be remote)."""
    study, robot, motion = _case(str(materialise(bundle)), p.t_f_s, p.m, p.start)
    d = _design(study, robot, motion, objectives, ranges, p.m == AUTO)
    kept = _kept(motion, d)
    if starts:
        improve_from(robot, kept, zero_failure_hours(study), _safeguards(study),
                     study.motion.dt_s, d, [(name, _as(kept, x)) for name, x in starts])
    files = _csv_files(robot, kept, d, objectives)
    files["initial"] = _csv_bytes(robot, motion, motion.initial_x())  # the case's first m
    return d, files


def _neighbour_task(bundle: Bundle, p: Point, d: Design, starts: list):
    """A later pass of one case: ``shortest`` from the neighbouring cycle times' optima."""
    study, robot, motion = _case(str(materialise(bundle)), p.t_f_s, p.m, p.start)
    motion = _kept(motion, d)
    starts = [(name, _as(motion, x)) for name, x in starts]
    changed = improve_from(robot, motion, zero_failure_hours(study), _safeguards(study),
                           study.motion.dt_s, d, starts)
    return d, changed, (_csv_files(robot, motion, d, ("shortest",)) if changed else {})


def _reach_task(bundle: Bundle, p: Point, d: Design, j: int, sense: float, base):
    """One joint's maximum or minimum for the bound of a searched series' best case, from the
    design's modes; ``base``: the ranges so far (None: the maxima, which go first)."""
    study, robot, motion = _case(str(materialise(bundle)), p.t_f_s, p.m, p.start)
    motion = _kept(motion, d)
    starts = range_starts(motion, d)
    ranges = copy.deepcopy(base) if base is not None else witnessed(
        robot, motion, _safeguards(study), starts)
    reach_joint(robot, motion, zero_failure_hours(study), _safeguards(study), study.motion.dt_s,
                j, sense, starts, ranges, af_initial=d.cases[next(iter(d.cases))].af_initial)
    return ranges, {}


def _bound_task(bundle: Bundle, p: Point, d: Design, ranges):
    """The joints' ranges (the bound) of a searched series' best case, and max-min routes
    from the motions that maximise each joint (:func:`motion.testmode.add_ranges`)."""
    study, robot, motion = _case(str(materialise(bundle)), p.t_f_s, p.m, p.start)
    motion = _kept(motion, d)
    changed = add_ranges(robot, motion, zero_failure_hours(study), _safeguards(study),
                         study.motion.dt_s, d, ranges=ranges)
    return d, changed, (_csv_files(robot, motion, d, ("shortest",)) if changed else {})


def _as(motion: SplineMotion, x):
    """Free control points ``x`` of another case (e.g. a neighbouring cycle time) as a start
    of ``motion``: as they are when the m is the same, else carried over (an auto-m series'
    cases may have chosen different m)."""
    x = np.asarray(x, float)
    if x.size == motion.n * motion.n_free:
        return x
    return motion.carry(motion.with_control_points(x.size // motion.n + 4), x)


def _csv_files(robot, motion: SplineMotion, d: Design, names) -> dict[str, bytes]:
    """``{what: CSV bytes}``; the driver names the files (:class:`_Names`)."""
    return {name: _csv_bytes(robot, motion, motion.initial_x() if name == "initial"
                             else d.cases[name].x) for name in names}


class _Names:
    """Public trajectory file names: ``tf_2_shortest.csv``, with ``_m15`` when the study has
    several control-point counts and ``_start1`` when it has several starts."""

    def __init__(self, spec):
        self.m, self.starts = len(spec.control_points_list()) > 1, spec.starts > 1

    def __call__(self, p: Point, what: str) -> str:
        return (f"tf_{p.t_f_s:g}" + (f"_m{p.m}" if self.m else "")
                + (f"_start{p.start}" if self.starts else "") + f"_{what}.csv")


def _csv_bytes(robot, motion: SplineMotion, x) -> bytes:
    s, tau = sample_motion(robot, motion, x, 1e-3)
    n = robot.dof
    header = ",".join(["t_s"] + [f"q{i}_rad" for i in range(1, n + 1)]
                      + [f"qd{i}_rad_s" for i in range(1, n + 1)]
                      + [f"qdd{i}_rad_s2" for i in range(1, n + 1)]
                      + [f"tau{i}_Nm" for i in range(1, n + 1)])
    data = np.column_stack([s.t_s, s.q_rad.T, s.qd_rad_s.T, s.qdd_rad_s2.T, tau.T])
    buf = io.BytesIO()
    np.savetxt(buf, data, delimiter=",", header=header, comments="", fmt="%.10g")
    return buf.getvalue()


def _git_commit() -> str | None:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=5)
        return out.stdout.strip() or None if out.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None


def _versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    def v(name):
        try:
            return version(name)
        except PackageNotFoundError:
            return "unknown"

    return {"python": platform.python_version(),
            **{name: v(name) for name in ("numpy", "scipy", "drake", "weasyprint")}}


def _payload(robot) -> dict | None:
    """The payload the model really contains, as welded into Drake and merged into the RNEA."""
    p = robot.payload
    if p is None:
        return None
    parent = p.parent + 1 if isinstance(p.parent, int) else p.parent  # link numbers from 1
    M = np.asarray(p.M, float)
    return {"parent_link": parent, "p_m": M[:3, 3].tolist(), "R": M[:3, :3].tolist(),
            "mass_kg": p.body.mass_kg, "com_m": list(p.body.com_m),
            "inertia_kgm2": [list(r) for r in p.body.inertia_cog_kgm2]}


def _inputs(study: Study, robot, objectives: list[str], cycle_times: list[float],
            searched: bool) -> dict:
    joints = []
    margin, rate = study.per_joint("torque_margin"), study.per_joint("torque_rate_max_Nm_s")
    sources = study.origin.limit_sources
    for i, (j, rj) in enumerate(zip(study.joints, robot.joints)):
        g = j.gearbox
        joints.append({"name": j.name, "q_min_deg": j.q_min_deg, "q_max_deg": j.q_max_deg,
                       "qd_max_rpm": j.qd_max_rpm,
                       "tau_max_Nm": rj.tau_max_Nm,  # the cap every ratio refers to
                       "tau_max_robot_Nm": j.tau_max_Nm, "limit_sources": sources.get(j.name, {}),
                       "tau_rate_Nm": g.rated_torque_Nm, "speed_rate_rpm": g.rated_speed_rpm,
                       "alpha": g.alpha, "gearbox": g.type, "gearbox_source": g.source,
                       "peak_torque_Nm": g.peak_torque_Nm,
                       "momentary_torque_Nm": g.momentary_torque_Nm,
                       "avg_torque_max_Nm": g.avg_torque_max_Nm,
                       "avg_speed_max_rpm": g.avg_speed_max_rpm, "life_h": g.life_h,
                       "life_p": g.life_p, "weibull_beta": g.weibull_beta,
                       "torque_margin": float(margin[i]),
                       "torque_rate_max_Nm_s": None if np.isinf(rate[i]) else float(rate[i]),
                       "start_deg": j.start_deg, "end_deg": j.end_deg})
    m = study.motion
    o = study.origin
    return {
        "robot": {"name": robot.name, "source": robot.source, "dof": robot.dof,
                  "payload": _payload(robot), "total_mass_kg": robot.chain.total_mass_kg,
                  "robot_file": None if o.robot_path is None else o.shown(o.robot_path),
                  "urdf": None if o.urdf_path is None else o.shown(o.urdf_path),
                  "locked_joints": dict(getattr(study.robot, "locked_joints", {}) or {}),
                  "model_notes": list(robot.model_notes)},
        "joints": joints, "reliability": study.reliability.model_dump(),
        "workcell": _workcell(study, robot),
        "motion": {"control_points": m.control_points_list(), "spline_order": m.spline_order,
                   "dt_s": m.dt_s, "cycle_times_s": cycle_times, "starts": m.starts,
                   "cycle_time_search": None if not searched else {
                       "min_s": m.cycle_times_s.min_s, "max_s": m.cycle_times_s.max_s,
                       "resolution_s": search.resolution_s(m),
                       "coarse_points": search.COARSE_POINTS,
                       "method": "coarse grid, then bisection of the gaps next to each "
                                 "series' best cycle time; the joints' ranges (bound) at each "
                                 "series' best"},
                   "objectives": objectives,
                   "objective_descriptions": {
                       "equalize": "the paper's: minimise log(AM/GM) of the joints' AFs plus a "
                                   "torque-overrun penalty (Eqs. 16, 28, 36), equal AFs imposed",
                       "shortest": "maximise the common AF (shortest test) with equal "
                                   "accelerated test times for all joints and hard torque "
                                   "limits"}},
        "assumptions": [dict(a) if isinstance(a, dict) else a.model_dump()
                        for a in (*o.robot_assumptions, *study.assumptions)],
    }


def _workcell(study: Study, robot) -> dict:
    """What the clearance check covers; ``checked`` False says why nothing is."""
    w, o = study.workcell, study.origin
    out = {"floor_z_m": w.floor_z_m, "clearance_m": w.clearance_m,
           "boxes": [{"name": n, **b.model_dump(exclude={"name"})}
                     for n, b in zip(w.box_names(), w.boxes)],
           "srdf": None if o.srdf_path is None else o.shown(o.srdf_path)}
    scene = robot_scene(robot)
    if scene is None:
        out.update(checked=False, why="the robot has no collision geometry (a screw table, or a "
                   "URDF without <collision> and no payload shape): clearance is not checked")
        return out
    g = robot.geometry
    out.update(checked=True, pairs_checked=scene.n_pairs, pairs=scene.names,
               ignored=[{"pair": [a, b], "why": why} for a, b, why in g.ignored],
               payload_shape=None if g.payload is None else (
                   {"box_m": list(g.payload.box_m)} if g.payload.box_m is not None
                   else {"sphere_m": g.payload.sphere_m}))
    return out


def _bar(total: int):
    """A progress bar with ETA over the run's cases on a terminal; nothing otherwise (the
    per-case lines are the log)."""
    from tqdm import tqdm
    return tqdm(total=total, file=sys.stderr, unit="case", disable=not sys.stderr.isatty(),
                leave=False, dynamic_ncols=True)


def _progress(done: int, total: int, record: dict, note: str = "", bar=None,
              variants: bool = False) -> None:
    """One line per finished case: its status, and a common AF only where life is equal;
    with ``variants`` (several m or starts) its m and start too."""
    r = record
    where = f"t_f = {r['t_f_s']:g} s" + (f" m = {r['control_points']}" if variants else "") + (
        f" start {r['start']}" if variants and r["start"] else "")
    same_tn = max(r["T_n_h"]) - min(r["T_n_h"]) <= 1e-9 * max(r["T_n_h"])
    what = (f"AF mean {r['af_mean']:.4g} (not equal, T_accel CV {100 * r['T_accel_cv']:.3g} %)"
            if r["equal_life"] != res.FOUND else f"common AF {r['af_mean']:.4g}" if same_tn else
            f"equal T_accel {max(r['T_accel_h']):.6g} h (AF {min(r['af_optimal']):.4g}-"
            f"{max(r['af_optimal']):.4g}, unequal T_n)")
    if r["bound"] and r["bound_fraction"] is not None:
        what += f", {100 * r['bound_fraction']:.0f} % of the bound ({r['bound']['joint']})"
    line = (f"[{done}/{total}] {where} {r['objective']:<8} "
            f"{r['equal_life'].upper()}: {r['iterations']} it, {what}, {r['wall_s']:.1f} s"
            + (f" ({note})" if note else ""))
    if bar is not None and not bar.disable:
        bar.total = max(bar.total, total)  # a search adds cases as it goes
        bar.write(line, file=sys.stderr)
        bar.update(1)
    else:
        print(line, file=sys.stderr, flush=True)


def run_study(study_path, outdir, *, objective=None, cycle_times=None, jobs=None,
              pdf: bool = True, ranges: bool = False, resume: bool = False,
              scheduler: str | None = None) -> int:
    t_start = time.perf_counter()
    study_path = str(study_path)
    study = load_study(study_path)
    robot = build_robot(study, study_path)
    zero_failure_hours(study)  # validates the reliability inputs before any work starts
    objectives = (list(study.motion.objectives) if objective is None else
                  ["equalize", "shortest"] if objective == "both" else [objective])
    objectives = list(dict.fromkeys(objectives))
    if cycle_times:
        _check_grid(sorted(cycle_times), study.motion.dt_s)
    # a list given on the command line replaces the study's list or search
    times = sorted({round(float(t), 9) for t in cycle_times}) if cycle_times else None
    if Path(outdir).exists() and not Path(outdir).is_dir():
        raise StudyError(f"-o/--outdir: {str(outdir)!r} exists and is not a directory")
    jobs = jobs or os.cpu_count() or 1
    outdir = Path(outdir)
    outdir.parent.mkdir(parents=True, exist_ok=True)
    manifest = _manifest(study, study_path, objectives, times, ranges)
    stage = partial = None
    with OutdirLock(outdir), stop_signals():
        try:
            partial = Partial(outdir, manifest, resume)
            stage = Path(tempfile.mkdtemp(prefix=f".{outdir.name}.", dir=outdir.parent))
            stage.chmod(0o755)  # it becomes OUTDIR
            return _run(study, study_path, robot, outdir, stage, partial, objectives, times,
                        jobs, pdf, ranges, t_start, scheduler)
        except Stopped as stop:
            if partial is None:  # stopped before anything was kept
                print(f"altplan: stopped by {stop}; nothing was written", file=sys.stderr)
                return 128 + stop.signum
            kept = len(list(partial.path.glob("*.pkl")))
            print(f"altplan: stopped by {stop}: every worker ended, {outdir} untouched, {kept} "
                  f"finished solves kept in {partial.path}; resume with: {resume_command()}",
                  file=sys.stderr)
            return 128 + stop.signum
        except Exception:  # a failed run leaves nothing behind (bad input, a worker error)
            if partial is not None and not resume:
                partial.remove()
            raise
        finally:
            if stage is not None:
                shutil.rmtree(stage, ignore_errors=True)


def resume_command(argv: list[str] | None = None) -> str:
    """The command line of this run, as typed, with ``--resume``: what resumes it."""
    argv = list(sys.argv if argv is None else argv)
    prog = argv[0] if argv and Path(argv[0]).name == "altplan" else "altplan"
    if argv and Path(argv[0]).name in ("cli.py", "__main__.py"):
        prog = f"{sys.executable} -m altplan.cli"
    args = argv[1:] + ([] if "--resume" in argv else ["--resume"])
    return " ".join([prog] + [shlex.quote(a) for a in args])


def _manifest(study: Study, study_path: str, objectives, times, ranges) -> dict:
    """What a run is, for --resume: every input file by hash, the options, the code."""
    o = study.origin
    files = {"study file": study_path, "robot file": o.robot_path, "URDF": o.urdf_path,
             "SRDF": o.srdf_path}
    out = {f"{k} sha256": sha256(v) for k, v in files.items() if v is not None}
    m = study.motion
    out.update({"objectives": objectives, "cycle times": times or (
                    m.cycle_times_s.model_dump() if m.searched else m.cycle_times_s),
                "control points": m.control_points_list(), "starts": m.starts,
                "ranges": bool(ranges),
                "altplan version": __version__, "git commit": _git_commit()})
    return out


def _keep_csvs(files: dict[str, bytes], folder: Path) -> None:
    """A result's CSVs, made by its worker (which may be remote), kept by the driver."""
    folder.mkdir(parents=True, exist_ok=True)
    for what, data in files.items():
        (folder / f"{what}.csv").write_bytes(data)


def _run(study, study_path, robot, outdir, stage, partial, objectives, times, jobs, pdf, ranges,
         t_start, scheduler) -> int:
    (stage / "trajectories").mkdir()
    spec = study.motion
    searched = spec.searched and not times
    first = search.first_points(spec, times)
    # a search finds the bound only where it matters (each series' best case): the ranges are
    # 75 % of a design's time (paper robot, m = 20, t_f = 2 s: 233 of 302 s)
    run = _Driver(study, objectives, partial, bundle_of(study, study_path), searched, ranges)
    with run.bar, workers(min(jobs, len(first)), scheduler) as pool:
        run.pool = pool
        run.run(first)
    names = _Names(spec)
    cases = []
    for p in sorted(run.designs):
        for what in ("initial", *objectives):
            shutil.copyfile(partial.path / "csv" / run.csv_from[p][what] / f"{what}.csv",
                            stage / "trajectories" / names(p, what))
        cases += [res.case_record(name, run.designs[p], study,
                                  f"trajectories/{names(p, name)}",
                                  f"trajectories/{names(p, 'initial')}", p)
                  for name in objectives]
    cases.sort(key=lambda c: (c["t_f_s"], c["control_points"], c["start"]))
    times_done = sorted({p.t_f_s for p in run.designs})
    limit_days = study.reliability.max_calendar_days
    best, rec = res.shortest_found(cases), res.recommend(cases, limit_days)
    doc = {"study": study.name, "description": study.description,
           "provenance": {"altplan_version": __version__, "git_commit": _git_commit(),
                          "study_file": study_path, "study_sha256": sha256(study_path),
                          "robot_file": str(robot_file(study)),
                          "robot_sha256": sha256(robot_file(study)),
                          # the robot file (gearboxes, limits) when the model is a URDF
                          "robot_yaml_file": None if study.origin.robot_path is None
                          else str(study.origin.robot_path),
                          "robot_yaml_sha256": None if study.origin.robot_path is None
                          else sha256(study.origin.robot_path),
                          "versions": _versions(),
                          "run_date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                          "wall_s": None, "jobs": jobs, "host_cores": os.cpu_count()},
           "inputs": _inputs(study, robot, objectives, times_done, searched),
           "recommended": None if rec is None else
           {"t_f_s": cases[rec]["t_f_s"], "objective": cases[rec]["objective"], "index": rec},
           "shortest_found": None if best is None else
           {"t_f_s": cases[best]["t_f_s"], "objective": cases[best]["objective"],
            "index": best, "calendar_days": cases[best]["calendar_days"],
            "max_calendar_days": limit_days,
            "samples_within_limit": res.sample_size_within(cases[best], study, limit_days)},
           "sample_size_tradeoff": [] if best is None else _tradeoff(study, cases[best]),
           "cases": cases}
    # the one wall time of the run: everything up to the report (which shows it)
    wall = round(time.perf_counter() - t_start, 1)
    doc["provenance"]["wall_s"] = wall
    doc["provenance"]["solves_reused"] = partial.reused
    (stage / "results.json").write_text(json.dumps(doc, indent=1))
    from .report import write_report
    write_report(stage, pdf=pdf)
    _publish(stage, outdir)
    partial.remove()
    bad = [c for c in cases if c["equal_life"] != res.FOUND]
    for c in bad:
        print(f"altplan: t_f = {c['t_f_s']:g} s{_m_of(c, cases)} {c['objective']}: "
              f"{c['equal_life'].upper()}: "
              f"{c['status_reason']}" + (f"; try: {'; '.join(c['advice'])}" if c["advice"] else ""),
              file=sys.stderr)
    if best is None:
        summary = "no equal-life test mode was found: no test can be recommended"
    else:
        b = cases[best]
        summary = (f"t_f = {b['t_f_s']:g} s{_m_of(b, cases)} {b['objective']}, "
                   f"{b['test_hours']:.1f} test hours "
                   f"({b['calendar_days']:.0f} days), {b['cycles']} cycles")
        summary = ("recommended: " + summary if rec is not None else
                   f"shortest plan found: {summary}, longer than reliability.max_calendar_days = "
                   f"{limit_days:g}: not recommended as it is; "
                   + (f"{doc['shortest_found']['samples_within_limit']} robots tested in "
                      "parallel bring it inside" if doc["shortest_found"]["samples_within_limit"]
                      else "no sample size brings it inside"))
    print(f"altplan: {summary}; wrote {outdir}/ in {wall:.1f} s (run wall time)", file=sys.stderr)
    return 1 if bad else 0


def _m_of(c: dict, cases: list[dict]) -> str:
    """", m = 15" (and the start) when the run has several; else nothing."""
    out = f", m = {c['control_points']}" if len({x["control_points"] for x in cases}) > 1 else ""
    return out + (f", start {c['start']}" if len({x["start"] for x in cases}) > 1 else "")


def _result(fut, p: Point):
    try:
        return fut.result()
    except Exception as exc:  # one failed case stops the run at once, no traceback
        first = (str(exc).strip().splitlines() or [""])[0]
        raise RunError(f"t_f = {p.t_f_s:g} s, m = {p.m}: {type(exc).__name__}: {first}") from None


class _Driver:
    """The run's state on the driver: one design per case (:class:`Point`), which partial
    folder holds each of its CSVs, the progress; every result is kept the moment it arrives.

    Each series (one m and one start) goes through its phases on its own -- designs, passes from
    the neighbouring cycle times' optima, bisection rounds, the bound at its best case -- so no
    worker waits for another series to finish a phase. A series' decisions depend only on its
    own results, so the cases are the same for any number of workers and completion order.
    """

    def __init__(self, study, objectives, partial, bundle, searched: bool, ranges: bool):
        self.study, self.objectives, self.partial, self.bundle = study, objectives, partial, bundle
        self.searched, self.ranges = searched, bool(ranges)
        spec = study.motion
        self.variants = len(spec.control_points_list()) > 1 or spec.starts > 1
        self.designs: dict[Point, Design] = {}
        self.csv_from: dict[Point, dict[str, str]] = {}
        self.done = self.total = 0
        self.bar = _bar(0)
        self.pool = None
        self.running: dict = {}  # future -> (series, key, point)
        self.ready: list = []  # heap of jobs waiting for a free worker, most costly first
        self.seq = 0
        self.phase: dict[tuple, dict] = {}  # series -> {"name", "pending", "results", "npass"}
        self.rounds: dict[tuple, int] = {}  # series -> bisection rounds so far

    def run(self, first: list[Point]) -> None:
        for series in sorted({p.series for p in first}):
            self._designs(series, [p for p in first if p.series == series], "designs")
        while self.running or self.ready:
            # Only as many tasks as workers are handed out, the most costly first (more
            # control points, longer t_f): the series of m = 20 is the run's critical path.
            while self.ready and len(self.running) < self.pool.slots:
                *_, series, key, p, task, args = heapq.heappop(self.ready)
                self.running[self.pool.submit(task, self.bundle, p, *args)] = (series, key, p)
            for fut in sorted(self.pool.wait_any(self.running), key=lambda f: self.running[f][1]):
                series, key, p = self.running.pop(fut)
                self._arrived(series, key, p, _result(fut, p), fresh=True)

    # -- jobs: submitted, or taken from the partial folder of a stopped run
    def _jobs(self, series, name: str, jobs: list, npass: int = 0, **extra) -> bool:
        """Start phase ``name`` of ``series`` with ``jobs`` [(key, point, task, args)]; jobs
        a stopped run kept are taken as they are (the phase may end inside this call)."""
        self.phase[series] = {"name": name, "pending": {k for k, *_ in jobs}, "results": {},
                              "npass": npass, **extra}
        for key, p, task, args in jobs:
            kept = self.partial.get(key)
            if kept is not None:
                self._arrived(series, key, p, kept, fresh=False)
            else:
                self.seq += 1
                heapq.heappush(self.ready, (-p.m, -p.t_f_s, self.seq, series, key, p, task, args))
        return bool(jobs)

    def _arrived(self, series, key: str, p: Point, result, fresh: bool) -> None:
        ph = self.phase[series]
        if fresh:
            *value, files = result
            _keep_csvs(files, self.partial.path / "csv" / key)
            value = value[0] if len(value) == 1 else tuple(value)
            self.partial.put(key, value)  # after its CSVs: the file says it is complete
        else:
            value = result
        ph["pending"].discard(key)
        ph["results"][key] = (p, value)
        if ph["name"] in ("designs", "refine"):
            self._keep(p, value, key, "" if fresh else "kept")
        if not ph["pending"]:
            self._next(series)

    # -- the phases of one series: designs -> neighbour passes -> (search: refine rounds ->
    # the bound at the best case) -> done
    def _designs(self, series, points: list[Point], name: str) -> None:
        self.total += len(points) * len(self.objectives)
        ranges = self.ranges if self.searched else (True if self.ranges else None)
        jobs = [(p.key(), p, _task, (self.objectives, ranges,
                                     self._neighbour_starts(p) if name == "refine" else []))
                for p in sorted(points, key=lambda p: (-p.t_f_s, p))]  # longest first
        self._jobs(series, name, jobs)

    def _next(self, series) -> None:
        ph = self.phase[series]
        if ph["name"] == "designs":
            self._neighbours(series, {q for q, _ in ph["results"].values()}, 0)
        elif ph["name"] == "neighbours":
            self._neighbours(series, self._apply(ph), ph["npass"] + 1)
        elif ph["name"] == "refine":
            self._refine(series)
        elif ph["name"] == "reachmax":
            self._reach(series, merged(None, self._values(ph)), -1.0)
        elif ph["name"] == "reachmin":
            base = ph["base"]
            ranges = merged(base, self._values(ph))
            best = ph["best"]
            self._jobs(series, "bound", [(f"bound_{best.key()}", best, _bound_task,
                                          (self.designs[best], ranges))])
        elif ph["name"] == "bound":
            self._apply(ph)
            self.phase[series] = {"name": "done", "pending": set()}

    def _neighbours(self, series, changed: set, npass: int) -> None:
        """Pass ``npass``: ``shortest`` of each case from the optima of its neighbours that
        changed in the previous pass (all of them in the first)."""
        if "shortest" in self.objectives and changed and npass < NEIGHBOUR_PASSES:
            jobs = [(f"pass{npass}_{p.key()}", p, _neighbour_task, (self.designs[p], starts))
                    for p in self._points(series)
                    if (starts := self._neighbour_starts(p, changed))]
            if self._jobs(series, "neighbours", jobs, npass):
                return
        self._refine(series)

    def _refine(self, series) -> None:
        """A searched series: the next bisection round, or else the bound at its best case."""
        if self.searched:
            levels = {p.t_f_s: self.level(p) for p in self._points(series)}
            new = [Point(*series, t) for t in search.refine(
                levels, search.resolution_s(self.study.motion), self.study.motion.dt_s)]
            self.rounds[series] = self.rounds.get(series, 0) + 1
            if new and self.rounds[series] <= MAX_REFINE_ROUNDS:
                return self._designs(series, new, "refine")
            t_best = search.best(levels)
            best = None if t_best is None else Point(*series, t_best)
            if best is not None and self.designs[best].ranges is None:
                return self._reach(series, None, 1.0, best)
        self.phase[series] = {"name": "done", "pending": set()}

    def _reach(self, series, base, sense: float, best: Point | None = None) -> None:
        """The bound at the series' best case, one task per joint: every maximum, then (from
        their merged ranges) every minimum; then the max-min routes (``bound``)."""
        best = best or self.phase[series]["best"]
        word = "max" if sense > 0 else "min"
        jobs = [(f"reach{word}{j}_{best.key()}", best, _reach_task,
                 (self.designs[best], j, sense, base)) for j in range(len(self.study.joints))]
        self._jobs(series, f"reach{word}", jobs, best=best, base=base)

    def _apply(self, ph) -> set:
        """A pass's results, in t order whatever order they finished in; the improved cases."""
        improved = set()
        label = "bound" if ph["name"] == "bound" else "neighbours"
        for key, (p, (d, was_changed)) in sorted(ph["results"].items(), key=lambda kv: kv[1][0]):
            self.designs[p] = d
            if was_changed:
                improved.add(p)
                self.csv_from[p]["shortest"] = key
            if was_changed or label == "bound":
                r = self._record(p)
                where = f" m = {p.m}" + (f" start {p.start}" if p.start else "")
                print(f"[{label}] t_f = {p.t_f_s:g} s{where if self.variants else ''} shortest "
                      f"{'improved' if was_changed else 'unchanged'}: common level AF "
                      f"{min(r['af_optimal']):.4g}" + (
                          f", {100 * r['bound_fraction']:.0f} % of the bound"
                          if r["bound_fraction"] is not None else ""),
                      file=sys.stderr, flush=True)
        return improved

    # -- helpers
    @staticmethod
    def _values(ph) -> list:
        """A phase's results in the order of their keys, whatever order they finished in."""
        return [v for _, (_, v) in sorted(ph["results"].items())]

    def _points(self, series) -> list[Point]:
        return sorted((q for q in self.designs if q.series == series), key=lambda q: q.t_f_s)

    def _record(self, p: Point, name: str = "shortest") -> dict:
        return res.case_record(name, self.designs[p], self.study, "", "", p)

    def level(self, p: Point) -> float | None:
        """The case's largest common level of equal life (1 / longest T_accel), if found."""
        found = [r for r in (self._record(p, n) for n in self.objectives)
                 if r["equal_life"] == res.FOUND]
        return max((1.0 / max(r["T_accel_h"]) for r in found), default=None)

    def _keep(self, p: Point, d: Design, key: str, note: str = "") -> None:
        self.designs[p] = d
        self.csv_from[p] = {what: key for what in ("initial", *self.objectives)}
        for name in self.objectives:
            self.done += 1
            _progress(self.done, self.total, self._record(p, name), note, self.bar,
                      self.variants)

    def _neighbour_starts(self, p: Point, among: set | None = None) -> list:
        """The ``shortest`` optima of the cycle times next to ``p`` in its series (designed
        ones; only those in ``among`` if given)."""
        if "shortest" not in self.objectives:
            return []
        series = [q for q in self._points(p.series) if q != p]
        lower = [q for q in series if q.t_f_s < p.t_f_s][-1:]
        upper = [q for q in series if q.t_f_s > p.t_f_s][:1]
        return [(f"the shortest optimum of the neighbouring cycle time {q.t_f_s:g} s",
                 self.designs[q].cases["shortest"].x) for q in lower + upper
                if (among is None or q in among) and self.designs[q].cases["shortest"].feasible]


def _check_grid(times: list[float], dt_s: float) -> None:
    for t in times:
        if not on_grid(t, dt_s):
            raise StudyError(f"--cycle-times: {t:g} s must be a multiple of the study's dt_s = "
                             f"{dt_s:g} s with at least {MIN_SAMPLES} samples")


def _tradeoff(study: Study, case: dict) -> list[dict]:
    g = [j.gearbox for j in study.joints]
    rows = tp.sample_size_tradeoff([x.life_h for x in g], [x.life_p for x in g],
                                   [x.weibull_beta for x in g], study.reliability.confidence,
                                   case["af_optimal"], case["t_f_s"],
                                   study.reliability.duty_h_per_day, n_max=10)
    return [r.to_dict() for r in rows]


def _publish(stage: Path, outdir: Path) -> None:
    """Replace OUTDIR by the staged folder with two renames in one directory (same filesystem)."""
    backup = None
    if outdir.exists():
        backup = Path(tempfile.mkdtemp(prefix=f".{outdir.name}.old.", dir=outdir.parent))
        os.replace(outdir, backup / "previous")
    os.replace(stage, outdir)
    if backup is not None:
        shutil.rmtree(backup, ignore_errors=True)
