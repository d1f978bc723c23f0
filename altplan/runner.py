"""``altplan run``: the cases of a study designed in parallel, then results, trajectories and
report, published in one step.

Everything is first written to a staging folder next to OUTDIR and moved in only when the whole
run (results, CSVs, report) has succeeded, so a failed run never leaves half-written output.
Cases that did not converge or violate a limit are kept, flagged, and never recommended. The
parts: :mod:`~altplan.tasks` (what a worker does), :mod:`~altplan.driver` (what to run next),
:mod:`~altplan.document` (results.json), :mod:`~altplan.console` (what is printed),
:mod:`~altplan.publish` (output files), :mod:`~altplan.resume` and :mod:`~altplan.lock`.
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import sys
import tempfile
import time
from pathlib import Path

from . import __version__
from . import search, strokes
from .bundle import bundle_of
from .console import finish
from .document import git_commit, kernels
from .driver import Options, design_study
from .errors import AfterSolvesError
from .execute import Stopped, stop_signals, workers
from .lock import OutdirLock
from .payload_run import DESIGNED_STUDY, design_payload
from .programs import write_programs
from .publish import Names, publish
from .replay import REPLAY, replay_html
from .strobe import strobe
from .resume import Partial
from .schema import MIN_SAMPLES, on_grid
from .study import Study, build_robot, load_study, sha256, warn
from .studyfile import StudyError
from .tasks import zero_failure_hours


def run_study(study_path, outdir, *, objective=None, cycle_times=None, jobs=None,
              pdf: bool = True, ranges: bool = False, resume: bool = False,
              scheduler: str | None = None, ur_period_s: float | None = None) -> int:
    t_start = time.perf_counter()
    study_path = str(study_path)
    study = load_study(study_path)
    warn(study)  # before the robot is built: a pose in radians fails there, and this says why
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
                        jobs, pdf, ranges, t_start, scheduler, ur_period_s)
        except Stopped as stop:
            if partial is None:  # stopped before anything was kept
                print(f"altplan: stopped by {stop}; nothing was written", file=sys.stderr)
                return 128 + stop.signum
            kept = len(list(partial.path.rglob("*.pkl")))  # payload candidates: in subfolders
            print(f"altplan: stopped by {stop}: every worker ended, {outdir} untouched, {kept} "
                  f"finished solves kept in {partial.path}; resume with: {resume_command()}",
                  file=sys.stderr)
            return 128 + stop.signum
        except AfterSolvesError:  # the solves are done and kept: --resume redoes the rest
            raise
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
    """What a run is, for --resume: every input file by hash, the options, the code and the
    numerical kernels it computes with."""
    o = study.origin
    files = {"study file": study_path, "robot file": o.robot_path, "URDF": o.urdf_path,
             "SRDF": o.srdf_path}
    out = {f"{k} sha256": sha256(v) for k, v in files.items() if v is not None}
    m = study.motion
    out.update({"objectives": objectives, "cycle times": times or (
                    m.cycle_times_s.model_dump() if m.searched else m.cycle_times_s),
                "control points": m.control_points_list(), "starts": m.starts,
                "ranges": bool(ranges),
                "altplan version": __version__, "git commit": git_commit(),
                # the solves kept were computed with these (altplan/kernels.py)
                "kernels": kernels()})
    return out


def _run(study, study_path, robot, outdir, stage, partial, objectives, times, jobs, pdf, ranges,
         t_start, scheduler, ur_period_s) -> int:
    (stage / "trajectories").mkdir()
    spec = study.motion
    searched = spec.searched and not times
    first = search.first_points(spec, times)
    # a search finds the bound only where it matters (each series' best case): the ranges are
    # 75 % of a design's time (paper robot, m = 20, t_f = 2 s: 233 of 302 s)
    run = Options(objectives, first, searched, ranges, jobs)
    with workers(min(jobs, len(first)), scheduler) as pool:
        if study.robot.payload_design is None:
            got, designed = design_study(study, study_path, robot, bundle_of(study, study_path),
                                         partial, run, pool), None
        else:
            got, designed = design_payload(study, study_path, robot, partial, run, pool)
    names = Names(spec)
    for p in sorted(got.driver.designs):  # the public CSVs, from the solves that made them
        for what in ("initial", *objectives):
            shutil.copyfile(got.partial.path / "csv" / got.driver.csv_from[p][what] /
                            f"{what}.csv", stage / "trajectories" / names(p, what))
    doc = got.doc
    try:
        _lab_files(stage, doc, got.robot, ur_period_s)
    except Exception as exc:  # noqa: BLE001  one line, and the solves are kept
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise AfterSolvesError(f"after the solves ({type(exc).__name__}: {first}); they are "
                               f"kept in {partial.path}: fix it and run again with --resume"
                               ) from None
    if designed is not None:
        doc["payload_design"] = designed.record
        if designed.record["designed_study"]:
            (stage / DESIGNED_STUDY).write_text(designed.study_text(outdir))
    # the one wall time of the run: everything up to the report (which shows it)
    wall = round(time.perf_counter() - t_start, 1)
    doc["provenance"]["wall_s"] = wall
    doc["provenance"]["solves_reused"] = (partial.reused if designed is None
                                          else designed.reused)
    (stage / "results.json").write_text(json.dumps(doc, indent=1))
    from .report import write_report
    write_report(stage, pdf=pdf)
    publish(stage, outdir)
    partial.remove()
    bad = finish(doc, outdir, wall)
    return 1 if bad else 0


def _lab_files(stage, doc, robot, ur_period_s) -> None:
    """What the lab gets beside results.json: strokes flagged, controller programs, the strobe
    view's stick figure and motion.html of the detailed case."""
    strokes.mark(stage, doc, [j["min_stroke_deg"] for j in doc["inputs"]["joints"]])
    write_programs(stage, doc, ur_period_s)
    shown = (doc["recommended"] or doc["shortest_found"] or {}).get("index")
    if shown is not None:  # the report's strobe view of the detailed case
        c = doc["cases"][shown]
        c["strobe"] = strobe(robot, stage / c["trajectory_csv"], c.get("clearance_t_s"))
        html = replay_html(robot, stage / c["trajectory_csv"])
        if html is not None:
            (stage / REPLAY).write_text(html)
            doc["motion_html"] = {"path": REPLAY, "case_index": shown}


def _check_grid(times: list[float], dt_s: float) -> None:
    for t in times:
        if not on_grid(t, dt_s):
            raise StudyError(f"--cycle-times: {t:g} s must be a multiple of the study's dt_s = "
                             f"{dt_s:g} s with at least {MIN_SAMPLES} samples")
