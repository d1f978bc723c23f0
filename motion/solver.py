"""The optimizer: stages solved in turn, each result verified at 1 ms and corrected.

``optimize`` runs :func:`motion.slsqp.solve` on the stages of a route (each warm-starts the
next), verifies the last one's motion at 1 ms (:func:`motion.verification.verify`), folds the
measured torque overshoot, AF quadrature error and clearance misses back into the next round,
and returns a :class:`CaseResult`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .collision import robot_scene
from .load import LoadModel
from .objective import Safeguards
from .robot import Robot
from .slsqp import SolveResult, solve
from .trajectory import SplineMotion
from .verification import Verification, drake_diff, sample_motion, verify


def _cv(a) -> float:
    a = np.asarray(a, dtype=float)
    return float(a.std() / a.mean())


CV_TARGET = 5e-4  # equal-life tolerance at 1 ms: half the paper's 0.1 % (Table 7)


@dataclass
class CaseResult:
    """One optimized test motion, after verification at 1 ms."""

    t_f_s: float
    objective: str
    x: np.ndarray
    solve: SolveResult
    verification: Verification
    af_initial: list[float]
    rounds: int
    T_n_h: np.ndarray
    alternatives: list[float] = field(default_factory=list)  # common AF of routes not taken

    @property
    def feasible(self) -> bool:
        return self.verification.feasible

    @property
    def t_accel_cv(self) -> float:
        """CV of the accelerated test times T_n,i / AF_i at 1 ms (what must be equal)."""
        return _cv(self.T_n_h / np.asarray(self.verification.af))

    @property
    def converged_equal(self) -> bool:
        """SLSQP converged and the joints' test times are equal within CV_TARGET."""
        return self.solve.converged and self.t_accel_cv <= CV_TARGET


# A correction round after the first (:func:`optimize`) starts at the round before's optimum,
# its limits and AFs rescaled by what the 1 ms check measured: there the settle window is at
# most this long.
# Robustness seed 21 case03 (Panda, m = 17): its six later Shortest rounds ran 19-63
# iterations, 2-5 s each, for levels within 0.1 % of their end after 0-6 iterations and within
# 0.01 % after 1-33. With 15, that case's design took 202 s against 209 s (both at once, the
# cores shared with three other runs), its level 0.02 % lower.
ROUND_SETTLE = 15

MAXITER = 500  # a solve's iteration limit unless its caller gives one
# A 1 ms clearance deficit up to this is what the coarse clearance grid missed between its
# samples, and is added to every pair's clearance in the next round; a larger one comes from a
# pair the solve did not constrain (only pairs near the clearance at its start are), which the
# re-solve constrains anyway as it starts there. Measured (docs/solvers_failing.md): misses of
# constrained pairs 0.1-2.5 mm; unconstrained pairs 70-150 mm inside, whose deficit added to
# every pair (asking 115-183 mm instead of 20) made the re-solve inconsistent: issue 15's
# failing set found 3 of 26 problems with this bound, 1 of 25 without.
CLEARANCE_MISS_MAX_M = 0.01


def optimize(robot: Robot, motion: SplineMotion, stages, T_n_h, safeguards, *, dt_s: float,
             x0=None, maxiter: int = MAXITER, max_rounds: int = 4, check_dt_s: float = 1e-3,
             verify_drake: bool = True, af_initial=None, settle: int = 0,
             stall: int = 0, progress: int = 0, af_dt_s: float | None = None) -> CaseResult:
    """Solve ``stages`` in turn (each warm-starts the next), verify at 1 ms, correct, repeat.

    The 10 ms grid (the paper's) misses torque peaks between samples and integrates Eq. (10)
    with an error of ~0.1-0.3 %. Rather than solving on a finer grid (5-10x the cost), each
    round measures both defects at 1 ms and re-solves the last stage with them folded in:
    torque (and torque-rate) limits scaled by the measured overshoot, and each joint's AF by its
    1 ms / grid ratio. Both change slowly with x, so one or two short warm-started rounds
    settle them. The result is named after the last stage. ``settle``, ``stall``,
    ``progress``: see :func:`solve`. ``af_dt_s``: the solve's AFs on that finer grid from the
    solve grid's dynamics (:mod:`motion.quadrature`), so that a solve ends equal at 1 ms too.
    """
    load = LoadModel(robot, motion, dt_s, af_dt_s=af_dt_s)
    T_n = np.asarray(T_n_h, dtype=float) * np.ones(motion.n)
    x = motion.initial_x() if x0 is None else np.asarray(x0, float)
    margin = np.asarray(safeguards.torque_margin, float) * np.ones(motion.n)
    rate = safeguards.torque_rate_max_Nm_s
    check = dict(torque_margin=margin, torque_rate_max_Nm_s=rate,
                 speed_margin=safeguards.speed_margin, dt_s=check_dt_s, drake=False)
    if af_initial is None:
        af_initial = verify(robot, motion, motion.initial_x(), **check).af
    runs = []
    for stage in stages[:-1]:
        runs.append(solve(stage(load, T_n, safeguards), x, maxiter=min(maxiter, 200),
                          stall=stall, progress=progress))
        x = runs[-1].x
    final = stages[-1]
    ones = np.ones(motion.n)
    af_ratio, tau_scale, rate_scale, avg_scale = ones, ones, ones, (ones, ones)
    base = Safeguards(margin, rate, robot.tau_avg_max_Nm, robot.speed_avg_max_rad_s,
                      safeguards.clearance_extra_m, safeguards.speed_margin)
    clear_extra, clear_times, named = 0.0, (), ()
    restarted, rounds, x_first, deep = False, 0, x, set()  # deep: pairs hit deep inside
    while rounds < max_rounds + restarted:
        rounds += 1
        guards = base.scaled(tau_scale, rate_scale, *avg_scale, clearance_extra_m=clear_extra,
                             clearance_times_s=clear_times, clearance_pairs=named)
        runs.append(solve(final(load, T_n / af_ratio, guards), x, maxiter=maxiter,
                          settle=settle if rounds == 1 else min(settle, ROUND_SETTLE),
                          stall=stall, progress=progress))
        x = runs[-1].x
        v = verify(robot, motion, x, **check)
        grid = load.evaluate(x, grad=False)
        af_ratio = np.asarray(v.af) / grid.af
        # average torque/speed: the solve's quadrature error, folded in like the AFs' (2e-4
        # aim). As the solve sees them: with AFs on a finer grid than the solve's, the solve
        # grid's own trapezoid sum (0.17 % above 1 ms on seed 25 case16's wrist_1) loosened the
        # limit that much, and the climb stopped 0.14 % over it in all four rounds.
        teq_grid, weq_grid = load.averages(grid)
        with np.errstate(divide="ignore", invalid="ignore"):
            avg_scale = tuple(np.where(one > 0, (1 - 2e-4) * g / one, 1.0) for g, one in
                              ((teq_grid, np.asarray(v.avg_torque_Nm)),
                               (weq_grid, np.asarray(v.avg_speed_rad_s))))
        averages_ok = bool(np.all(np.asarray(v.avg_torque_Nm) <= robot.tau_avg_max_Nm * (1 + 1e-5))
                           and np.all(np.asarray(v.avg_speed_rad_s)
                                      <= robot.speed_avg_max_rad_s * (1 + 1e-5)))
        # Joints whose grid peak sits on the (scaled) limit: rescale so that the 1 ms peak lands
        # just under the allowed torque. Relative to the current scale, so it does not compound.
        allowed = margin * robot.tau_max_Nm
        peak_1ms = np.asarray(v.peak_torque_ratio) * robot.tau_max_Nm
        bound = ((np.abs(grid.tau_Nm).max(axis=1) > allowed * tau_scale * (1 - 1e-3))
                 | (peak_1ms > allowed * (1 + 1e-5)))
        tau_scale = np.where(bound, tau_scale * allowed * (1 - 2e-4) / peak_1ms, tau_scale)
        if rate is not None:
            rate_1ms = np.asarray(v.peak_torque_rate_Nm_s)
            grid_rate = np.abs(np.diff(grid.tau_Nm, axis=1)).max(axis=1) / dt_s
            r_bound = ((grid_rate > np.asarray(rate) * rate_scale * (1 - 1e-3))
                       | (rate_1ms > np.asarray(rate) * (1 + 1e-5)))
            with np.errstate(divide="ignore", invalid="ignore"):
                rescaled = rate_scale * np.asarray(rate) * (1 - 2e-4) / rate_1ms
            rate_scale = np.where(r_bound, rescaled, rate_scale)
        # aim for no overshoot at all at 1 ms, not just within the 0.1 % verification tolerance
        torque_ok = bool(np.all(peak_1ms <= allowed * (1 + 1e-5)))
        if rate is not None:
            torque_ok &= bool(np.all(np.asarray(v.peak_torque_rate_Nm_s)
                                     <= np.asarray(rate) * (1 + 1e-5)))
        # clearance: what the 40 ms grid missed at 1 ms is added to the solve's clearance, and
        # the next rounds sample where it was missed (_missed_at)
        clear_ok = v.min_clearance_m is None or v.min_clearance_m >= v.clearance_required_m
        deficit_m = 0.0 if clear_ok else v.clearance_required_m - v.min_clearance_m
        if not clear_ok and runs[-1].converged and deficit_m <= CLEARANCE_MISS_MAX_M:
            clear_extra += deficit_m + 1e-4
        clear_times += _missed_at(v)
        equal = not final.equal_life or _cv(T_n / np.asarray(v.af)) <= CV_TARGET
        # A solve that went deep into an obstacle met a pair it did not constrain (only pairs
        # near the clearance at its start are: clearance_grid.ClearanceGrid). The next round starts
        # inside, so those pairs are constrained there; if that round too ends deep inside, the
        # rounds start once more from the first round's start, with every pair hit so far
        # constrained wherever it is. Robustness seed 27 case00 (UR5 2.95 kg at 5.9 s), m = 31,
        # equalize from the uniform motion: converged in 6.8 s with the payload 314 mm through
        # the floor, the re-solve from there (30 pairs constrained) ran 500 iterations, 197 s,
        # to 312 mm; from the start with the floor constrained it ended in 17 s, and the case,
        # not found before, was found at m = 59 (13 found cases of seed 27 unchanged). Restarting
        # at the first deep miss instead changed routes that the re-solve from inside had
        # brought out: seed 27 case20, UR5, shortest level -10.9 %, ranges' wall 20 -> 88 s.
        hit = _hit_pairs(v) if deficit_m > CLEARANCE_MISS_MAX_M else set()
        if hit and deep and not restarted and _clear_of(robot, motion, x_first, deep | hit,
                                                        check):
            named, x, restarted = tuple(sorted(deep | hit)), x_first, True
            continue
        deep |= hit
        # Otherwise one re-solve starts inside, only one: UR5 + 4 kg at 2 s, m = 10, stopped
        # with the payload 103 mm through the floor and three more re-solves (29 s of its
        # 88 s) did not get it out; a Panda maximisation spent 40 s on them, all ending the
        # same way.
        if (not runs[-1].converged and (clear_ok or rounds >= 2)) or (
                torque_ok and averages_ok and equal and clear_ok):
            break
    case = CaseResult(motion.t_f_s, final.name, x, _merge(runs), v, af_initial, rounds, T_n)
    return drake_checked(robot, motion, case, check_dt_s) if verify_drake else case


def _missed_at(v: Verification) -> tuple[float, ...]:
    """The times of the 1 ms clearance minima below the clearance (overall and per pair class),
    which the next round's clearance grid samples too: a sharp minimum falls between its 40 ms
    samples. Robustness seed 25 case06 (UR10, 5.6 s, m = 31): the forearm came 19.4 mm from the
    payload at t = 4.414 s with the grid's nearest sample 14 ms away at 24.9 mm (the distance's
    curvature there ~64 m/s^2), and three rounds raising every pair's clearance by the miss
    (3.3, then 4.1 mm) left it 0.6 mm short each time: the climb was thrown away."""
    return tuple(sorted({t for _, t in _too_close(v)}))


def _too_close(v: Verification) -> set:
    """(pair, time) of each 1 ms clearance minimum below the clearance, overall and per pair
    class (none if the clearance holds)."""
    if v.min_clearance_m is None or v.min_clearance_m >= v.clearance_required_m:
        return set()
    return {(v.clearance_pair, v.clearance_t_s)} | {
        (pair, t) for _, d, pair, t in v.clearance_by_class if d < v.clearance_required_m}


def _hit_pairs(v: Verification) -> set:
    """The pairs of the 1 ms clearance minima below the clearance (overall and per class)."""
    return {pair for pair, _ in _too_close(v)}


def _clear_of(robot: Robot, motion: SplineMotion, x, pairs, check: dict) -> bool:
    """Whether motion ``x`` keeps ``pairs`` (names) within :data:`CLEARANCE_MISS_MAX_M` of the
    clearance at ``check``'s step (what a round corrects), i.e. outside the obstacle."""
    scene = robot_scene(robot)
    s = motion.sample(x, motion.time_grid(check["dt_s"]))
    need = robot.geometry.workcell.clearance_m
    rows = [k for k, name in enumerate(scene.names) if name in pairs]
    return bool(rows) and bool(scene.distances(s.q_rad, rows).min() >= need - CLEARANCE_MISS_MAX_M)


def drake_checked(robot: Robot, motion: SplineMotion, case: CaseResult,
                  dt_s: float = 1e-3) -> CaseResult:
    """``case`` with the numpy-vs-Drake torque agreement on its ``dt_s`` trajectory filled in."""
    s, tau = sample_motion(robot, motion, case.x, dt_s)
    v = replace(case.verification, drake_max_rel_diff=drake_diff(robot, s, tau))
    return replace(case, verification=v)


def _merge(runs: list[SolveResult]) -> SolveResult:
    last = runs[-1]
    return SolveResult(last.x, last.converged, last.message,
                       sum(r.iterations for r in runs), sum(r.nfev for r in runs),
                       sum(r.njev for r in runs), sum(r.wall_s for r in runs),
                       [f for r in runs for f in r.history_objective],
                       [a for r in runs for a in r.history_af])
