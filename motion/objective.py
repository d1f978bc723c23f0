"""The two test-motion objectives and their constraints, in SciPy-SLSQP form, Eqs. (16)-(36).

Both optimize over the interior control points x (Eq. 27) with the angle bounds (Eq. 30) and the
speed limits as linear inequalities on control-point differences (Eqs. 29-33). What has to be
equal across joints is the accelerated test time ``T_accel,i = T_n,i / AF_i`` (Eq. 11); both
objectives therefore work on ``a_i = AF_i / T_n,i`` (with equal T_n this is the paper's AF_i).

* :class:`Equalize` -- the paper: ``log AM(a) - log GM(a)`` (Eq. 16) plus the quadratic torque
  overrun penalty ``integral rho^T rho dt`` (Eqs. 28, 36), with Eq. (15) as constraints.
* :class:`Shortest` -- the shortest equal-life test: maximize the common level ``s`` with
  ``log a_i(x) = s`` for every joint and hard torque limits at every sample. See its docstring.

Safeguards (both): torque limit ``L_i = margin_i * tau_max,i`` and, optionally, a bound on the
torque rate ``|tau_{k+1} - tau_k| / dt``, a hard linearised constraint in both objectives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .clearance_grid import ClearanceGrid
from .collision import robot_scene
from .limits import VIOLATION_TOLERANCE
from .load import LoadEval, LoadModel
from .trajectory import peak_windows

# How far outside a row an iterate may be for the settle rule to call it within every
# constraint (motion.slsqp.solve's ``settle``), relative to the row's limit: the 1 ms
# verification's own tolerance (motion.limits.VIOLATION_TOLERANCE), which still decides every
# result. Each builder below puts it, in the row's unit, in its dict's "tol" (SciPy ignores the
# key). An absolute 1e-6 in every unit kept a bound search at m = 31 from settling: UR5 + 4 kg
# at 2 s, its iterates flat within 0.1 % from about iteration 120 sat 4-5e-4 N m outside their
# torque rows (caps 28-150 N m) and 4-5e-4 outside the average-torque row (log): 895 iterations,
# 64.6 s of the case's 123 s; 1e-4 of each limit 675 iterations, 1e-3 422, the bound the same.
# Paired on five found cases of robustness seed 30 (old and new side by side, 2 cores): see
# docs/benchmarks.md.
SETTLE_REL = VIOLATION_TOLERANCE
# The clearance rows' own (m): ten times the 1 ms check's slack
# (motion.verification.CLEARANCE_SLACK_M); a deficit the 1 ms check finds is added to the
# clearance in the next correction round.
SETTLE_CLEARANCE_M = 1e-5


@dataclass(frozen=True)
class Safeguards:
    """Per-joint torque margin (fraction of tau_max), optional torque-rate bound [N m/s], and
    the gearbox catalogue's limits on the average (equivalent, Eq. 8) torque and the average
    output speed (Eq. 9). ``inf`` entries (or None) mean "no bound"."""

    torque_margin: np.ndarray
    torque_rate_max_Nm_s: np.ndarray | None = None
    avg_torque_max_Nm: np.ndarray | None = None
    avg_speed_max_rad_s: np.ndarray | None = None
    clearance_extra_m: float = 0.0  # added to the work cell's clearance inside the solve
    # allowed fraction of q̇_max (a safety controller's speed limit below the robot's); None: 1
    speed_margin: np.ndarray | None = None
    # times [s] the solve's clearance grid samples besides its own (motion.solver.optimize)
    clearance_times_s: tuple[float, ...] = ()
    # pairs (motion.collision names) the solve constrains wherever they start
    clearance_pairs: tuple[str, ...] = ()

    def scaled(self, tau=1.0, rate=1.0, avg_torque=1.0, avg_speed=1.0,
               clearance_extra_m: float = 0.0, clearance_times_s=(),
               clearance_pairs=()) -> "Safeguards":
        """The same safeguards with each limit multiplied by a per-joint factor (and the
        clearance raised by ``clearance_extra_m``, sampled at ``clearance_times_s`` too, and
        ``clearance_pairs`` constrained wherever they start)."""
        def mul(v, f):
            return None if v is None else np.asarray(v, float) * f
        return Safeguards(np.asarray(self.torque_margin, float) * tau,
                          mul(self.torque_rate_max_Nm_s, rate),
                          mul(self.avg_torque_max_Nm, avg_torque),
                          mul(self.avg_speed_max_rad_s, avg_speed),
                          self.clearance_extra_m + clearance_extra_m, self.speed_margin,
                          tuple(self.clearance_times_s) + tuple(clearance_times_s),
                          tuple(self.clearance_pairs) + tuple(clearance_pairs))


def _finite_or_none(v):
    return None if v is None or not np.any(np.isfinite(v)) else np.asarray(v, dtype=float)


def _windows(n_samples: int, n_windows: int) -> list[np.ndarray]:
    return [w for w in np.array_split(np.arange(n_samples), n_windows) if w.size]


def padded(windows) -> np.ndarray:
    """Windows (index arrays) as one (W, L) array, each padded with copies of its first index:
    a copy never beats the window's own maximum, and np.argmax takes the first of equal values,
    so every window's peak is the same sample as with the window alone."""
    size = max(len(w) for w in windows)
    return np.stack([np.concatenate([w, np.full(size - len(w), w[0])]) for w in windows])


def peak_constraint(values, jac, limit, windows):
    """``limit_i - max_{k in w} |v_ik|`` per joint i and window w, and its Jacobian.

    One constraint per window instead of per sample: SLSQP's cost grows steeply with the number
    of constraints (t_f = 2 s, 2412 per-sample torque rows: 41 ms per SLSQP call, 85 % of the
    solve). Inside a window the binding sample is the peak of a smooth curve, so the windowed
    maximum is continuous and its gradient is the peak sample's (envelope theorem).
    ``windows``: index arrays, or :func:`padded` ones. ``jac``: (N, K, nx), or a function of
    ``(rows, peak_idx)`` that returns the Jacobian's rows at the peaks only (N, W, nx).
    """
    idx = windows if isinstance(windows, np.ndarray) else padded(windows)
    n = values.shape[0]
    # (N, W, L) -> each window's peak sample, one vectorised argmax (a list over windows took
    # 0.57 s of an 8.8 s m = 17 Panda solve, profiled; with this and the rate Jacobian below
    # that solve took 5.5 s against 6.6 s, median of three, unprofiled)
    at = np.argmax(np.abs(values[:, idx]), axis=2)
    peak_idx = idx[np.arange(idx.shape[0]), at]  # (N, W)
    rows = np.arange(n)[:, None]
    v = values[rows, peak_idx]  # (N, W)
    fun = (np.asarray(limit, float)[:, None] - np.abs(v)).ravel()
    if jac is None:
        return fun, None
    J = jac(rows, peak_idx) if callable(jac) else jac[rows, peak_idx]
    return fun, (-np.sign(v)[..., None] * J).reshape(-1, J.shape[-1])


class _Base:
    """What both objectives share: variables, bounds, linear speed limits, torque-rate bounds."""

    name = ""

    def __init__(self, load: LoadModel, T_n_h, safeguards: Safeguards):
        self.load = load
        robot, motion = load.robot, load.motion
        self.n, self.nf = motion.n, motion.n_free
        self.log_Tn = np.log(np.asarray(T_n_h, dtype=float) * np.ones(self.n))
        self.tau_limit = np.asarray(safeguards.torque_margin, float) * robot.tau_max_Nm
        self.rate_limit = _finite_or_none(safeguards.torque_rate_max_Nm_s)
        # the gearbox's own limits unless the caller passes (corrected) ones
        self.avg_torque_limit = _finite_or_none(robot.tau_avg_max_Nm if safeguards.avg_torque_max_Nm
                                                is None else safeguards.avg_torque_max_Nm)
        self.avg_speed_limit = _finite_or_none(robot.speed_avg_max_rad_s
                                               if safeguards.avg_speed_max_rad_s is None
                                               else safeguards.avg_speed_max_rad_s)
        qd_max = robot.qd_max_rad_s if safeguards.speed_margin is None else \
            robot.qd_max_rad_s * np.asarray(safeguards.speed_margin, float)
        self.A, self.b, self.c = motion.speed_constraint(qd_max)
        # the robot's own acceleration and jerk limits: linear too, exact at the knots
        rows = [motion.derivative_constraint(order, lim, qd_max) for order, lim in
                ((2, robot.qdd_max_rad_s2), (3, robot.qddd_max_rad_s3)) if np.isfinite(lim).any()]
        if rows:
            self.A, self.b, self.c = (np.concatenate([v] + [r[i] for r in rows])
                                      for i, v in enumerate((self.A, self.b, self.c)))
        # peak windows: WINDOWS_PER_SPAN per knot span, whatever t_f and dt
        spans = motion.m - motion.k
        self.windows = _windows(load.t_s.size, peak_windows(spans, self.WINDOWS_PER_SPAN))
        self.padded_windows = padded(self.windows)
        self.x_lo = np.repeat(robot.q_min_rad, self.nf)
        self.x_hi = np.repeat(robot.q_max_rad, self.nf)
        scene = robot_scene(robot)
        self.clearance = None if scene is None else ClearanceGrid(
            scene, motion, load.dt_s, robot.geometry.workcell.clearance_m
            + safeguards.clearance_extra_m, safeguards.clearance_times_s,
            safeguards.clearance_pairs)

    n_extra = 1  # the common level s = log a_i, after x
    equal_life = True  # a result must have equal accelerated test times
    # its solves aim at equal life: they may stop once the joints came no closer
    # (motion.slsqp.ProgressWatch)
    watches_spread = True
    WINDOWS_PER_SPAN = 4
    ftol = 1e-12  # SLSQP's objective tolerance; the AM/GM ratio must reach ~CV^2/2 << 1e-6

    def x_of(self, z) -> np.ndarray:
        return np.asarray(z)[: self.n * self.nf]

    def bounds(self):
        lo = np.concatenate([self.x_lo, np.full(self.n_extra, -np.inf)])
        hi = np.concatenate([self.x_hi, np.full(self.n_extra, np.inf)])
        return list(zip(lo, hi))

    def _pad(self, Jx):
        """Jacobian w.r.t. x, padded with zero columns for the extra variables."""
        return np.hstack([Jx, np.zeros((Jx.shape[0], self.n_extra))])

    def linear_constraints(self):
        A = self._pad(self.A)
        jac = np.vstack([-A, A])  # constant

        def fun(z):
            d = self.A @ self.x_of(z) + self.b
            return np.concatenate([self.c - d, self.c + d])

        tol = SETTLE_REL * np.concatenate([self.c, self.c])
        return [{"type": "ineq", "fun": fun, "jac": lambda z: jac, "tol": tol}]

    def rate_constraints(self):
        """``L_rate - |d tau/dt|`` >= 0, forward differences on the solve grid, windowed peaks."""
        if self.rate_limit is None:
            return []
        joints = np.flatnonzero(np.isfinite(self.rate_limit))
        dt = self.load.dt_s
        K = self.load.t_s.size
        windows = [w[w < K - 1] for w in self.windows]
        windows = padded([w for w in windows if w.size])

        def evaluate(z, grad):
            e = self.load.evaluate(self.x_of(z), grad=grad)
            d = np.diff(e.tau_Nm[joints], axis=1) / dt
            # the forward differences' Jacobian at the peaks only (np.diff of the whole
            # (N, K, nx) Jacobian was 3 % of a solve); the same arithmetic, so the same bits
            dd = (lambda r, k: (e.dtau_dx[joints[r], k + 1] - e.dtau_dx[joints[r], k]) / dt) \
                if grad else None
            return peak_constraint(d, dd, self.rate_limit[joints], windows)

        return [{"type": "ineq", "fun": lambda z: evaluate(z, False)[0],
                 "jac": lambda z: self._pad(evaluate(z, True)[1]),
                 "tol": SETTLE_REL * float(np.min(self.rate_limit[joints]))}]

    def average_constraints(self):
        """Catalogue limits on the average torque and speed: ``log T_lim - log tau_eq >= 0``
        and ``1 - omega_eq / omega_lim >= 0`` for the joints that have them (Eqs. 8-9)."""
        load, out = self.load, []
        if self.avg_torque_limit is not None:
            jt = np.flatnonzero(np.isfinite(self.avg_torque_limit))
            log_lim = np.log(self.avg_torque_limit[jt])
            a = self.load.alpha[jt]

            def log_teq(z, grad):
                e = load.evaluate(self.x_of(z), grad=grad)
                S1, dS1 = load.speed_integral(e, grad)
                val = (np.log(e.af[jt] / load.af_scale[jt]) - np.log(S1[jt])) / a
                if not grad:
                    return val
                return ((e.daf_dx[jt] / e.af[jt, None] - dS1[jt] / S1[jt, None]) / a[:, None])

            out.append({"type": "ineq", "fun": lambda z: log_lim - log_teq(z, False),
                        "jac": lambda z: self._pad(-log_teq(z, True)), "tol": SETTLE_REL})
        if self.avg_speed_limit is not None:
            js = np.flatnonzero(np.isfinite(self.avg_speed_limit))
            scale = 1.0 / (load.motion.t_f_s * self.avg_speed_limit[js])

            def speed(z, grad):
                S1, dS1 = load.speed_integral(load.evaluate(self.x_of(z), grad=grad), grad)
                return (S1[js] * scale) if not grad else dS1[js] * scale[:, None]

            out.append({"type": "ineq", "fun": lambda z: 1.0 - speed(z, False),
                        "jac": lambda z: self._pad(-speed(z, True)), "tol": SETTLE_REL})
        return out

    def clearance_constraints(self):
        """``d_p,w - clearance >= 0``: per checked pair p and window w of the coarse clearance
        grid, the smallest signed distance (:class:`motion.clearance_grid.ClearanceGrid`)."""
        if self.clearance is None:
            return []
        grid = self.clearance
        return [{"type": "ineq", "fun": lambda z: grid.values(self.x_of(z)),
                 "jac": lambda z: self._pad(grid.jacobian(self.x_of(z))),
                 "tol": SETTLE_CLEARANCE_M}]

    def log_a(self, e: LoadEval) -> np.ndarray:
        return np.log(e.af) - self.log_Tn

    level_type = "eq"

    def level_constraints(self):
        """``log a_i(x) - s = 0`` for every joint: equal accelerated test times (Eq. 15)."""
        def fun(z):
            return self.log_a(self.load.evaluate(self.x_of(z), grad=False)) - z[-1]

        def jac(z):
            e = self.load.evaluate(self.x_of(z), grad=True)
            return np.hstack([e.daf_dx / e.af[:, None], -np.ones((self.n, 1))])

        return [{"type": self.level_type, "fun": fun, "jac": jac}]

    def constraints(self):
        return (self.level_constraints() + self.linear_constraints() + self.rate_constraints()
                + self.average_constraints() + self.clearance_constraints())

    def initial(self, x0):
        e = self.load.evaluate(np.asarray(x0, float), grad=False)
        return np.concatenate([x0, [float(np.mean(self.log_a(e)))]])


class Equalize(_Base):
    """Paper's objective, Eq. (28): ``log(mean a) - mean(log a) + integral rho^T rho dt``.

    ``rho`` (Eq. 36) is the torque overrun in N m beyond ``L_i``; it is integrated with the
    same trapezoidal weights as the AF. The torque limit is soft here, as in the paper; the 1 ms
    verification afterwards reports any overrun it leaves.

    Beyond the paper, the condition the objective's global minimum stands for (Eq. 15,
    ``log a_i = s`` for all i) is also imposed as equality constraints. SLSQP meets linearised
    equalities with Newton-like steps, while on the AM/GM ratio alone its quasi-Newton descent
    stalls: from the uniform start at t_f = 10 s it stopped "successfully" at log(AM/GM) = 0.062
    (CV 30 %) after 481 iterations, and at t_f = 8 s it needed 157-244 iterations (SciPy
    1.17);
    with the constraints every t_f in 2-10 s converges in 9-63 iterations (``make bench``).
    """

    name = "equalize"

    def _overrun(self, tau):
        L = self.tau_limit[:, None]
        return np.maximum(0.0, tau - L) - np.maximum(0.0, -L - tau)  # signed rho

    def fun(self, z):
        e = self.load.evaluate(self.x_of(z), grad=False)
        a = np.exp(self.log_a(e))
        rho = self._overrun(e.tau_Nm)
        return np.log(a.mean()) - np.log(a).mean() + float((rho ** 2) @ self.load.w @ np.ones(self.n))

    def jac(self, z):
        e = self.load.evaluate(self.x_of(z), grad=True)
        a = np.exp(self.log_a(e))
        n = self.n
        dlog_af = e.daf_dx / e.af[:, None]  # d log a_i / dx
        g = (a / (n * a.mean())) @ dlog_af - dlog_af.mean(axis=0)
        rho = self._overrun(e.tau_Nm)
        g += np.einsum("ik,ikx->x", 2.0 * rho * self.load.w, e.dtau_dx)
        return np.append(g, 0.0)


class Shortest(_Base):
    """Shortest equal-life test: ``max s`` s.t. ``log a_i(x) = s`` (all i), ``|tau_ik| <= L_i``.

    Why this form: in log-AF the equalities are well scaled (each is a relative AF error, so
    CV <= 0.1 % is a plain feasibility tolerance) and s enters linearly, giving SLSQP a linear
    objective whose gradient never vanishes. The torque limit is hard, because a penalty lets
    peaks creep over tau_max exactly where the optimum wants to be; it is imposed on the |tau|
    peak of each of 4 windows per knot span (see :func:`peak_constraint`). Where the solve starts matters (many local optima):
    :mod:`motion.testmode` starts it from an equal-AF motion and from the :class:`MaxMin`
    optimum, and keeps the better.
    """

    name = "shortest"
    settles = True  # may stop once its level settled (motion.slsqp.solve's ``settle``)
    # on s = log AF, i.e. stop when an iteration gains < 1e-7 relative AF: 1e-9 gave the same
    # optima (4 digits) at t_f = 6 and 8 s in 1.1-2.1x the time
    ftol = 1e-7

    def fun(self, z):
        return -float(z[-1])

    def jac(self, z):
        g = np.zeros(len(z))
        g[-1] = -1.0
        return g

    def constraints(self):
        def torque(z, grad):
            e = self.load.evaluate(self.x_of(z), grad=grad)
            return peak_constraint(e.tau_Nm, e.dtau_dx, self.tau_limit, self.padded_windows)

        tau_fun = lambda z: torque(z, False)[0]  # noqa: E731
        tau_jac = lambda z: self._pad(torque(z, True)[1])  # noqa: E731
        return super().constraints() + [{"type": "ineq", "fun": tau_fun, "jac": tau_jac,
                                         "tol": SETTLE_REL * float(np.min(self.tau_limit))}]
