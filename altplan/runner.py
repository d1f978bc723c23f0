"""``altplan run``: optimize every cycle time in parallel, write results, trajectories and report.

Everything is first written to a staging folder next to OUTDIR and moved in only when the whole
run (results, CSVs, report) has succeeded, so a failed run never leaves half-written output.
Cases that did not converge or violate a limit are kept, flagged, and never recommended.
"""

from __future__ import annotations

import io
import json
import os
import platform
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
from motion.objective import Safeguards
from motion.solver import sample_motion
from motion.testmode import Design, design, improve_from
from motion.trajectory import SplineMotion

from . import __version__
from . import results as res
from .errors import RunError
from .bundle import Bundle, bundle_of, materialise
from .execute import Stopped, stop_signals, workers
from .resume import Partial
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


def _case(study_path: str, t_f_s: float, control_points: int | None = None):
    """Study, robot and spline motion of one cycle time, rebuilt in a worker process."""
    study = load_study(study_path)
    q0, qf = poses_rad(study)
    motion = SplineMotion(q0, qf, t_f_s, control_points or study.motion.control_points,
                          study.motion.spline_order)
    return study, build_robot(study), motion


def _design(study, robot, motion, objectives: list[str], ranges: bool = False) -> Design:
    return design(robot, motion, objectives, zero_failure_hours(study), _safeguards(study),
                  study.motion.dt_s, ranges=ranges)


def _worker(study_path: str, t_f_s: float, objectives: list[str],
            control_points: int | None = None, ranges: bool = False) -> Design:
    """One cycle time's design from a study file (the benchmarks' entry point)."""
    study, robot, motion = _case(study_path, t_f_s, control_points)
    return _design(study, robot, motion, objectives, ranges)


def _task(bundle: Bundle, t_f_s: float, objectives: list[str], ranges: bool):
    """One cycle time's design on any worker: the study is loaded from the task's own files.
    Returns the design and its 1 ms CSVs as bytes (formatted here, in parallel, so that the
    driver takes no CPU from the workers, which may also be remote)."""
    study, robot, motion = _case(str(materialise(bundle)), t_f_s)
    d = _design(study, robot, motion, objectives, ranges)
    return d, _csv_files(robot, motion, d, ("initial", *objectives))


def _neighbour_task(bundle: Bundle, t_f_s: float, d: Design, starts: list):
    """Second pass of one cycle time: ``shortest`` from the neighbouring cycle times' optima."""
    study, robot, motion = _case(str(materialise(bundle)), t_f_s)
    changed = improve_from(robot, motion, zero_failure_hours(study), _safeguards(study),
                           study.motion.dt_s, d, starts)
    return d, changed, (_csv_files(robot, motion, d, ("shortest",)) if changed else {})


def _csv_files(robot, motion: SplineMotion, d: Design, names) -> dict[str, bytes]:
    return {_csv_name(motion.t_f_s, name): _csv_bytes(robot, motion, motion.initial_x() if
                                                      name == "initial" else d.cases[name].x)
            for name in names}


def _csv_name(t_f_s: float, what: str) -> str:
    return f"tf_{t_f_s:g}_{what}.csv"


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


def _inputs(study: Study, robot, objectives: list[str], cycle_times: list[float]) -> dict:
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
        "motion": {"control_points": m.control_points, "spline_order": m.spline_order,
                   "dt_s": m.dt_s, "cycle_times_s": cycle_times, "objectives": objectives,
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


def _progress(done: int, total: int, record: dict, note: str = "", bar=None) -> None:
    """One line per finished case: its status, and a common AF only where life is equal."""
    r = record
    same_tn = max(r["T_n_h"]) - min(r["T_n_h"]) <= 1e-9 * max(r["T_n_h"])
    what = (f"AF mean {r['af_mean']:.4g} (not equal, T_accel CV {100 * r['T_accel_cv']:.3g} %)"
            if r["equal_life"] != res.FOUND else f"common AF {r['af_mean']:.4g}" if same_tn else
            f"equal T_accel {max(r['T_accel_h']):.6g} h (AF {min(r['af_optimal']):.4g}-"
            f"{max(r['af_optimal']):.4g}, unequal T_n)")
    if r["bound"] and r["bound_fraction"] is not None:
        what += f", {100 * r['bound_fraction']:.0f} % of the bound ({r['bound']['joint']})"
    line = (f"[{done}/{total}] t_f = {r['t_f_s']:g} s {r['objective']:<8} "
            f"{r['equal_life'].upper()}: {r['iterations']} it, {what}, {r['wall_s']:.1f} s"
            + (f" ({note})" if note else ""))
    if bar is not None and not bar.disable:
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
    times = sorted({round(float(t), 9) for t in (cycle_times or study.motion.cycle_times_s)})
    objectives = list(dict.fromkeys(objectives))
    if cycle_times:
        _check_grid(times, study.motion.dt_s)
    if Path(outdir).exists() and not Path(outdir).is_dir():
        raise StudyError(f"-o/--outdir: {str(outdir)!r} exists and is not a directory")
    jobs = jobs or os.cpu_count() or 1
    outdir = Path(outdir)
    outdir.parent.mkdir(parents=True, exist_ok=True)
    manifest = _manifest(study, study_path, objectives, times, ranges)
    stage = partial = None
    with stop_signals():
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
                  f"finished solves kept in {partial.path}; resume with: altplan run "
                  f"{study_path} -o {outdir} --resume (and the same options)", file=sys.stderr)
            return 128 + stop.signum
        except Exception:  # a failed run leaves nothing behind (bad input, a worker error)
            if partial is not None and not resume:
                partial.remove()
            raise
        finally:
            if stage is not None:
                shutil.rmtree(stage, ignore_errors=True)


def _manifest(study: Study, study_path: str, objectives, times, ranges) -> dict:
    """What a run is, for --resume: every input file by hash, the options, the code."""
    o = study.origin
    files = {"study file": study_path, "robot file": o.robot_path, "URDF": o.urdf_path,
             "SRDF": o.srdf_path}
    out = {f"{k} sha256": sha256(v) for k, v in files.items() if v is not None}
    out.update({"objectives": objectives, "cycle times": times, "ranges": bool(ranges),
                "altplan version": __version__, "git commit": _git_commit()})
    return out


def _key(t: float, npass: int | None = None) -> str:
    return f"tf_{t:g}" if npass is None else f"pass{npass}_tf_{t:g}"


def _keep_csvs(files: dict[str, bytes], folder: Path) -> None:
    """A result's CSVs, made by its worker (which may be remote), kept by the driver."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in files.items():
        (folder / name).write_bytes(data)


def _run(study, study_path, robot, outdir, stage, partial, objectives, times, jobs, pdf, ranges,
         t_start, scheduler) -> int:
    (stage / "trajectories").mkdir()
    csv_root = partial.path / "csv"
    bundle = bundle_of(study, study_path)
    designs: dict[float, Design] = {}
    csv_from = {t: {name: _key(t) for name in ("initial", *objectives)} for t in times}
    total = len(times) * len(objectives)
    done = 0
    bar = _bar(total)
    with bar, workers(min(jobs, len(times)), scheduler) as pool:
        futures = {}
        for t in reversed(times):  # longest first: they take longest, the pool ends evenly
            kept = partial.get(_key(t))
            if kept is not None:
                designs[t] = kept
                for name in objectives:
                    done += 1
                    _progress(done, total, res.case_record(name, kept, study, "", ""), "kept",
                              bar)
                continue
            futures[pool.submit(_task, bundle, t, objectives, ranges)] = t
        for fut in pool.as_completed(futures):
            t = futures[fut]
            designs[t], files = _result(fut, t)
            _keep_csvs(files, csv_root / _key(t))
            partial.put(_key(t), designs[t])  # after its CSVs: the file says it is complete
            for name in objectives:
                done += 1
                _progress(done, total, res.case_record(name, designs[t], study, "", ""), "", bar)
        if "shortest" in objectives and len(times) > 1:
            changed = set(times)  # a pass for each cycle time next to one that changed
            for npass in range(NEIGHBOUR_PASSES):
                changed = _neighbour_pass(pool, designs, times, changed, study, robot, bundle,
                                          partial, npass, csv_from)
                if not changed:
                    break
    for t in times:
        for name, key in csv_from[t].items():
            shutil.copyfile(csv_root / key / _csv_name(t, name),
                            stage / "trajectories" / _csv_name(t, name))
    cases = [res.case_record(name, designs[t], study, f"trajectories/{_csv_name(t, name)}",
                             f"trajectories/{_csv_name(t, 'initial')}")
             for t in sorted(designs) for name in objectives]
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
           "inputs": _inputs(study, robot, objectives, times),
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
        print(f"altplan: t_f = {c['t_f_s']:g} s {c['objective']}: {c['equal_life'].upper()}: "
              f"{c['status_reason']}" + (f"; try: {'; '.join(c['advice'])}" if c["advice"] else ""),
              file=sys.stderr)
    if best is None:
        summary = "no equal-life test mode was found: no test can be recommended"
    else:
        b = cases[best]
        summary = (f"t_f = {b['t_f_s']:g} s {b['objective']}, {b['test_hours']:.1f} test hours "
                   f"({b['calendar_days']:.0f} days), {b['cycles']} cycles")
        summary = ("recommended: " + summary if rec is not None else
                   f"shortest plan found: {summary}, longer than reliability.max_calendar_days = "
                   f"{limit_days:g}: not recommended as it is; "
                   + (f"{doc['shortest_found']['samples_within_limit']} robots tested in "
                      "parallel bring it inside" if doc["shortest_found"]["samples_within_limit"]
                      else "no sample size brings it inside"))
    print(f"altplan: {summary}; wrote {outdir}/ in {wall:.1f} s (run wall time)", file=sys.stderr)
    return 1 if bad else 0


def _result(fut, t: float):
    try:
        return fut.result()
    except Exception as exc:  # one failed case stops the run at once, no traceback
        first = (str(exc).strip().splitlines() or [""])[0]
        raise RunError(f"t_f = {t:g} s: {type(exc).__name__}: {first}") from None


def _neighbour_pass(pool, designs: dict, times: list[float], changed: set, study, robot,
                    bundle: Bundle, partial, npass: int, csv_from: dict) -> set:
    """Each cycle time's ``shortest`` tried again from the optima of its neighbours that
    changed in the previous pass (same run); returns the cycle times whose result improved.
    Each result is kept (``partial``) the moment it arrives."""
    futures, improved, results = {}, set(), {}
    for i, t in enumerate(times):
        starts = [(f"the shortest optimum of the neighbouring cycle time {times[k]:g} s",
                   designs[times[k]].cases["shortest"].x)
                  for k in (i - 1, i + 1) if 0 <= k < len(times) and times[k] in changed
                  and designs[times[k]].cases["shortest"].feasible]
        if not starts:
            continue
        key = _key(t, npass)
        kept = partial.get(key)
        if kept is not None:
            results[t] = kept
        else:
            futures[pool.submit(_neighbour_task, bundle, t, designs[t], starts)] = t
    for fut in pool.as_completed(futures):
        t = futures[fut]
        d, was_changed, files = _result(fut, t)
        _keep_csvs(files, partial.path / "csv" / _key(t, npass))
        results[t] = (d, was_changed)
        partial.put(_key(t, npass), results[t])
    for t in sorted(results):  # in t order, whatever order they finished in
        designs[t], was_changed = results[t]
        if was_changed:
            improved.add(t)
            csv_from[t]["shortest"] = _key(t, npass)
            r = res.case_record("shortest", designs[t], study, "", "")
            print(f"[neighbours] t_f = {t:g} s shortest improved: common level now AF "
                  f"{min(r['af_optimal']):.4g}" + (f", {100 * r['bound_fraction']:.0f} % of the "
                  "bound" if r["bound_fraction"] is not None else ""), file=sys.stderr, flush=True)
    return improved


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
