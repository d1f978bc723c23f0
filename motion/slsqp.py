"""SciPy's SLSQP on one objective of :mod:`motion.objective`, and the rules that end it early.

``solve`` records the objective and the per-joint AFs at every accepted iterate (Figs. 3-4) and
never raises on non-convergence. Besides SLSQP's own test a solve may end once its level
settled within every constraint (``settle``), once its iterates stopped moving outside them
(``stall``), or once its joints came no closer to equal life (``progress``); each rule's
measured reason is at its constant.
"""

from __future__ import annotations

import time
import warnings
from collections import deque
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize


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
