"""Control points per joint: the joints behind get the finer m, the others keep a coarser one.

The motion stays one :class:`motion.trajectory.SplineMotion` at the fine m; the search is
restricted to the curves whose joints outside ``refined`` are splines of the coarse m. When
the fine knots nest the coarse ones (m - 3 spans: 7, 14, 28), a coarse curve is an exact fine
one (knot insertion: fine control points are fixed convex combinations of the coarse ones), so
the restriction is the affine map ``x = M y + c`` from the coarse joints' free control points
and the refined joints' fine ones. Every limit, torque, AF and clearance is still evaluated on
the fine motion; only the variables SLSQP moves are fewer (Panda, one joint refined from
m = 17 to 31: 105 instead of 189), and its subproblem's work grows with their square.

:class:`Restricted` wraps any objective of :mod:`motion.objective` or
:mod:`motion.relaxations` in those variables (values unchanged, Jacobians times ``M``);
:meth:`JointControlPoints.stage` wraps a stage class for :func:`motion.solver.optimize`.

Not a step of the default m ladder (:mod:`motion.control_points`): tried first at m = 31 on
robustness seed 5, it ran 2.9x faster but its shortest levels were 0.61-0.70x the full
m = 31's (docs/method.md, "The joint behind alone at m = 31"). ``benchmarks/bench_joint_m.py``
measures what it saves per SLSQP iteration.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .trajectory import SplineMotion


@dataclass(frozen=True, eq=False)
class JointControlPoints:
    """The fine motion's free control points ``x = M y + c`` of the restricted curves."""

    fine_m: int
    coarse_m: int
    refined: tuple[int, ...]  # joints (chain order) at the fine m
    M: np.ndarray = field(repr=False)  # (n * (fine_m - 4), ny)
    c: np.ndarray = field(repr=False)

    @classmethod
    def of(cls, fine: SplineMotion, coarse: SplineMotion, refined) -> "JointControlPoints":
        if not fine.nests(coarse) or fine.m <= coarse.m:
            raise ValueError(f"m = {fine.m} does not nest m = {coarse.m}")
        refined = tuple(sorted({int(j) for j in refined}))
        # knot insertion as a matrix: B_coarse(t) = B_fine(t) K on samples of every span
        # (exact for nested knots: both sides are the same piecewise cubics)
        t = np.linspace(0.0, fine.t_f_s, 8 * fine.m)
        K, *_ = np.linalg.lstsq(fine.basis(t), coarse.basis(t), rcond=None)  # (m_f, m_c)
        T = K[2:-2, 2:-2]  # fine free points from coarse free points
        ends = (K[2:-2, :2].sum(axis=1), K[2:-2, -2:].sum(axis=1))
        nf, nc, n = fine.n_free, coarse.n_free, fine.n
        blocks, c = [], np.zeros(n * nf)
        for j in range(n):
            rows = slice(j * nf, (j + 1) * nf)
            if j in refined:
                B = np.zeros((n * nf, nf))
                B[rows] = np.eye(nf)
            else:
                B = np.zeros((n * nf, nc))
                B[rows] = T
                c[rows] = fine.q0[j] * ends[0] + fine.qf[j] * ends[1]
            blocks.append(B)
        M = np.hstack(blocks)
        M.setflags(write=False)
        c.setflags(write=False)
        return cls(fine.m, coarse.m, refined, M, c)

    @property
    def ny(self) -> int:
        return self.M.shape[1]

    def per_joint_m(self, n: int) -> list[int]:
        return [self.fine_m if j in self.refined else self.coarse_m for j in range(n)]

    def x(self, y) -> np.ndarray:
        return self.M @ np.asarray(y, float) + self.c

    def y(self, x) -> np.ndarray:
        """The restricted variables nearest to ``x`` (exact for a curve of the restriction)."""
        y, *_ = np.linalg.lstsq(self.M, np.asarray(x, float) - self.c, rcond=None)
        return y

    def project(self, x) -> np.ndarray:
        """The curve of the restriction nearest to ``x`` in control points (a start)."""
        return self.x(self.y(x))

    def stage(self, cls):
        """Stage class ``cls`` as a stage over the restricted variables."""
        return _Stage(cls, self)


class _Stage:
    """A stage class of :func:`motion.solver.optimize` whose objectives are restricted."""

    def __init__(self, cls, sub: JointControlPoints):
        self.cls, self.sub = cls, sub
        self.name, self.equal_life = cls.name, cls.equal_life

    def __call__(self, load, T_n_h, safeguards):
        return Restricted(self.cls(load, T_n_h, safeguards), self.sub)


class Restricted:
    """Objective ``inner`` over ``v = (y, extras)`` with ``z = (M y + c, extras)``."""

    def __init__(self, inner, sub: JointControlPoints):
        if inner.n * inner.nf != sub.M.shape[0]:
            raise ValueError("restricted control points of another motion")
        self.inner, self.sub = inner, sub
        self.load, self.ftol, self.name = inner.load, inner.ftol, inner.name
        self.equal_life = inner.equal_life
        self.watches_spread, self.log_a = getattr(inner, "watches_spread", False), inner.log_a
        self.done_message = getattr(inner, "done_message", "")
        if getattr(inner, "done", None) is not None:
            self.done = lambda v: inner.done(self._z(v))

    def _z(self, v) -> np.ndarray:
        v = np.asarray(v, float)
        return np.concatenate([self.sub.x(v[:self.sub.ny]), v[self.sub.ny:]])

    def _dv(self, J) -> np.ndarray:
        """A Jacobian in z (last axis) as one in v."""
        J = np.asarray(J, float)
        nx = self.sub.M.shape[0]
        return np.concatenate([J[..., :nx] @ self.sub.M, J[..., nx:]], axis=-1)

    def x_of(self, v) -> np.ndarray:
        return self.inner.x_of(self._z(v))

    def fun(self, v):
        return self.inner.fun(self._z(v))

    def jac(self, v):
        return self._dv(self.inner.jac(self._z(v)))

    def initial(self, x0):
        z0 = self.inner.initial(self.sub.project(x0))
        nx = self.sub.M.shape[0]
        return np.concatenate([self.sub.y(z0[:nx]), z0[nx:]])

    def bounds(self):
        """The angle bounds of each variable's joint: a coarse joint's control points within
        them keep its fine ones within (convex combinations)."""
        b = self.inner.bounds()
        nx = self.sub.M.shape[0]
        row = np.argmax(np.abs(self.sub.M), axis=0)
        return [b[int(r)] for r in row] + list(b[nx:])

    def constraints(self):
        out = []
        for con in self.inner.constraints():
            out.append({**con,  # its type and settle tolerance (motion.objective.SETTLE_REL)
                        "fun": (lambda v, f=con["fun"]: f(self._z(v))),
                        "jac": (lambda v, j=con["jac"]: self._dv(j(self._z(v))))})
        return out
