"""The run's state machine on the driver: which tasks to submit as results arrive (designs,
passes from the neighbours' optima, bisection rounds, the bound at each series' best case), and
every result kept the moment it arrives (:class:`altplan.resume.Partial`)."""

from __future__ import annotations

import heapq
import sys
from dataclasses import dataclass, field, replace
from enum import Enum

from motion.ranges import merged
from motion.modes import Design

from . import results as res
from . import search
from .console import progress, progress_bar
from .errors import RunError
from .publish import keep_csvs
from .search import Point
from .tasks import TaskResult, bound_task, design_task, neighbour_task, reach_task


# Passes of "shortest from the neighbouring cycle times' optima": paper robot, m = 10, the first
# pass raised 4 of 9 cycle times (e.g. 6 s: 46 -> 59 % of the bound), later ones fewer.
NEIGHBOUR_PASSES = 3
# Bisection rounds of a cycle-time search: [2, 10] s in steps of 2 s reaches 0.25 s in 3.
MAX_REFINE_ROUNDS = 8


class Phase(Enum):
    """Where a series is: designs -> neighbour passes -> (a search: refine rounds -> the
    bound at its best case: every maximum, every minimum, the max-min routes) -> done."""

    DESIGNS = "designs"
    NEIGHBOURS = "neighbours"
    REFINE = "refine"
    REACH_MAX = "reachmax"
    REACH_MIN = "reachmin"
    BOUND = "bound"
    DONE = "done"


@dataclass
class _State:
    """One series' phase: the keys it waits for and the results that came in."""

    phase: Phase
    pending: set = field(default_factory=set)
    results: dict = field(default_factory=dict)  # key -> (point, TaskResult)
    npass: int = 0
    best: Point | None = None  # the bound's case
    base: object = None  # the ranges of the maxima, for the minima


def _result(fut, p: Point):
    try:
        return fut.result()
    except Exception as exc:  # one failed case stops the run at once, no traceback
        first = (str(exc).strip().splitlines() or [""])[0]
        raise RunError(f"t_f = {p.t_f_s:g} s, m = {p.m}: {type(exc).__name__}: {first}") from None


class Driver:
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
        self.bar = progress_bar(0)
        self.pool = None
        self.running: dict = {}  # future -> (series, key, point)
        self.ready: list = []  # heap of jobs waiting for a free worker, most costly first
        self.seq = 0
        self.phase: dict[tuple, _State] = {}
        self.rounds: dict[tuple, int] = {}  # series -> bisection rounds so far

    def run(self, first: list[Point]) -> None:
        for series in sorted({p.series for p in first}):
            self._designs(series, [p for p in first if p.series == series], Phase.DESIGNS)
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
    def _jobs(self, series, phase: Phase, jobs: list, npass: int = 0, **extra) -> bool:
        """Start ``phase`` of ``series`` with ``jobs`` [(key, point, task, args)]; jobs a
        stopped run kept are taken as they are (the phase may end inside this call)."""
        self.phase[series] = _State(phase, {k for k, *_ in jobs}, {}, npass, **extra)
        for key, p, task, args in jobs:
            kept = self.partial.get(key)
            if kept is not None:
                self._arrived(series, key, p, kept, fresh=False)
            else:
                self.seq += 1
                heapq.heappush(self.ready, (-p.m, -p.t_f_s, self.seq, series, key, p, task, args))
        return bool(jobs)

    def _arrived(self, series, key: str, p: Point, result: TaskResult, fresh: bool) -> None:
        ph = self.phase[series]
        if fresh:
            keep_csvs(result.files, self.partial.path / "csv" / key)
            result = replace(result, files={})
            self.partial.put(key, result)  # after its CSVs: the file says it is complete
        ph.pending.discard(key)
        ph.results[key] = (p, result)
        if ph.phase in (Phase.DESIGNS, Phase.REFINE):
            self._keep(p, result.design, key, "" if fresh else "kept")
        if not ph.pending:
            self._next(series)

    # -- the phases of one series: designs -> neighbour passes -> (search: refine rounds ->
    # the bound at the best case) -> done
    def _designs(self, series, points: list[Point], phase: Phase) -> None:
        self.total += len(points) * len(self.objectives)
        ranges = self.ranges if self.searched else (True if self.ranges else None)
        jobs = [(p.key(), p, design_task, (self.objectives, ranges,
                                     self._neighbour_starts(p) if phase is Phase.REFINE
                                     else []))
                for p in sorted(points, key=lambda p: (-p.t_f_s, p))]  # longest first
        self._jobs(series, phase, jobs)

    def _next(self, series) -> None:
        ph = self.phase[series]
        if ph.phase is Phase.DESIGNS:
            self._neighbours(series, {q for q, _ in ph.results.values()}, 0)
        elif ph.phase is Phase.NEIGHBOURS:
            self._neighbours(series, self._apply(ph), ph.npass + 1)
        elif ph.phase is Phase.REFINE:
            self._refine(series)
        elif ph.phase is Phase.REACH_MAX:
            self._reach(series, merged(None, self._values(ph)), -1.0)
        elif ph.phase is Phase.REACH_MIN:
            ranges, best = merged(ph.base, self._values(ph)), ph.best
            self._jobs(series, Phase.BOUND, [(f"bound_{best.key()}", best, bound_task,
                                              (self.designs[best], ranges))])
        elif ph.phase is Phase.BOUND:
            self._apply(ph)
            self.phase[series] = _State(Phase.DONE)

    def _neighbours(self, series, changed: set, npass: int) -> None:
        """Pass ``npass``: ``shortest`` of each case from the optima of its neighbours that
        changed in the previous pass (all of them in the first)."""
        if "shortest" in self.objectives and changed and npass < NEIGHBOUR_PASSES:
            jobs = [(f"pass{npass}_{p.key()}", p, neighbour_task, (self.designs[p], starts))
                    for p in self._points(series)
                    if (starts := self._neighbour_starts(p, changed))]
            if self._jobs(series, Phase.NEIGHBOURS, jobs, npass):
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
                return self._designs(series, new, Phase.REFINE)
            t_best = search.best(levels)
            best = None if t_best is None else Point(*series, t_best)
            if best is not None and self.designs[best].ranges is None:
                return self._reach(series, None, 1.0, best)
        self.phase[series] = _State(Phase.DONE)

    def _reach(self, series, base, sense: float, best: Point | None = None) -> None:
        """The bound at the series' best case, one task per joint: every maximum, then (from
        their merged ranges) every minimum; then the max-min routes (``bound``)."""
        best = best or self.phase[series].best
        word = "max" if sense > 0 else "min"
        jobs = [(f"reach{word}{j}_{best.key()}", best, reach_task,
                 (self.designs[best], j, sense, base)) for j in range(len(self.study.joints))]
        self._jobs(series, Phase.REACH_MAX if sense > 0 else Phase.REACH_MIN, jobs, best=best,
                   base=base)

    def _apply(self, ph) -> set:
        """A pass's results, in t order whatever order they finished in; the improved cases."""
        improved = set()
        label = ph.phase.value
        for key, (p, got) in sorted(ph.results.items(), key=lambda kv: kv[1][0]):
            d, was_changed = got.design, got.changed
            self.designs[p] = d
            if was_changed:
                improved.add(p)
            # a result kept by an older run has no ``csvs``: its CSV was the shortest one
            for name in got.csvs or (("shortest",) if was_changed else ()):
                self.csv_from[p][name] = key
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
        return [r.ranges for _, (_, r) in sorted(ph.results.items())]

    def _points(self, series) -> list[Point]:
        return sorted((q for q in self.designs if q.series == series), key=lambda q: q.t_f_s)

    def _record(self, p: Point, name: str = "shortest") -> dict:
        return res.case_record(name, self.designs[p], self.study, "", "", p)

    def level(self, p: Point) -> float | None:
        """The case's largest common level of equal life (1 / longest T_accel), if found."""
        return res.found_level(self.designs[p], self.objectives, self.study)

    def _keep(self, p: Point, d: Design, key: str, note: str = "") -> None:
        self.designs[p] = d
        self.csv_from[p] = {what: key for what in ("initial", *self.objectives)}
        for name in self.objectives:
            self.done += 1
            progress(self.done, self.total, self._record(p, name), note, self.bar,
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


@dataclass(frozen=True)
class Options:
    """What a run asks of every study it designs (one, or each payload candidate)."""

    objectives: list
    first: list  # the first points
    searched: bool
    ranges: bool
    jobs: int


@dataclass
class Designed:
    """One study designed on the run's workers: its driver, kept solves, case records (with
    the public CSV names) and results.json document."""

    study: object
    robot: object
    driver: Driver
    partial: object
    cases: list
    doc: dict


def design_study(study, study_path, robot, bundle, partial, opt: Options, pool) -> Designed:
    """Every case of ``study`` designed on ``pool``, its records and results.json document."""
    from .document import build
    from .publish import Names
    run = Driver(study, opt.objectives, partial, bundle, opt.searched, opt.ranges)
    with run.bar:
        run.pool = pool
        run.run(opt.first)
    names = Names(study.motion)
    cases = []
    for p in sorted(run.designs):
        cases += [res.case_record(name, run.designs[p], study,
                                  f"trajectories/{names(p, name)}",
                                  f"trajectories/{names(p, 'initial')}", p)
                  for name in opt.objectives]
    cases.sort(key=lambda c: (c["t_f_s"], c["control_points"], c["start"]))
    doc = build(study, str(study_path), robot, opt.objectives, cases, opt.searched, opt.jobs)
    return Designed(study, robot, run, partial, cases, doc)
