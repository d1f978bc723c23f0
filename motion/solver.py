"""SLSQP driver and the 1 ms verification every solve gets.

``solve`` runs SciPy's SLSQP on an objective from :mod:`motion.objective`, recording the
objective and the per-joint AFs at every accepted iterate (Figs. 3-4). ``verify`` re-samples the
result at 1 ms and checks every limit; a limit exceeded by more than ``motion.limits.VIOLATION_TOLERANCE`` (0.1 %) makes
the case infeasible, and nothing is ever dropped silently.
"""

from __future__ import annotations

import time
import warnings
from collections import deque
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import minimize

from reliability.acceleration import acceleration_factor, trapezoid_weights

from .collision import check as clearance_check
from .collision import robot_scene
from .drake_model import DrakeInverseDynamics
from .limits import JOINT_LIMITS, Measured
from .limits import state as limit_state
from .load import LoadModel
from .objective import Safeguards
from .pin_dynamics import PinocchioDynamics
from .robot import Robot
from .trajectory import SplineMotion


@dataclass
class SolveResult:
    x: np.ndarray
    converged: bool
    message: str
    iterations: int
    nfev: int
    njev: int
    wall_s: float
    history_objective: list[float] = field(default_factory=list)
    history_af: list[list[float]] = field(default_factory=list)


class _Done(Exception):
    """Raised from SLSQP's callback when the objective says it has learnt what it needed."""


class _Stalled(Exception):
    """Raised from SLSQP's callback when its iterates stopped moving (``stall``)."""


# A level-maximising solve (``objective.settles``: Shortest, and Reach's searches of one AF)
# may stop once its level has settled: over ``settle`` iterations every iterate's s = log level
# stayed within SETTLE_GAIN (0.1 %), and the current one is within every constraint (each
# inequality row to its own "tol", 0.1 % of its limit: motion.objective.SETTLE_REL; equalities
# within SETTLE_EQ_TOL in log AF, i.e. 0.01 %; the stall rule below keeps SETTLE_TOL).
# SLSQP's own test (ftol on s) waits for its multipliers too: robustness seed 14 case06
# (Panda, m = 17), three Shortest routes reached their final level within 0.5 % by iterations
# 36, 90 and 117 of 101, 250 and 323. (The best iterate within the constraints alone is no
# test: on the paper robot at 5 s it stalled while infeasible iterates still climbed, and
# stopping there lost 2.9 %.)
SETTLE_GAIN = 1e-3
SETTLE_TOL = 1e-6
SETTLE_EQ_TOL = 1e-4
# A correction round after the first (:func:`optimize`) starts at the round before's optimum,
# its limits and AFs rescaled by what the 1 ms check measured: there the settle window is at
# most this long.
# Robustness seed 21 case03 (Panda, m = 17): its six later Shortest rounds ran 19-63
# iterations, 2-5 s each, for levels within 0.1 % of their end after 0-6 iterations and within
# 0.01 % after 1-33. With 15, that case's design took 202 s against 209 s (both at once, the
# cores shared with three other runs), its level 0.02 % lower.
ROUND_SETTLE = 15
# Any solve may stop, unconverged, once its iterates stopped moving outside its constraints:
# over ``stall`` iterations every iterate stayed within STALL_STEP (Euclidean, in z: radians
# and the log level) of the current one, which is not within every constraint (one that is, is
# for SLSQP's own test or the settle rule). SLSQP is then stuck at a point whose linearised
# constraints it cannot meet, and runs on to its iteration limit. Measured (robustness seed 17
# case09, UR10 with 2.45 kg at 5.0 s): three Shortest solves at m = 10 went back to their start
# (equal-life residual 1.84 in log AF, a limit 0.16 over) and sat there for 176-213 of their
# 250 iterations, 21 s each; 7 of the case's 53 solves would stop, 61 s of its 181 s; after the
# point where they would, no iterate moved more than 0.0018 nor the level more than 4e-4.
STALL_STEP = 1e-3
STALLED = "stopped: no iterate moved"  # how a stalled solve's message begins
# An equal-life solve (``objective.watches_spread``: Equalize, Shortest and the least-squares
# Spread, not the relaxations nor the band) may stop, unconverged, once its joints stopped
# coming together: over ``progress`` iterations the smallest spread ``max_i log a_i - min_i
# log a_i`` of its iterates shrank by less than PROGRESS_SHRINK, and is still above
# PROGRESS_NEAR (a solve nearer equal life is left to converge, or to motion.testmode's
# finishing). Unlike a stall its iterates move, but go nowhere: robustness seed 22 case07
# (Panda, 1.23 kg, 5.3 s), Equalize from the uniform motion at m = 10 ran 500 iterations, its
# best spread 7.4x at iteration 297 and 7.1x at 500, while its iterates wandered up to 50x.
# Recorded over seven seed-22 cases (2 not found at m = 10 and 17, 5 found; every solve's
# spread per iteration), a 60-iteration window with 5 % would have cut 47-51 % of the
# equal-life iterations of the two not found and 0-29 % of the found ones', none of them a
# solve that ended at equal life (best spread below 1e-3) after the cut.
PROGRESS_SHRINK = 0.05
PROGRESS_NEAR = 0.01
NO_PROGRESS = "stopped: the joints came no closer"  # how such a solve's message begins
UNFINISHED = ("Iteration limit", STALLED, NO_PROGRESS)  # stops a longer budget would have made


class StallWatch:
    """Whether the last ``n`` iterates (and the one before them) all lie within
    :data:`STALL_STEP` of the newest (``n`` = 0: never)."""

    def __init__(self, n: int):
        self.n, self.recent = n, deque(maxlen=n + 1)

    def stalled(self, z) -> bool:
        if not self.n:  # off: keep no copies
            return False
        self.recent.append(np.array(z, float))
        return bool(len(self.recent) > self.n and max(
            np.linalg.norm(zi - self.recent[-1]) for zi in self.recent) < STALL_STEP)


class ProgressWatch:
    """Whether the smallest spread of the iterates so far shrank by less than
    :data:`PROGRESS_SHRINK` over the last ``n`` iterates and is above :data:`PROGRESS_NEAR`
    (``n`` = 0: never)."""

    def __init__(self, n: int):
        self.n, self.best = n, deque(maxlen=n + 1)  # the smallest spread so far, per iterate

    def stuck(self, log_a) -> bool:
        if not self.n:
            return False
        spread = float(np.max(log_a) - np.min(log_a))
        self.best.append(min(spread, self.best[-1]) if self.best else spread)
        if len(self.best) <= self.n:
            return False
        now, before = self.best[-1], self.best[-self.n - 1]
        return bool(now > PROGRESS_NEAR and now > (1.0 - PROGRESS_SHRINK) * before)


def _within(cons, z, own: bool = False) -> bool:
    """Whether iterate ``z`` meets every constraint of ``cons`` (SciPy's dicts): each
    inequality row to SETTLE_TOL, or with ``own`` to its dict's "tol" (relative to its limit:
    motion.objective.SETTLE_REL), each equality to SETTLE_EQ_TOL."""
    for c in cons:
        v = np.asarray(c["fun"](z), float)
        tol = c.get("tol", SETTLE_TOL) if own else SETTLE_TOL
        if v.size and (np.any(v < -tol) if c["type"] == "ineq"
                       else np.max(np.abs(v)) > SETTLE_EQ_TOL):
            return False
    return True


def solve(objective, x0, *, maxiter: int = 500, ftol: float | None = None,
          settle: int = 0, stall: int = 0, progress: int = 0) -> SolveResult:
    """Minimize ``objective`` from ``x0`` with SLSQP; never raises on non-convergence.

    An objective may end a solve early at an accepted iterate (``objective.done(z)``, e.g. a
    per-joint minimum already far below anything that matters); that counts as converged. With
    ``settle`` > 0 an objective that ``settles`` ends at an iterate within every constraint
    once its level moved less than :data:`SETTLE_GAIN` over ``settle`` iterations; that counts
    as converged too (its message says so). With ``stall`` > 0 a solve whose iterates stayed
    within :data:`STALL_STEP` of the current one over ``stall`` iterations, and which is not
    within every constraint, ends there, unconverged (its message says so). With ``progress``
    > 0 an objective that ``watches_spread`` ends, unconverged, once its joints came no closer
    over ``progress`` iterations (:class:`ProgressWatch`).
    """
    load = objective.load
    z0 = objective.initial(x0)
    hist_f, hist_af, last = [], [], [z0]
    watch = StallWatch(stall)
    spread = ProgressWatch(progress if getattr(objective, "watches_spread", False) else 0)
    done = getattr(objective, "done", None)
    cons = objective.constraints()
    settle = settle if getattr(objective, "settles", False) else 0
    what = getattr(objective, "settles_on", "level")  # what settled, for the message

    def callback(z):
        hist_f.append(float(objective.fun(z)))
        e = load.evaluate(objective.x_of(z), grad=False)
        hist_af.append(e.af.tolist())
        last[0] = z
        if done is not None and len(hist_f) > 1 and done(z):
            raise _Done(objective.done_message)
        if settle and len(hist_f) > settle:
            recent = hist_f[-settle - 1:]  # every iterate of the window, within the limits or not
            if max(recent) - min(recent) < SETTLE_GAIN and _within(cons, z, own=True):
                raise _Done(f"stopped: the {what} moved less than {100 * SETTLE_GAIN:g} % in "
                            f"{settle} iterations, within every constraint")
        if watch.stalled(z) and not _within(cons, z):
            raise _Stalled(f"{STALLED} more than {STALL_STEP:g} in {stall} iterations, "
                           "outside the constraints (SLSQP stalled)")
        if spread.n and spread.stuck(objective.log_a(e)):
            raise _Stalled(f"{NO_PROGRESS} in {progress} iterations (still "
                           f"{np.exp(spread.best[-1]):.3g}x apart at best)")

    callback(z0)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        # SLSQP clips its own line-search points to the bounds and says so; nothing to act on
        warnings.filterwarnings("ignore", "Values in x were outside bounds", RuntimeWarning)
        try:
            res = minimize(objective.fun, z0, jac=objective.jac, method="SLSQP",
                           bounds=objective.bounds(), constraints=cons,
                           callback=callback,
                           options={"maxiter": maxiter, "ftol": ftol or objective.ftol})
        except (_Done, _Stalled) as stop:
            n = len(hist_f) - 1
            return SolveResult(np.asarray(objective.x_of(last[0])), isinstance(stop, _Done),
                               str(stop), n, n, n, time.perf_counter() - t0, hist_f, hist_af)
    wall = time.perf_counter() - t0
    # SciPy's own counts of objective and gradient calls (each also runs the constraints)
    return SolveResult(np.asarray(objective.x_of(res.x)), bool(res.success), str(res.message),
                       int(res.nit), int(res.nfev), int(getattr(res, "njev", 0) or 0), wall,
                       hist_f, hist_af)


CLEARANCE_SLACK_M = 1e-6  # distance noise of the queries is ~3e-8 m (motion/collision.py)


@dataclass(frozen=True)
class Verification:
    """Limits and AFs of a motion re-sampled at ``dt_s`` (1 ms)."""

    dt_s: float
    af: list[float]
    peak_torque_ratio: list[float]
    peak_speed_ratio: list[float]
    angle_margin_deg: list[float]
    peak_torque_rate_Nm_s: list[float]
    peak_acceleration_rad_s2: list[float]
    peak_jerk_rad_s3: list[float]
    avg_torque_Nm: list[float]  # equivalent torque, Eq. (8): the catalogues' "average torque"
    avg_speed_rad_s: list[float]  # Eq. (9)
    violations: list[str]
    active_limits: list[str]
    drake_max_rel_diff: float
    # smallest signed distance of the checked pairs (None: the robot has no collision geometry)
    min_clearance_m: float | None = None
    clearance_pair: str | None = None
    clearance_t_s: float | None = None
    clearance_required_m: float | None = None
    clearance_pairs_checked: int = 0
    # per class of checked pair (motion.collision.PAIR_CLASSES): (class, min, pair, t)
    clearance_by_class: tuple = ()

    @property
    def feasible(self) -> bool:
        return not self.violations


def _drake_diff(robot: Robot, s, tau) -> float:
    """Largest |fast path - Drake| torque on the samples, relative to Drake's largest."""
    ref = DrakeInverseDynamics(robot).torques(s.q_rad, s.qd_rad_s, s.qdd_rad_s2)
    return float(np.max(np.abs(ref - tau)) / np.max(np.abs(ref)))


def sample_motion(robot: Robot, motion: SplineMotion, x, dt_s: float):
    """Samples and fast-path (Pinocchio) torques (N, K) of a motion on a ``dt_s`` grid."""
    s = motion.sample(x, motion.time_grid(dt_s))
    tau = PinocchioDynamics(robot.chain).torques(s.q_rad, s.qd_rad_s, s.qdd_rad_s2)
    return s, tau


def averages(qd, tau, alpha, dt_s: float):
    """Equivalent (average) torque, Eq. (8), and average speed, Eq. (9), per joint; a joint at
    rest has both 0."""
    w = trapezoid_weights(qd.shape[1], dt_s)
    S1 = np.abs(qd) @ w
    Sa = (np.abs(qd) * np.abs(tau) ** np.asarray(alpha, float)[:, None]) @ w
    with np.errstate(divide="ignore", invalid="ignore"):
        teq = np.where(S1 > 0, (Sa / S1) ** (1.0 / np.asarray(alpha, float)), 0.0)
    return teq, S1 / ((qd.shape[1] - 1) * dt_s)


def verify(robot: Robot, motion: SplineMotion, x, *, torque_margin, torque_rate_max_Nm_s=None,
           speed_margin=None, dt_s: float = 1e-3, drake: bool = True) -> Verification:
    """Every limit of :data:`motion.limits.JOINT_LIMITS` at ``dt_s`` (torque cap times the
    margin, speed, torque rate, the gearbox's momentary maximum, average torque and speed,
    angle), and the clearance; a share of a bound above 1 + ``VIOLATION_TOLERANCE`` is a
    violation."""
    s, tau = sample_motion(robot, motion, x, dt_s)
    af = acceleration_factor(s.qd_rad_s, tau, robot.alpha, robot.tau_rate_Nm,
                             robot.speed_rate_rad_s, dt_s)
    teq, weq = averages(s.qd_rad_s, tau, robot.alpha, dt_s)
    tau_ratio = np.abs(tau).max(axis=1) / robot.tau_max_Nm
    speed_ratio = np.abs(s.qd_rad_s).max(axis=1) / robot.qd_max_rad_s
    margin = np.minimum(s.q_rad.min(axis=1) - robot.q_min_rad, robot.q_max_rad - s.q_rad.max(axis=1))
    rate = np.abs(np.diff(tau, axis=1)).max(axis=1) / dt_s
    allowed_tau = np.asarray(torque_margin, float)
    rate_max = (np.full(robot.dof, np.inf) if torque_rate_max_Nm_s is None
                else np.asarray(torque_rate_max_Nm_s, float))
    qdd_peak = np.abs(s.qdd_rad_s2).max(axis=1)
    # the cubic's jerk is constant per knot span: its value at the samples is exact
    jerk_peak = np.abs(motion.control_points(x) @ motion.basis(s.t_s, 3).T).max(axis=1)
    violations, active = [], []
    finite = [np.all(np.isfinite(a), axis=1) for a in (s.q_rad, s.qd_rad_s, tau)]
    measured = Measured(tau_ratio, allowed_tau * np.ones(robot.dof), speed_ratio, rate, rate_max,
                        np.abs(tau).max(axis=1), robot.tau_momentary_Nm, teq,
                        robot.tau_avg_max_Nm, weq, robot.speed_avg_max_rad_s, margin,
                        robot.q_max_rad - robot.q_min_rad,
                        np.ones(robot.dof) if speed_margin is None
                        else np.asarray(speed_margin, float) * np.ones(robot.dof),
                        qdd_peak, robot.qdd_max_rad_s2, jerk_peak, robot.qddd_max_rad_s3)
    for i, j in enumerate(robot.joints):
        if not all(f[i] for f in finite):  # NaN compares False below: never let it pass
            violations.append(f"{j.name} motion or torque is not finite")
            continue
        for lim in JOINT_LIMITS:
            share, text = lim.used(measured, i)
            st = limit_state(share)
            if st == "viol":
                violations.append(f"{j.name} {lim.name} {text}")
            elif st == "active":
                active.append(f"{j.name} {lim.name}")
    clear = {}
    scene = robot_scene(robot)
    if scene is not None:
        need = robot.geometry.workcell.clearance_m
        c = clearance_check(scene, s.q_rad, s.t_s, need)
        clear = dict(min_clearance_m=c.min_m, clearance_pair=c.pair, clearance_t_s=c.t_s,
                     clearance_required_m=need, clearance_pairs_checked=c.pairs_checked,
                     clearance_by_class=c.by_class)
        if c.min_m < need - CLEARANCE_SLACK_M:
            violations.append(f"clearance {c.pair} {1000 * c.min_m:.1f} mm at t = {c.t_s:.3f} s "
                              f"(required {1000 * need:.1f} mm)")
        elif c.min_m < need + 1e-3:
            active.append(f"clearance {c.pair}")
    drake_diff = _drake_diff(robot, s, tau) if drake else float("nan")
    return Verification(dt_s, af.tolist(), tau_ratio.tolist(), speed_ratio.tolist(),
                        np.degrees(margin).tolist(), rate.tolist(), qdd_peak.tolist(),
                        jerk_peak.tolist(), teq.tolist(), weq.tolist(),
                        violations, active, drake_diff, **clear)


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
        # near the clearance at its start are: collision.ClearanceGrid). The next round starts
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
    v = replace(case.verification, drake_max_rel_diff=_drake_diff(robot, s, tau))
    return replace(case, verification=v)


def _merge(runs: list[SolveResult]) -> SolveResult:
    last = runs[-1]
    return SolveResult(last.x, last.converged, last.message,
                       sum(r.iterations for r in runs), sum(r.nfev for r in runs),
                       sum(r.njev for r in runs), sum(r.wall_s for r in runs),
                       [f for r in runs for f in r.history_objective],
                       [a for r in runs for a in r.history_af])
