"""Each joint's reachable AF within every limit of a case, and the bound it sets (issue 8).

For every joint j the solver maximises and minimises ``AF_j`` alone (:class:`Reach`) within the
case's limits -- angles, speeds, torque cap and margin, torque rate, gearbox averages -- from
several deterministic starts, and keeps the extremes verified at 1 ms. Every feasible motion met
on the way (and any the caller adds, e.g. the test modes themselves) widens the ranges of all
joints, so a range is never weaker than the tool's own motions.

What the ranges say, in ``a_j = AF_j / T_n,j`` (1 / accelerated test hours):

* no equal-life motion of this parametrisation has a common level above
  ``min_j hi_j / T_n,j`` (the *bound*, set by the weakest joint);
* if some joint cannot get below another's maximum, ``max_j lo_j / T_n,j > bound``: the
  ranges do not overlap and equal life is impossible;
* if the joints cannot all be held that low at once, the *ceiling* (:func:`ceiling`, the
  lowest ``max_j a_j`` of a motion) lies above the bound: held together they do not overlap.

Both are statements about the motions found: a maximum the solver missed would raise the bound,
so "impossible" means "no overlap of the ranges found from these starts".
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field, replace

import numpy as np

from .problem import Problem
from .relaxations import Band, MinMax, Reach
from .robot import Robot
from .solver import MAXITER
from .trajectory import SplineMotion

# Starts per (joint, sense): the given ones (uniform motion, test modes) plus this many seeded
# perturbations of the uniform motion. Measured on the paper robot at t_f = 2 s, maximising
# J1: uniform start 0.314; seeds 1-4 reached 0.611, 0.454 (infeasible), 0.462, 0.465.
PERTURBED_STARTS = 2
# A minimum deeper than this fraction of the bound cannot decide anything: stop there.
DEEP_ENOUGH = 1e-3
# The range solves run on a grid this many times coarser than the study's (when it divides
# t_f): paper robot, 20 instead of 10 ms, maxima within 2.1 % (t_f = 2 s) and 2.0 % (8 s) of the
# 10 ms ones, in 0.71x and 0.56x the time. Every witness is still verified at 1 ms.
GRID_FACTOR = 2
# Joints that came no closer than this ratio of their levels, from every start of
# :func:`closest`, with a search converged, are apart: equal life is impossible for this
# parametrisation as far as the search goes. Measured from the uniform motion: three Panda
# cases with a payload 2.8-3.9 cm off the flange axis ended 3.9x, 5.6x and 67x apart at m = 17
# (joint 7 behind), the 5.6x one 1.9x apart at m = 31 (so not called impossible there); cases
# where equal life was found ended within 1.15x (UR5 + 4 kg) and 1.35x (a Panda case found by
# another route): a local optimum of the band need not be equal life, hence the margin.
APART = 2.0


@dataclass
class JointRanges:
    """Per joint: the smallest and largest AF (at 1 ms) of the feasible motions found."""

    lo: np.ndarray
    hi: np.ndarray
    lo_x: list = field(default_factory=list)
    hi_x: list = field(default_factory=list)
    # per joint: whether its minimum / maximum was searched (False: only the motions met)
    lo_searched: list = field(default_factory=list)
    hi_searched: list = field(default_factory=list)
    # per joint: from how many starts its minimum / maximum was searched
    lo_starts: list = field(default_factory=list)
    hi_starts: list = field(default_factory=list)
    solves: int = 0
    iterations: int = 0
    wall_s: float = 0.0
    # how close to equal life the joints came together (:func:`closest`): the smallest ratio
    # max_i a_i / min_i a_i of a motion within every limit, that motion's AFs, from how many
    # starts it was searched (0: not searched), and whether any of those searches converged
    closest_ratio: float = np.inf
    closest_af: list | None = None
    closest_x: np.ndarray | None = None
    closest_starts: int = 0
    closest_converged: bool = False
    # how low every joint was held at once (:func:`ceiling`): the smallest max_i a_i (1 / h)
    # of a motion within every limit, its AFs, and from how many starts it was searched
    ceiling_level: float = np.inf
    ceiling_af: list | None = None
    ceiling_x: np.ndarray | None = None
    ceiling_starts: int = 0

    def __setstate__(self, state) -> None:
        """Ranges pickled before the start counts (a run resumed across that change) count from
        0 and say that their counts are incomplete (``starts_known``)."""
        self.__dict__.update(state)
        if "hi_starts" not in state:
            n = len(state["lo"])
            self.lo_starts, self.hi_starts, self.starts_known = [0] * n, [0] * n, False

    starts_known = True  # False: unpickled from before the counts (see __setstate__)
    # the m below whose searches these ranges carry (:func:`carried`); None: searched here only
    coarse_m = None

    def add(self, x, af) -> None:
        """Widen every joint's range by one feasible motion ``x`` with AFs ``af``."""
        af = np.asarray(af, dtype=float)
        for j in range(af.size):
            if af[j] > self.hi[j]:
                self.hi[j], self.hi_x[j] = af[j], np.asarray(x, float)
            if af[j] < self.lo[j]:
                self.lo[j], self.lo_x[j] = af[j], np.asarray(x, float)

    def count(self, case) -> None:
        """Add one search's solver work (a :class:`motion.solver.CaseResult`) to the counters."""
        self.solves += 1
        self.iterations += case.solve.iterations
        self.wall_s += case.solve.wall_s

    def lower_ceiling(self, x, af, T_n_h) -> None:
        """Keep motion ``x`` (within every limit, AFs ``af``) as the ceiling's if its highest
        level is below the ceiling so far."""
        a = np.asarray(af, float) / np.asarray(T_n_h, float)
        if np.all(np.isfinite(a)) and a.max() < self.ceiling_level:
            self.ceiling_level = float(a.max())
            self.ceiling_af, self.ceiling_x = list(map(float, af)), np.asarray(x, float)

    def met(self, x, v, T_n_h) -> None:
        """Motion ``x`` with verification ``v`` met by a search of the joints together: within
        every limit, it widens every joint's range (as any motion does), may lower the ceiling,
        and is kept as the closest to equal life if its levels are nearer together than the
        closest so far."""
        if not v.feasible:
            return
        self.add(x, v.af)
        self.lower_ceiling(x, v.af, T_n_h)
        ratio = level_ratio(v.af, T_n_h)
        if ratio < self.closest_ratio:
            self.closest_ratio = ratio
            self.closest_af, self.closest_x = list(map(float, v.af)), np.asarray(x, float)

    def searched_together(self, case, T_n_h) -> None:
        """One search of the joints together (:class:`motion.relaxations.Band`) from one start:
        whether it converged within every limit, and its motion met. Its work is counted by
        the caller, where it belongs (the ranges' counters, or a route's totals)."""
        self.closest_starts += 1
        self.closest_converged |= bool(case.solve.converged and case.feasible)
        self.met(case.x, case.verification, T_n_h)

    def level_bound(self, T_n_h) -> tuple[float, int]:
        """``(min_j hi_j / T_n,j, j)``: no common level of equal life can exceed it."""
        a_hi = self.hi / np.asarray(T_n_h, float)
        j = int(np.argmin(a_hi))
        return float(a_hi[j]), j

    def overlap(self, T_n_h) -> tuple[bool, int]:
        """Whether the ranges of ``a_j`` overlap, and the joint whose minimum is highest."""
        a_lo = self.lo / np.asarray(T_n_h, float)
        j = int(np.argmax(a_lo))
        return bool(a_lo[j] <= self.level_bound(T_n_h)[0]), j

    def apart(self) -> bool:
        """Whether the joints were searched together, a search converged, and none came closer
        than :data:`APART`: their ranges overlap one by one but no motion found brings them
        together. (A search stopped by its iteration limit may still have been closing in.)"""
        return (self.closest_af is not None and self.closest_converged
                and self.closest_ratio >= APART)

    def held_apart(self, T_n_h) -> bool:
        """Whether the ranges overlap one by one but not held together: the ceiling was searched
        (:func:`ceiling`) and no motion found holds every joint below :data:`APART` times the
        bound, the level the weakest joint reaches at best alone. An equal-life motion at level
        L holds every joint at L, no higher than the bound, so none was found to exist."""
        return bool(self.ceiling_starts and np.all(np.isfinite(self.hi))
                    and self.ceiling_level >= APART * self.level_bound(T_n_h)[0])

    def undecided(self, T_n_h) -> bool:
        """Whether the ranges overlap one by one and are not held apart: neither says equal
        life is impossible (the refinement of the joint behind and the payload's lever then
        search on)."""
        return self.overlap(T_n_h)[0] and not self.held_apart(T_n_h)

    def pairs(self) -> list[list[float]]:
        return [[float(a), float(b)] for a, b in zip(self.lo, self.hi)]


def level_ratio(af, T_n_h) -> float:
    """How far apart the joints' levels ``a_j = AF_j / T_n,j`` are: ``max / min`` (1: equal
    life; inf if some joint is at rest)."""
    a = np.asarray(af, float) / np.asarray(T_n_h, float)
    return float(a.max() / a.min()) if np.all(a > 0) else np.inf


def perturbed_starts(robot: Robot, motion: SplineMotion, count: int, seed) -> list[np.ndarray]:
    """Seeded perturbations of the uniform motion, each control point moved by up to what the
    joint's speed limit allows between neighbouring points, clipped to the angle limits."""
    _, _, c = motion.speed_constraint(robot.qd_max_rad_s)
    step = c.reshape(motion.n, -1).min(axis=1)  # rad between neighbouring control points
    x0 = motion.uniform_x()
    lo, hi = np.repeat(robot.q_min_rad, motion.n_free), np.repeat(robot.q_max_rad, motion.n_free)
    out = []
    for k in range(count):
        rng = np.random.default_rng([int(s) for s in np.atleast_1d(seed)] + [k])
        amp = np.repeat(step, motion.n_free) * rng.uniform(0.3, 1.0)
        out.append(np.clip(x0 + amp * rng.uniform(-1.0, 1.0, x0.size), lo, hi))
    return out


def _grid(motion: SplineMotion, dt_s: float) -> float:
    """The range solves' grid: GRID_FACTOR times the study's where that divides t_f."""
    k = round(motion.t_f_s / (GRID_FACTOR * dt_s))
    if k >= 20 and abs(k * GRID_FACTOR * dt_s - motion.t_f_s) <= 1e-9 * max(1.0, motion.t_f_s):
        return GRID_FACTOR * dt_s
    return dt_s


def witnessed(p: Problem, motion: SplineMotion, starts: list) -> JointRanges:
    """The ranges the given motions span (those within every limit at 1 ms)."""
    n = motion.n
    ranges = JointRanges(np.full(n, np.inf), np.full(n, -np.inf), [None] * n, [None] * n,
                         [False] * n, [False] * n, [0] * n, [0] * n)
    for x in starts:
        v = p.verify(motion, x)
        if v.feasible:
            ranges.add(x, v.af)
            ranges.lower_ceiling(x, v.af, p.T_n_h)
    return ranges


def _joint_starts(p: Problem, motion: SplineMotion, j: int, sense: float, starts: list,
                  perturbed: int, seed) -> list:
    """Joint ``j``'s starts for one sense: the given ones, then its seeded perturbations."""
    return list(starts) + perturbed_starts(p.robot, motion, perturbed,
                                           (seed, j, int(sense > 0)))


def _min_stop(ranges: JointRanges, T_n, j: int, sense: float) -> float:
    """The AF below which joint ``j``'s minimum decides nothing more (0: none yet, or a
    maximum): :data:`DEEP_ENOUGH` below the bound the ranges already give."""
    if sense < 0 and np.all(np.isfinite(ranges.hi)):
        return DEEP_ENOUGH * ranges.level_bound(T_n)[0] * T_n[j]
    return 0.0


def reach_from(p: Problem, motion: SplineMotion, j: int, sense: float, x0,
               ranges: JointRanges, af_initial, stop: float = 0.0) -> None:
    """Widen ``ranges`` by one search of joint ``j``'s maximum (``sense`` +1) or minimum (-1)
    from ``x0``; a minimum ends once below ``stop``."""
    (ranges.hi_searched if sense > 0 else ranges.lo_searched)[j] = True
    (ranges.hi_starts if sense > 0 else ranges.lo_starts)[j] += 1
    case = p.optimize(motion, [Reach.of(j, sense, stop)], dt_s=_grid(motion, p.dt_s), x0=x0,
                      verify_drake=False, af_initial=af_initial)
    ranges.count(case)
    if case.feasible:
        ranges.add(case.x, case.verification.af)


def reach_joint(p: Problem, motion: SplineMotion, j: int, sense: float, starts: list,
                ranges: JointRanges, *, perturbed: int = PERTURBED_STARTS, seed: int = 0,
                af_initial=None) -> None:
    """Widen ``ranges`` by joint ``j``'s maximum (``sense`` +1) or minimum (-1) from ``starts``
    plus seeded perturbations. A minimum stops once :data:`DEEP_ENOUGH` below the bound that
    ``ranges`` already gives (so the maxima go first)."""
    af0 = af_initial if af_initial is not None else p.verify(motion, motion.initial_x()).af
    stop = _min_stop(ranges, p.T_n_h, j, sense)
    (ranges.hi_searched if sense > 0 else ranges.lo_searched)[j] = True
    for x0 in _joint_starts(p, motion, j, sense, starts, perturbed, seed):
        if sense < 0 and ranges.lo[j] < stop:
            break  # a minimum this deep decides nothing more: skip the other starts
        reach_from(p, motion, j, sense, x0, ranges, af0, stop)


class _Rounds:
    """The lazy ranges' searches one start at a time (:func:`reachable`): ``next(j, sense)``
    runs joint ``j``'s next start; ``left`` says whether any start of it is left."""

    def __init__(self, p, motion, starts, ranges, perturbed, seed, af_initial):
        self.p, self.motion, self.starts, self.ranges = p, motion, starts, ranges
        self.perturbed, self.seed, self.af0 = perturbed, seed, af_initial
        self.queue: dict = {}

    def _queue(self, j: int, sense: float) -> list:
        key = (j, sense > 0)
        if key not in self.queue:
            self.queue[key] = _joint_starts(self.p, self.motion, j, sense, self.starts,
                                            self.perturbed, self.seed)
        return self.queue[key]

    def left(self, j: int, sense: float) -> bool:
        q = self._queue(j, sense)
        if sense < 0 and q and self.ranges.lo[j] < _min_stop(self.ranges, self.p.T_n_h, j, -1):
            q.clear()  # a minimum this deep decides nothing more: the other starts are skipped
        return bool(q)

    def next(self, j: int, sense: float) -> None:
        x0 = self._queue(j, sense).pop(0)
        reach_from(self.p, self.motion, j, sense, x0, self.ranges, self.af0,
                   _min_stop(self.ranges, self.p.T_n_h, j, sense))


def merged(base: JointRanges | None, parts: list[JointRanges]) -> JointRanges:
    """``base`` widened by ``parts`` (each started as a copy of ``base``, or all from the same
    witnesses if ``base`` is None); work counters add."""
    if base is None:
        n = parts[0].lo.size
        base = replace(copy.deepcopy(parts[0]), solves=0, iterations=0, wall_s=0.0,
                       lo_starts=[0] * n, hi_starts=[0] * n)
    out = copy.deepcopy(base)
    for r in parts:
        for j in range(out.lo.size):
            if r.hi[j] > out.hi[j]:
                out.hi[j], out.hi_x[j] = r.hi[j], r.hi_x[j]
            if r.lo[j] < out.lo[j]:
                out.lo[j], out.lo_x[j] = r.lo[j], r.lo_x[j]
            out.lo_searched[j] |= r.lo_searched[j]
            out.hi_searched[j] |= r.hi_searched[j]
            out.lo_starts[j] += r.lo_starts[j] - base.lo_starts[j]
            out.hi_starts[j] += r.hi_starts[j] - base.hi_starts[j]
        if r.closest_ratio < out.closest_ratio:
            out.closest_ratio, out.closest_af, out.closest_x = (r.closest_ratio, r.closest_af,
                                                                r.closest_x)
        out.closest_starts += r.closest_starts - base.closest_starts
        if r.ceiling_level < out.ceiling_level:
            out.ceiling_level, out.ceiling_af, out.ceiling_x = (r.ceiling_level, r.ceiling_af,
                                                                r.ceiling_x)
        out.ceiling_starts += r.ceiling_starts - base.ceiling_starts
        out.closest_converged |= r.closest_converged
        out.solves += r.solves - base.solves
        out.iterations += r.iterations - base.iterations
        out.wall_s += r.wall_s - base.wall_s
    return out


def reachable(p: Problem, motion: SplineMotion, starts: list, *,
              perturbed: int = PERTURBED_STARTS, seed: int = 0, af_initial=None,
              minima: bool = True, lazy: bool = False, witnesses=()) -> JointRanges:
    """Each joint's AF range from ``starts`` (motions x) plus seeded perturbations: every
    maximum, then every minimum, in one process (a design search runs the
    :func:`reach_joint` calls as separate tasks instead).

    ``lazy`` (an auto-m case) searches only what decides, one start at a time: first the bound,
    ``min_j hi_j / T_n,j`` -- the joint lowest so far gets its next start, then the lowest
    again, until it is one searched from every start (a joint left out, or searched from fewer
    starts, lies above the bound, and more starts could only raise it further) -- then,
    likewise, the joint whose minimum is highest, until the ranges met overlap. An overlap of
    the motions met is an overlap, so "not found" is then decided; when they still do not overlap, the highest minimum and the bound are both
    extremes searched from every start, and "impossible" compares exactly those two. (Until
    issue 15's second pass every other extreme was searched too: Panda at m = 31, over 20 min.)
    ``minima=False`` stops after the bound (a found case: its mode shows the overlap).
    ``JointRanges.hi_searched`` / ``lo_searched`` say what was searched. UR5 + 4 kg at 2 s,
    found at m = 17: 2 of 6 joints maximised, 27 SLSQP runs instead of 101. ``witnesses``:
    more motions that widen the ranges without being starts (a lower m's extremes, carried)."""
    ranges = witnessed(p, motion, list(starts) + list(witnesses))
    if af_initial is None:
        af_initial = p.verify(motion, motion.initial_x()).af
    if lazy or not minima:
        _lazy(ranges, p.T_n_h, _Rounds(p, motion, starts, ranges, perturbed, seed, af_initial),
              minima)
        return ranges
    # maxima first: they set the depth a minimum needs
    for sense in (1.0, -1.0):
        for j in range(motion.n):
            if not (ranges.hi_searched if sense > 0 else ranges.lo_searched)[j]:
                reach_joint(p, motion, j, sense, starts, ranges, perturbed=perturbed, seed=seed,
                            af_initial=af_initial)
    return ranges


def _lazy(ranges: JointRanges, T_n, rounds: _Rounds, minima: bool) -> None:
    """The lazy searches of :func:`reachable`: the bound, then (``minima``) the highest
    minimum until the ranges met overlap or it was searched from every start of ``rounds``."""
    _lazy_bound(ranges, T_n, rounds)
    while minima:
        j = int(np.argmax(ranges.lo / T_n))
        if ranges.lo[j] / T_n[j] <= ranges.level_bound(T_n)[0] or not rounds.left(j, -1.0):
            return
        rounds.next(j, -1.0)
        _lazy_bound(ranges, T_n, rounds)  # the motions met may have moved the bound


def _lazy_bound(ranges: JointRanges, T_n, rounds: _Rounds) -> None:
    """One more start for the lowest joint's maximum, until the lowest is one searched from
    every start. More starts for a joint above it could only raise that joint, never the bound
    (the minimum over joints), so the bound is the one every start of every joint would give
    (up to the motions met on the way, which widen every joint)."""
    while True:
        j = int(np.argmin(ranges.hi / T_n))  # -inf (nothing feasible met) first
        if not rounds.left(j, 1.0):
            return
        rounds.next(j, 1.0)


def closest(p: Problem, motion: SplineMotion, starts: list, ranges: JointRanges, *,
            maxiter: int = MAXITER) -> None:
    """How close to equal life the joints come together: :class:`Band` from each start, the
    narrowest verified result kept in ``ranges.closest_*`` (the starts themselves count when
    they are within every limit); every such motion also widens the joints' ranges (seed 2's
    UR10 case08: the band's motion had the elbow at AF 0.00346, below its searched minimum
    0.00423). The joint ranges say where each joint can go alone; this says whether they can go
    there at once. Panda case01 of the robustness benchmark (seed 1), from
    the uniform motion: m = 17, 5.6x apart after 554 iterations (9 s); m = 31, 1.92x after 1036
    (63 s), while 250 iterations left it 7.8x apart and not converged: hence the full limit."""
    for x0 in starts:
        ranges.met(x0, p.verify(motion, x0), p.T_n_h)
        case = p.optimize(motion, [Band], x0=x0, verify_drake=False, maxiter=maxiter)
        ranges.count(case)
        ranges.searched_together(case, p.T_n_h)


def ceiling(p: Problem, motion: SplineMotion, starts: list, ranges: JointRanges, *,
            maxiter: int = MAXITER) -> None:
    """How low every joint can be held at once: :class:`MinMax` from each start, the lowest
    verified result kept in ``ranges.ceiling_*`` (the starts count when within every limit).
    Once the ceiling is below :data:`APART` times the bound it cannot show the joints held
    apart (:meth:`JointRanges.held_apart`), so the searches stop there."""
    if not np.all(np.isfinite(ranges.hi)):
        return  # a joint with no motion within every limit: no bound to compare with
    stop = APART * ranges.level_bound(p.T_n_h)[0]
    for x0 in starts:
        ranges.met(x0, p.verify(motion, x0), p.T_n_h)
        if ranges.ceiling_level < stop:
            return
        case = p.optimize(motion, [MinMax.below(stop)], x0=x0, verify_drake=False,
                          maxiter=maxiter)
        ranges.count(case)
        ranges.ceiling_starts += 1
        ranges.met(case.x, case.verification, p.T_n_h)
