"""What a worker does for a run: one case's design, its later passes, one joint's extreme for a
bound, and the case's 1 ms CSVs as bytes. Every task rebuilds its study, robot and motion from
the files the task carries (:mod:`altplan.bundle`), so a task runs the same on any worker.
"""

from __future__ import annotations

import copy
import io
from dataclasses import dataclass, field

import numpy as np

from motion.control_points import (AUTO_CONTROL_POINTS, PROGRESS_ITERATIONS,
                                   RELAXATION_ITERATIONS, SETTLE_ITERATIONS, STALL_ITERATIONS,
                                   design_auto, ladder_motion)
from motion.objective import Safeguards
from motion.problem import Problem
from motion.ranges import JointRanges, reach_joint, witnessed
from motion.verification import sample_motion
from motion.modes import Design, shortest_as_equalize
from motion.testmode import add_ranges, design, finish, improve_from, range_starts, seeded
from motion.trajectory import SplineMotion

from .bundle import Bundle, materialise
from .plan import zero_failure_hours
from .publish import trajectory_columns
from .schema import AUTO
from .search import Point
from .study import Study, build_robot, load_study, poses_rad


@dataclass
class TaskResult:
    """What a task returns: the case's design (and whether a later pass changed it), or one
    joint's ranges; and the 1 ms CSVs it made, by what they show (kept apart by the driver:
    the partial folder keeps the result with ``files`` emptied)."""

    design: Design | None = None
    changed: bool = False  # a later pass raised the shortest mode
    ranges: JointRanges | None = None
    files: dict[str, bytes] = field(default_factory=dict)
    csvs: tuple[str, ...] = ()  # what a later pass's ``files`` held (they are emptied)


def safeguards(study: Study) -> Safeguards:
    """Torque margin, torque-rate bound (the smaller of the study's and the robot's own) and
    speed margin of the study's motions."""
    rate = study.torque_rate_bound()
    speed = study.per_joint("speed_margin")
    return Safeguards(study.per_joint("torque_margin"), None if np.all(np.isinf(rate)) else rate,
                      speed_margin=None if np.all(speed == 1.0) else speed)


def problem(study: Study) -> Problem:
    """The study's :class:`motion.problem.Problem`: robot, T_n (Eq. 7), safeguards, grid; an
    auto-m study's Shortest solves stop once their level settled (``SETTLE_ITERATIONS``) and
    every solve once its iterates stopped moving (``STALL_ITERATIONS``), every equal-life solve
    once its joints came no closer (``PROGRESS_ITERATIONS``), and the relaxations that rank the
    starts of Shortest's routes at ``RELAXATION_ITERATIONS``, and its solve grids put a sample
    on every knot (``knot_grid``). A study that fixes m (the paper's) runs its solves to SLSQP's
    own test on its own grid."""
    budgets = dict(settle_iterations=SETTLE_ITERATIONS, stall_iterations=STALL_ITERATIONS,
                   progress_iterations=PROGRESS_ITERATIONS,
                   relaxation_maxiter=RELAXATION_ITERATIONS, knot_grid=True)
    auto = AUTO in study.motion.control_points_list()
    return Problem(build_robot(study), zero_failure_hours(study), safeguards(study),
                   study.motion.dt_s, **(budgets if auto else {}))


# Per worker process: bundle digest -> (study, problem), built once; a bundle's
# files never change under its digest, so neither can what is built from them.
_PROBLEMS: dict[str, tuple[Study, Problem]] = {}


def _loaded(study_path: str, key: str | None) -> tuple[Study, Problem]:
    if key is None:
        study = load_study(study_path)
        return study, problem(study)
    if key not in _PROBLEMS:
        _PROBLEMS[key] = _loaded(study_path, None)
    return _PROBLEMS[key]


def _case(study_path: str, t_f_s: float, control_points: int | None = None, start: int = 0,
          key: str | None = None):
    """Study, problem and spline motion of one case in a worker process (study and problem
    built once per ``key``, a bundle's digest; None: loaded afresh)."""
    study, p = _loaded(study_path, key)
    q0, qf = poses_rad(study)
    m = control_points if control_points is not None else study.motion.control_points_list()[0]
    motion = SplineMotion(q0, qf, t_f_s, AUTO_CONTROL_POINTS[0] if m == AUTO else m,
                          study.motion.spline_order)
    return study, p, seeded(p.robot, motion, start)


def _design(p: Problem, motion, objectives: list[str], ranges: bool | None = None,
            auto: bool = False) -> Design:
    """One case's design; ``auto``: the tool chooses m (:func:`design_auto`)."""
    if auto:
        return design_auto(p, motion, objectives, ranges=ranges)[0]
    return design(p, motion, objectives, ranges=ranges)


def _kept(prob: Problem, motion: SplineMotion, d: Design) -> SplineMotion:
    """The motion of design ``d``: the case's, or the m the tool chose for it (with the start
    motion the ladder gave it there, :func:`motion.control_points.ladder_motion`)."""
    return ladder_motion(prob, motion, d.m) if d.m else motion


def _refined(d: Design) -> bool:
    """One joint of ``d`` at a finer m than the others (motion.refine): a later pass is not run
    on it, as its solves would move every joint's fine control points (330 variables on a UR
    instead of 190)."""
    return bool(getattr(d, "joint_m", None))


def design_case(study_path: str, t_f_s: float, objectives: list[str],
            control_points: int | None = None, ranges: bool = False) -> Design:
    """One cycle time's design from a study file (the benchmarks' entry point)."""
    study, p, motion = _case(study_path, t_f_s, control_points)
    auto = (control_points or study.motion.control_points_list()[0]) == AUTO
    return _design(p, motion, objectives, True if ranges else None, auto)


def design_task(bundle: Bundle, p: Point, objectives: list[str], ranges: bool | None, starts=()):
    """One case's design on any worker: the study is loaded from the task's own files; then
    ``shortest`` is tried from ``starts`` too (a searched cycle time: its neighbours' optima).
    Returns the design and its 1 ms CSVs as bytes (formatted here, in parallel, so that the
    driver takes no CPU from the workers, which may also be remote)."""
    _, prob, motion = _case(str(materialise(bundle)), p.t_f_s, p.m, p.start, bundle.digest)
    d = _design(prob, motion, objectives, ranges, p.m == AUTO)
    kept = _kept(prob, motion, d)
    if starts and not _refined(d):
        improve_from(prob, kept, d, [(name, _as(kept, x)) for name, x in starts])
    files = csv_files(prob.robot, kept, d, objectives)
    files["initial"] = csv_bytes(prob.robot, kept, kept.initial_x())  # the m kept
    return TaskResult(d, files=files)


def neighbour_task(bundle: Bundle, p: Point, d: Design, starts: list):
    """A later pass of one case: ``shortest`` from the neighbouring cycle times' optima."""
    _, prob, motion = _case(str(materialise(bundle)), p.t_f_s, p.m, p.start, bundle.digest)
    motion = _kept(prob, motion, d)
    starts = [(name, _as(motion, x)) for name, x in starts]
    changed = False if _refined(d) else improve_from(prob, motion, d, starts)
    return _finished(prob, motion, d, changed)


def reach_task(bundle: Bundle, p: Point, d: Design, j: int, sense: float, base):
    """One joint's maximum or minimum for the bound of a searched series' best case, from the
    design's modes; ``base``: the ranges so far (None: the maxima, which go first)."""
    _, prob, motion = _case(str(materialise(bundle)), p.t_f_s, p.m, p.start, bundle.digest)
    motion = _kept(prob, motion, d)
    starts = range_starts(motion, d)
    ranges = copy.deepcopy(base) if base is not None else witnessed(prob, motion, starts)
    if _refined(d):
        return TaskResult(ranges=ranges)
    reach_joint(prob, motion, j, sense, starts, ranges,
                af_initial=d.cases[next(iter(d.cases))].af_initial)
    return TaskResult(ranges=ranges)


def bound_task(bundle: Bundle, p: Point, d: Design, ranges):
    """The joints' ranges (the bound) of a searched series' best case, and max-min routes
    from the motions that maximise each joint (:func:`motion.testmode.add_ranges`)."""
    _, prob, motion = _case(str(materialise(bundle)), p.t_f_s, p.m, p.start, bundle.digest)
    motion = _kept(prob, motion, d)
    changed = False if _refined(d) else add_ranges(prob, motion, d, ranges=ranges)
    return _finished(prob, motion, d, changed)


def _finished(prob: Problem, motion: SplineMotion, d: Design, changed: bool) -> TaskResult:
    """A later pass's end: a shortest route that stopped near equal life finished, and an
    equalize mode not found tried from it (:func:`motion.testmode.finish`); the CSVs of the
    modes that changed."""
    eq = d.cases.get("equalize")
    changed |= finish(prob, motion, d)
    shortest_as_equalize(d)  # a shortest mode found here is an equalize mode too
    names = ("shortest",) if changed else ()
    if eq is not None and not np.array_equal(d.cases["equalize"].x, eq.x):
        names += ("equalize",)
    return TaskResult(d, changed=changed, files=csv_files(prob.robot, motion, d, names),
                      csvs=names)


def _as(motion: SplineMotion, x):
    """Free control points ``x`` of another case (e.g. a neighbouring cycle time) as a start
    of ``motion``: as they are when the m is the same, else carried over (an auto-m series'
    cases may have chosen different m)."""
    x = np.asarray(x, float)
    if x.size == motion.n * motion.n_free:
        return x
    return motion.carry(motion.with_control_points(x.size // motion.n + 4), x)


def csv_files(robot, motion: SplineMotion, d: Design, names) -> dict[str, bytes]:
    """``{what: CSV bytes}``; the driver names the files (:class:`Names`)."""
    return {name: csv_bytes(robot, motion, motion.initial_x() if name == "initial"
                             else d.cases[name].x) for name in names}


def csv_bytes(robot, motion: SplineMotion, x) -> bytes:
    s, tau = sample_motion(robot, motion, x, 1e-3)
    header = ",".join(trajectory_columns([j.name for j in robot.joints]))
    data = np.column_stack([s.t_s, s.q_rad.T, s.qd_rad_s.T, s.qdd_rad_s2.T, tau.T])
    buf = io.BytesIO()
    np.savetxt(buf, data, delimiter=",", header=header, comments="", fmt="%.10g")
    return buf.getvalue()
