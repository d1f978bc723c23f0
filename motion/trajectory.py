"""Clamped cubic B-spline joint motion between fixed start and end poses, Eqs. (23)-(27).

``q_i(t) = sum_j p_ij B_{j,k}(t)`` with m control points per joint and knot vector Eq. (24). The
first two and last two control points are the start and end pose (Eqs. 25-26), so the motion
starts and ends at rest; the m-4 interior points of every joint are the optimization variable
``x`` (Eq. 27), joint-major. The motion is linear in x: ``q = B x + q_fixed``; the basis matrices
of q, q' and q'' are kept so gradients pass through them exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.interpolate import BSpline


@dataclass(frozen=True)
class Samples:
    """A motion sampled on a time grid; arrays are (N, K)."""

    t_s: np.ndarray
    q_rad: np.ndarray
    qd_rad_s: np.ndarray
    qdd_rad_s2: np.ndarray


class SplineMotion:
    """The test-motion parametrization for one cycle time ``t_f_s``."""

    def __init__(self, q_start_rad, q_end_rad, t_f_s: float, n_ctrl: int = 10, degree: int = 3,
                 x_start=None):
        if n_ctrl < degree + 2:
            raise ValueError(f"motion.control_points: need at least {degree + 2}, got {n_ctrl}")
        self.q0 = np.asarray(q_start_rad, dtype=float)
        self.qf = np.asarray(q_end_rad, dtype=float)
        self.t_f_s = float(t_f_s)
        self.m = int(n_ctrl)
        self.k = int(degree)
        self.n = self.q0.size
        self.n_free = self.m - 4
        # the motion every route starts from: the paper's uniform one unless given (a seeded
        # start of the design search, motion.testmode.seeded)
        self.x_start = None if x_start is None else np.asarray(x_start, float).copy()
        # the m whose start ``x_start`` is, carried over, when the auto-m ladder chose it
        # because this m's uniform start is outside a limit (motion.control_points.ladder_motion)
        self.start_carried_from_m: int | None = None

    @cached_property
    def knots(self) -> np.ndarray:
        """Eq. (24): k+1 repeated knots at each end, equal spacing t_f/(m-k) in between."""
        inner = np.arange(1, self.m - self.k) * self.t_f_s / (self.m - self.k)
        return np.concatenate([np.zeros(self.k + 1), inner, np.full(self.k + 1, self.t_f_s)])

    def control_points(self, x) -> np.ndarray:
        """All control points (N, m) from the free ones (Eqs. 25-27)."""
        P = np.empty((self.n, self.m))
        P[:, :2] = self.q0[:, None]
        P[:, -2:] = self.qf[:, None]
        P[:, 2:-2] = np.asarray(x, dtype=float).reshape(self.n, self.n_free)
        return P

    def initial_x(self) -> np.ndarray:
        """The start motion: ``x_start`` if given, else the paper's "uniform" start
        (:meth:`uniform_x`)."""
        return self.uniform_x() if self.x_start is None else self.x_start.copy()

    def uniform_x(self) -> np.ndarray:
        """The paper's "uniform" start: p_1..p_{m-2} equally spaced from q0 to qf (NOTES.md §2)."""
        s = (np.arange(1, self.m - 1) - 1) / (self.m - 3)
        P = self.q0[:, None] + (self.qf - self.q0)[:, None] * s[None, :]
        return P[:, 1:-1].ravel()

    def with_control_points(self, m: int) -> "SplineMotion":
        """The same motion family with ``m`` control points per joint (its start motion carried
        over by :meth:`carry`)."""
        if m == self.m:
            return self
        other = SplineMotion(self.q0, self.qf, self.t_f_s, m, self.k)
        if self.x_start is not None:
            other.x_start = other.carry(self, self.x_start)
        return other

    def nests(self, coarse: "SplineMotion") -> bool:
        """Whether every knot of ``coarse`` is a knot of this motion (then :meth:`carry` is
        exact: knot insertion keeps the curve)."""
        spans, coarse_spans = self.m - self.k, coarse.m - coarse.k
        return self.k == coarse.k and spans % coarse_spans == 0

    def carry(self, other: "SplineMotion", x) -> np.ndarray:
        """This motion's free control points for the curve ``x`` of ``other`` (same poses and
        t_f): least squares on 1 ms samples of q, with the end control points fixed. Exact (to
        rounding) when this knot vector contains ``other``'s (:meth:`nests`); else the nearest
        curve of this family, a start and not the same motion."""
        t = other.time_grid(1e-3) if round(other.t_f_s / 1e-3) >= 10 * self.m else \
            np.linspace(0.0, other.t_f_s, 20 * self.m)
        q = other.sample(x, t).q_rad  # (N, K)
        B = self.basis(t)  # (K, m)
        rhs = q.T - np.outer(B[:, :2].sum(axis=1), self.q0) - np.outer(B[:, -2:].sum(axis=1),
                                                                         self.qf)
        free, *_ = np.linalg.lstsq(B[:, 2:-2], rhs, rcond=None)  # (m-4, N)
        return free.T.ravel()

    def knot_grid_dt(self, dt_s: float) -> float:
        """The longest step up to ``dt_s`` that puts a sample on every knot: a knot span
        ``t_f / (m - k)`` in whole steps.

        Why: the cubic's acceleration is piecewise linear, so a torque's peak (``M qdd`` and
        more) is most often at a knot, between the samples of a grid that does not hit them.
        Measured on robustness seed 25 case10 (UR5, 5.8 s, m = 31, spans 207 ms; its modes and
        maximisers carried from m = 17, 8 motions x 6 joints): the sampled peak missed the
        1 ms one by up to 3.1 % (90th percentile 1.7 %) on the 20 ms grid and 2.1 % (0.84 %) on
        the 10 ms grid; on 18.8 ms and 9.86 ms grids that hit the knots, by up to 0.05 % and
        0.02 %, with 6 % and 1.4 % more samples."""
        span = self.t_f_s / (self.m - self.k)
        return span / int(np.ceil(span / dt_s - 1e-9))

    def time_grid(self, dt_s: float) -> np.ndarray:
        k = int(round(self.t_f_s / dt_s))
        if not np.isclose(k * dt_s, self.t_f_s, rtol=0, atol=1e-9 * max(1.0, self.t_f_s)):
            raise ValueError(f"motion.dt_s: {dt_s} s does not divide t_f = {self.t_f_s} s")
        return np.linspace(0.0, self.t_f_s, k + 1)

    def basis(self, t_s, order: int = 0) -> np.ndarray:
        """Matrix (K, m) of the basis functions' ``order``-th time derivatives at ``t_s``."""
        spline = BSpline(self.knots, np.eye(self.m), self.k, extrapolate=False)
        if order:
            spline = spline.derivative(order)
        B = spline(np.asarray(t_s, dtype=float))
        return np.nan_to_num(B)

    def sample(self, x, t_s) -> Samples:
        P = self.control_points(x)
        q, qd, qdd = (P @ self.basis(t_s, d).T for d in range(3))
        return Samples(np.asarray(t_s, dtype=float), q, qd, qdd)

    def speed_constraint(self, qd_max_rad_s):
        """Eqs. (29)-(33): ``c >= A x + b >= -c`` bounds every derivative control point.

        The derivative of the spline is a spline of degree k-1 whose control points are
        ``k (p_{j+1} - p_j) / (delta_{j+k+1} - delta_{j+1})``; bounding them bounds q' everywhere
        (convex hull), not only at samples. Returns (A, b, c) with A (N(m-3), N(m-4)).
        """
        n, m, k, nf = self.n, self.m, self.k, self.n_free
        Ai = np.zeros((m - 3, nf))
        Ai[np.arange(nf), np.arange(nf)] = 1.0
        Ai[np.arange(1, nf + 1), np.arange(nf)] = -1.0
        A = np.kron(np.eye(n), Ai)
        b = np.zeros((n, m - 3))
        b[:, 0], b[:, -1] = -self.q0, self.qf
        d = self.knots
        span = d[k + 2:k + m - 1] - d[2:m - 1]  # delta_{j+k+1} - delta_{j+1}, j = 1..m-3
        c = np.asarray(qd_max_rad_s, float)[:, None] * span[None, :] / k
        return A, b.ravel(), c.ravel()

    def _derivative_rows(self, order: int) -> np.ndarray:
        """(m - order, m): the ``order``-th derivative's control points from all of P."""
        D = BSpline(self.knots, np.eye(self.m), self.k).derivative(order).c
        return np.asarray(D)[: self.m - order]

    def implied_derivative_bound(self, order: int, qd_max_rad_s) -> np.ndarray:
        """(N, m - order): a bound on each ``order``-th derivative control point that the
        speed rows of :meth:`speed_constraint` already impose. Those control points are
        linear in the speed's, ``D_o = T V`` (T: the derivative of the speed spline), and the
        speed rows hold ``|V_j| <= q̇_max``, so ``|D_o,r| <= q̇_max sum_j |T_rj|``; the first
        and last speed control points are 0 (rest at both ends)."""
        m, k = self.m, self.k
        T = BSpline(self.knots[1:-1], np.eye(m - 1), k - 1).derivative(order - 1).c
        T = np.asarray(T)[: m - order]  # (m - order, m - 1)
        # the speed rows bound every interior speed control point (1 .. m-3) by q̇_max
        return np.outer(np.asarray(qd_max_rad_s, float) * np.ones(self.n),
                        np.abs(T[:, 1:-1]).sum(axis=1))

    def derivative_constraint(self, order: int, limit, qd_max_rad_s=None):
        """``c >= A x + b >= -c`` on the control points of the ``order``-th derivative, for
        the joints whose ``limit`` is finite (A: rows of those joints only, all of x).

        The derivative of a clamped B-spline of degree k is a B-spline of degree k - order on
        the same knots; its control points are linear in the spline's. Bounding them bounds
        the derivative everywhere (convex hull); for the cubic's acceleration (degree 1) and
        jerk (degree 0) they *are* its values at the knots and per span, so the bound is exact.

        ``qd_max_rad_s``: leave out the rows the speed limits already imply
        (:meth:`implied_derivative_bound`), which cannot bind and only cost the solver: the
        Panda's jerk limits (7500-10 000 rad/s^3) are implied at every m and t_f measured (the
        speed limits allow at most 3600 rad/s^3 at m = 31, t_f = 1.5 s); its acceleration
        limits in part. The feasible set is the same (``benchmarks/bench_rows.py``).
        """
        n, m, nf = self.n, self.m, self.n_free
        D = self._derivative_rows(order)
        # the fixed control points: two at q0, two at qf (rest at both ends)
        lo, hi = D[:, :2].sum(axis=1), D[:, m - 2:].sum(axis=1)
        Di = D[:, 2:m - 2]
        limit = np.asarray(limit, float) * np.ones(n)
        keep = np.broadcast_to(np.isfinite(limit)[:, None], (n, Di.shape[0]))
        if qd_max_rad_s is not None:
            keep = keep & (self.implied_derivative_bound(order, qd_max_rad_s) > limit[:, None])
        rows_of = [np.flatnonzero(keep[i]) for i in range(n)]
        total = int(sum(r.size for r in rows_of))
        A = np.zeros((total, n * nf))
        b, c = np.zeros(total), np.zeros(total)
        at = 0
        for i, rows in enumerate(rows_of):
            r = slice(at, at + rows.size)
            A[r, i * nf:(i + 1) * nf] = Di[rows]
            b[r] = lo[rows] * self.q0[i] + hi[rows] * self.qf[i]
            c[r] = limit[i]
            at += rows.size
        return A, b, c


def peak_windows(spans: int, per_span: int) -> int:
    """Windows of the peak constraints: ``per_span`` per knot span up to m = 10's count (7
    spans), then half as many per span. Each window's peak constrains all its samples, and
    SLSQP's cost grows with the rows: UR5 + 4 kg, t_f = 2 s, m = 17, both objectives found in
    28 s with 2 per span against 33 s with 4; at m = 31, 1 per span lost the torque limit
    (102-107 % at 1 ms, shortest not found) where 2 per span found 0.176 (4: 0.1745)."""
    return min(per_span * spans, max(per_span * 7, per_span * spans // 2))
