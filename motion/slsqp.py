"""SciPy's SLSQP driven here, so that a solve can start from another's quasi-Newton matrix.

:func:`motion.solver.optimize` re-solves its last stage in correction rounds (torque limits and
AFs corrected at 1 ms); each round is a new ``scipy.optimize.minimize`` call, whose SLSQP starts
its BFGS approximation of the Lagrangian's Hessian from the identity and spends many
iterations rebuilding what the round before had. Measured on robustness seed 30 case28 (UR5
4.93 kg, 2.9 s, m = 31): the climb's second round took 211 iterations after the first's 236,
the bound's maximum of the elbow 154, 124 and 35 after 378, each a few percent away from
where it started.

:func:`minimize` runs SciPy 1.15's own Fortran routine (``scipy.optimize._slsqp.slsqp``, the
same reverse-communication loop as ``scipy.optimize._slsqp_py._minimize_slsqp``), so that from
a cold start it takes the same steps as ``minimize(method="SLSQP")`` (tests check this bit for
bit), and returns its matrix's LDL' factors (:class:`Hessian`). Given one (``warm``), it
enters the routine at its BFGS-update step (mode -1) with a step ``s`` and a gradient change
equal to ``B s``, an update that leaves ``B`` as it is, so that its first QP uses the matrix
given instead of the identity. Everything else starts as SciPy's does (multipliers and L1
penalty weights zero, the iteration count from 0, the same resets on a bad direction).

The routine and its helpers are private to SciPy; the version is pinned below 1.16, whose
SLSQP is a rewrite (``pyproject.toml``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import OptimizeResult
from scipy.optimize._slsqp import slsqp
from scipy.optimize._slsqp_py import _eval_con_normals, _eval_constraint

MESSAGES = {-1: "Gradient evaluation required (g & a)",
            0: "Optimization terminated successfully",
            1: "Function evaluation required (f & c)",
            2: "More equality constraints than independent variables",
            3: "More than 3*n iterations in LSQ subproblem",
            4: "Inequality constraints incompatible",
            5: "Singular matrix E in LSQ subproblem",
            6: "Singular matrix C in LSQ subproblem",
            7: "Rank-deficient equality constraint subproblem HFTI",
            8: "Positive directional derivative for linesearch",
            9: "Iteration limit reached"}


@dataclass(frozen=True)
class Hessian:
    """SLSQP's BFGS matrix ``B = L D L'`` for ``n`` variables: ``L`` unit lower triangular and
    ``D`` on its diagonal, packed column by column as the Fortran routine keeps them."""

    n: int
    packed: np.ndarray

    def matrix(self) -> np.ndarray:
        n, k = self.n, 0
        L, d = np.eye(n), np.empty(n)
        for i in range(n):
            d[i] = self.packed[k]
            L[i + 1:, i] = self.packed[k + 1:k + n - i]
            k += n - i
        return (L * d) @ L.T


class _Work:
    """The routine's work array and the offsets of what lives in it (``slsqp`` in
    slsqp_optmz.f: multipliers' weights, then L, x0, r, s, u, v)."""

    def __init__(self, n: int, m: int, meq: int):
        n1, la = n + 1, max(1, m)
        mineq = m - meq + n1 + n1
        size = ((3 * n1 + m) * (n1 + 1) + (n1 - meq + 1) * (mineq + 2) + 2 * mineq
                + (n1 + mineq) * (n1 - meq) + 2 * meq + n1 + ((n + 1) * n) // 2 + 2 * m
                + 3 * n + 3 * n1 + 1)
        self.w, self.jw = np.zeros(size), np.zeros(mineq)
        self.n = n
        self.l0 = la  # 0-based; the routine's il = 1 + la
        r0 = la + n1 * n // 2 + 1 + n  # after L and x0
        self.s0 = r0 + 2 * n + la
        self.v0 = self.s0 + 2 * n1  # after s and u

    def hessian(self) -> Hessian:
        return Hessian(self.n, self.w[self.l0:self.l0 + (self.n + 1) * self.n // 2].copy())

    def warm(self, h: Hessian, g) -> None:
        """Set up the BFGS-update entry: ``B`` from ``h``, multipliers 0, a step ``s`` along
        the first variable and a previous Lagrangian gradient ``g - B s``."""
        n = self.n
        self.w[self.l0:self.l0 + h.packed.size] = h.packed
        s = np.zeros(n)
        s[0] = 1.0
        self.w[self.s0:self.s0 + n] = s
        self.w[self.v0:self.v0 + n] = np.asarray(g[:n]) - h.matrix() @ s


def minimize(fun, jac, x0, *, bounds, constraints, maxiter: int, ftol: float,
             callback=None, warm: Hessian | None = None, state: dict | None = None
             ) -> OptimizeResult:
    """``scipy.optimize.minimize(fun, x0, jac=jac, method="SLSQP", ...)`` with SciPy 1.15's
    steps, started from ``warm``'s matrix if given (its ``n`` must be ``x0``'s). ``state``
    (a dict) gets ``"hessian"``, the matrix so far, whenever asked: also after ``callback``
    raised to end the solve early."""
    lb = np.array([-np.inf if b[0] is None else b[0] for b in bounds], float)
    ub = np.array([np.inf if b[1] is None else b[1] for b in bounds], float)
    x = np.clip(np.asarray(x0, float).ravel(), lb, ub)
    cons = {"eq": (), "ineq": ()}
    for con in constraints:
        cons[con["type"]] += ({"fun": con["fun"], "jac": con["jac"], "args": ()},)
    meq = sum(np.atleast_1d(c["fun"](x)).size for c in cons["eq"])
    m = meq + sum(np.atleast_1d(c["fun"](x)).size for c in cons["ineq"])
    n, la = x.size, max(1, m)
    if warm is not None and warm.n != n:
        raise ValueError(f"a warm start for {warm.n} variables, not {n}")
    work = _Work(n, m, meq)
    if state is not None:
        state["hessian"] = work.hessian
    xl, xu = np.where(np.isfinite(lb), lb, np.nan), np.where(np.isfinite(ub), ub, np.nan)
    counts = {"f": 0, "g": 0}

    def f_of(z):
        counts["f"] += 1
        return float(fun(np.clip(z, lb, ub)))

    def g_of(z):
        counts["g"] += 1
        return np.append(np.atleast_1d(jac(np.clip(z, lb, ub))), 0.0)

    fx, g = f_of(x), g_of(x)
    c, a = _eval_constraint(x, cons), _eval_con_normals(x, cons, la, n, m, meq, m - meq)
    acc, majiter, mode = np.array(ftol, float), np.array(maxiter - 1, int), np.array(0, int)
    real = [np.array(0, float) for _ in range(10)]  # alpha f0 gs h1 h2 h3 h4 t t0 tol
    ints = [np.array(0, int) for _ in range(8)]  # iexact incons ireset itermx line n1 n2 n3
    if warm is not None:
        work.warm(warm, g)
        mode[...], majiter[...], real[9][...] = -1, 0, 10.0 * ftol
        ints[3][...], ints[5][...], ints[6][...] = maxiter - 1, n + 1, (n + 1) * n // 2
        ints[7][...] = ints[6] + 1
    prev = 0
    while True:
        slsqp(m, meq, x, xl, xu, fx, c, g, a, acc, majiter, mode, work.w, work.jw, *real,
              *ints)
        if mode == 1:
            fx, c = f_of(x), _eval_constraint(x, cons)
        if mode == -1:
            g, a = g_of(x), _eval_con_normals(x, cons, la, n, m, meq, m - meq)
        if majiter > prev and callback is not None:
            callback(np.copy(x))
        if abs(mode) != 1:
            break
        prev = int(majiter)
    return OptimizeResult(x=x, fun=fx, jac=g[:-1], nit=int(majiter), nfev=counts["f"],
                          njev=counts["g"], status=int(mode), message=MESSAGES[int(mode)],
                          success=bool(mode == 0), hessian=work.hessian())
