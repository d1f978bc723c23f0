"""An SQP with a sparse elastic QP subproblem (PIQP), the probe of the lever the robustness
benchmark left (issue 15): SLSQP's dense subproblem is most of a solve at m = 31.

Measured first (``docs/benchmarks.md``): one subproblem of a Panda ``Shortest`` problem at
m = 31 (190 variables, 7 equalities, 1582 rows, Jacobian 7.5 % dense) takes PIQP 0.7 (sparse
proximal interior point, every row elastic) 20-99 ms, where a SLSQP iteration takes 430-480 ms.

The method (Sl1QP, Fletcher): per iteration the QP

    min 1/2 d'Bd + g'd + rho (sum u + v + w)
    s.t. J_E d + c_E + u - v = 0,  J_I d + c_I + w >= 0,  u, v, w >= 0,  lo <= z + d <= hi

(always feasible), a backtracking line search on the l1 merit ``f + sum_r mu_r |viol_r|``
with Powell's per-row penalties ``mu_r`` above the QP's multipliers (SLSQP's rule), and a Powell-damped BFGS update of
B on the Lagrangian's gradient. It stops when an accepted step changes the objective by less
than its ``ftol`` (as SLSQP does) with the rows violated by less than ``FEAS_TOL`` in all. Not the tool's solver: a benchmark method
(``bench_failing_solvers.py --methods sqp``; needs ``pip install piqp``).
"""

from __future__ import annotations

import importlib

importlib.import_module("_first")  # first, before numpy: altplan's process settings

import time

import numpy as np
import scipy.sparse as sp

from motion.slsqp import SolveResult

RHO = 1e4  # elastic weight: above every multiplier met (level rows ~1/n, clearance ~1e2 / m)
ARMIJO = 1e-4
MIN_STEP = 1e-4
QP_EPS = 1e-11  # PIQP's default 1e-8 left the level rows at 6e-8: SLSQP's stop test never met
# a floor on the penalties: at an equalize optimum every multiplier is ~0 (the level rows agree
# with the objective's minimum), and with penalties ~0 the merit saw only rounding in f
MU_MIN = 1e-3
# The stop's violation test (SLSQP's is the objective's ftol, 1e-12 for equalize): a sum of
# 1e-7 over the rows is 1e-7 relative AF (CV target 5e-4), 1e-7 N m, 1e-7 m of clearance. On
# the 10 ms grid the AFs are piecewise smooth (|omega| at the samples): a step of 7e-5 rad that
# moves a sample's speed through zero changed two level rows by 1.6e-5 (Panda, m = 10), so
# near a kink the merit rejects every step and 1e-12 is never met (stalled at 2.3e-8).
FEAS_TOL = 1e-7


class _Rows:
    """The objective's equality and inequality rows, stacked."""

    def __init__(self, objective):
        cons = objective.constraints()
        self.eq = [c for c in cons if c["type"] == "eq"]
        self.ineq = [c for c in cons if c["type"] != "eq"]

    def values(self, z):
        ce = np.concatenate([np.atleast_1d(c["fun"](z)) for c in self.eq]) if self.eq \
            else np.zeros(0)
        ci = np.concatenate([np.atleast_1d(c["fun"](z)) for c in self.ineq])
        return ce, ci

    def jacobians(self, z):
        n = len(z)
        Je = np.vstack([np.atleast_2d(c["jac"](z)) for c in self.eq]) if self.eq \
            else np.zeros((0, n))
        Ji = np.vstack([np.atleast_2d(c["jac"](z)) for c in self.ineq])
        return Je, Ji


def _violation(ce, ci, we=1.0, wi=1.0) -> float:
    """Weighted l1 violation (per-row weights: Powell's penalties, as in SLSQP)."""
    return float((we * np.abs(ce)).sum() + (wi * np.maximum(0.0, -ci)).sum())


def _qp(B, g, ce, ci, Je, Ji, dlo, dhi):
    """The elastic QP; returns d, the multipliers (lam_E, lam_I >= 0) with the convention
    ``B d + g = J_E' lam_E + J_I' lam_I`` (+ bound terms), and the solver's status."""
    import piqp

    n, ne, ni = len(g), len(ce), len(ci)
    k = 2 * ne + ni
    P = sp.block_diag([sp.csc_matrix(np.triu(B)), sp.csc_matrix((k, k))], format="csc")
    c = np.concatenate([g, RHO * np.ones(k)])
    A = sp.hstack([sp.csc_matrix(Je), sp.eye(ne), -sp.eye(ne), sp.csc_matrix((ne, ni))],
                  format="csc")
    G = sp.hstack([sp.csc_matrix(-Ji), sp.csc_matrix((ni, 2 * ne)), -sp.eye(ni)], format="csc")
    x_l = np.concatenate([dlo, np.zeros(k)])
    x_u = np.concatenate([dhi, np.full(k, np.inf)])
    s = piqp.SparseSolver()
    s.settings.verbose = False
    s.settings.eps_abs = s.settings.eps_rel = QP_EPS
    s.setup(P, c, A, -ce, G, None, ci, x_l, x_u)
    status = s.solve()
    r = s.result
    return np.array(r.x[:n]), -np.array(r.y), np.array(r.z_u), str(status)


def solve_sqp(objective, x0, *, maxiter: int = 500, ftol: float | None = None,
              wall_s: float = np.inf) -> SolveResult:
    """Minimise ``objective`` (the SLSQP form of :mod:`motion.objective`) from ``x0``."""
    t0 = time.perf_counter()
    acc = ftol or objective.ftol
    load = objective.load
    rows = _Rows(objective)
    z = objective.initial(x0)
    n = z.size
    b = np.array(objective.bounds(), float)
    lo, hi = b[:, 0], b[:, 1]
    done = getattr(objective, "done", None)
    f, g = float(objective.fun(z)), objective.jac(z)
    ce, ci = rows.values(z)
    Je, Ji = rows.jacobians(z)
    B = np.eye(n)
    mu_e, mu_i = np.zeros(len(ce)), np.zeros(len(ci))
    hist_f, hist_af = [f], [load.evaluate(objective.x_of(z), grad=False).af.tolist()]
    nfev = njev = 1
    message, converged, it = "Iteration limit reached", False, 0
    for it in range(1, maxiter + 1):
        if time.perf_counter() - t0 > wall_s:
            message = "time budget spent"
            break
        dlo = np.where(np.isfinite(lo), lo - z, -np.inf)
        dhi = np.where(np.isfinite(hi), hi - z, np.inf)
        d, lam_e, lam_i, status = _qp(B, g, ce, ci, Je, Ji, np.minimum(dlo, 0), np.maximum(dhi, 0))
        if not np.all(np.isfinite(d)):
            message = f"subproblem failed ({status})"
            break
        # Powell's per-row penalties: above each multiplier, relaxed towards it (SLSQP's rule)
        mu_e = np.maximum(np.abs(lam_e), np.maximum(MU_MIN, 0.5 * (mu_e + np.abs(lam_e))))
        mu_i = np.maximum(lam_i, np.maximum(MU_MIN, 0.5 * (mu_i + lam_i)))
        v0 = _violation(ce, ci, mu_e, mu_i)
        phi0 = f + v0
        lin = _violation(ce + Je @ d, ci + Ji @ d, mu_e, mu_i)
        D = float(g @ d) + (lin - v0)  # directional derivative of the merit along d
        if D > -1e-16 * max(1.0, abs(phi0)) and _violation(ce, ci) <= FEAS_TOL:
            converged, message = True, "Optimization terminated successfully (step)"
            break
        alpha, soc = 1.0, True
        while True:
            zt = np.clip(z + alpha * d, lo, hi)
            ft = float(objective.fun(zt))
            cet, cit = rows.values(zt)
            nfev += 1
            phit = ft + _violation(cet, cit, mu_e, mu_i)
            if phit <= phi0 + ARMIJO * alpha * D or alpha < MIN_STEP:
                break
            if soc:  # the full step rejected: one second-order correction (Maratos effect)
                soc = False
                dc = _qp(B, g, cet - Je @ d, cit - Ji @ d, Je, Ji, np.minimum(dlo, 0),
                         np.maximum(dhi, 0))[0]
                if np.all(np.isfinite(dc)):
                    zc = np.clip(z + dc, lo, hi)
                    fc = float(objective.fun(zc))
                    cec, cic = rows.values(zc)
                    nfev += 1
                    if fc + _violation(cec, cic, mu_e, mu_i) <= phi0 + ARMIJO * D:
                        zt, ft, cet, cit = zc, fc, cec, cic
                        break
            # quadratic interpolation, kept within [0.1, 0.5] of the step (as SLSQP does)
            denom = 2.0 * (phit - phi0 - alpha * D)
            a_q = -D * alpha ** 2 / denom if denom > 0 else 0.5 * alpha
            alpha = float(np.clip(a_q, 0.1 * alpha, 0.5 * alpha))
        if alpha < MIN_STEP:  # no descent along d: B has lost the curvature; start it again
            B = np.eye(n)
        gt = objective.jac(zt)
        Jet, Jit = rows.jacobians(zt)
        njev += 1
        s = zt - z
        y = (gt - g) - (Jet - Je).T @ lam_e - (Jit - Ji).T @ lam_i
        Bs = B @ s
        sBs, sy = float(s @ Bs), float(s @ y)
        if sBs > 0:
            if sy < 0.2 * sBs:  # Powell's damping keeps B positive definite
                theta = 0.8 * sBs / (sBs - sy)
                y = theta * y + (1 - theta) * Bs
                sy = float(s @ y)
            B = B - np.outer(Bs, Bs) / sBs + np.outer(y, y) / sy
        df = abs(ft - f)
        z, f, g, ce, ci, Je, Ji = zt, ft, gt, cet, cit, Jet, Jit
        hist_f.append(f)
        hist_af.append(load.evaluate(objective.x_of(z), grad=False).af.tolist())
        viol = _violation(ce, ci)
        if alpha >= MIN_STEP and df < acc and viol < FEAS_TOL:  # a failed search is no stop
            converged, message = True, "Optimization terminated successfully"
            break
        if done is not None and done(z):
            converged, message = True, objective.done_message
            break
    return SolveResult(np.asarray(objective.x_of(z)), converged, message, it, nfev, njev,
                       time.perf_counter() - t0, hist_f, hist_af)


def compare(study: str, t_f_s: float, m: int, objective: str, maxiter: int) -> None:
    """One solve from the uniform motion with each method, as the tool would verify it."""
    from altplan.study import poses_rad
    from altplan.tasks import _loaded
    from motion.load import LoadModel
    from motion.objective import Equalize, Shortest
    from motion.slsqp import solve
    from motion.trajectory import SplineMotion

    st, p = _loaded(study, None)
    q0, qf = poses_rad(st)
    mo = SplineMotion(q0, qf, t_f_s, m, 3)
    cls = {"shortest": Shortest, "equalize": Equalize}[objective]
    for name, fn in (("sqp", solve_sqp), ("slsqp", solve)):
        r = fn(cls(LoadModel(p.robot, mo, p.dt_s), p.T_n_h, p.safeguards), mo.initial_x(),
               maxiter=maxiter)
        v = p.verify(mo, r.x)
        af = np.asarray(v.af)
        T = p.T_n_h / af
        print(f"{name}: {r.iterations} it, {r.nfev} f, {r.wall_s:.1f} s "
              f"({1000 * r.wall_s / max(r.iterations, 1):.0f} ms/it), {r.message[:45]}; level "
              f"{np.min(af / p.T_n_h):.4g} 1/h, CV {100 * T.std() / T.mean():.3g} %, "
              f"violations {v.violations[:2]}", flush=True)


def run_cli(min_vars: int, log: str | None, argv: list[str]) -> int:
    """``altplan`` with this SQP for every solve of at least ``min_vars`` variables (SLSQP
    below); one line per solve appended to ``log`` (objective, variables, method, iterations,
    calls, wall, converged, message). ``--jobs 1`` forks its worker: the swap carries over."""
    import motion.solver as ms
    import motion.testmode as mt
    from altplan.cli import main as altplan_main

    slsqp = ms.solve

    def chosen(objective, x0, **kw):
        n = objective.initial(x0).size
        ours = n >= min_vars
        r = (solve_sqp if ours else slsqp)(objective, x0, **kw)
        if log:
            with open(log, "a") as f:
                f.write(f"{type(objective).__name__}\t{n}\t{'sqp' if ours else 'slsqp'}\t"
                        f"{r.iterations}\t{r.nfev}\t{r.wall_s:.2f}\t{r.converged}\t"
                        f"{r.message[:40]}\n")
        return r

    ms.solve = mt.solve = chosen
    return altplan_main(argv)


if __name__ == "__main__":
    import argparse
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    ap = argparse.ArgumentParser(description="SQP (PIQP subproblems) against SLSQP")
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("compare", help="one solve from the uniform motion, both methods")
    c.add_argument("study")
    c.add_argument("t_f_s", type=float)
    c.add_argument("m", type=int)
    c.add_argument("objective", choices=("shortest", "equalize"))
    c.add_argument("--maxiter", type=int, default=250)
    r = sub.add_parser("run", help="altplan run ... with the SQP above --min-vars")
    r.add_argument("--min-vars", type=int, default=150)
    r.add_argument("--log")
    r.add_argument("argv", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    if a.cmd == "compare":
        compare(a.study, a.t_f_s, a.m, a.objective, a.maxiter)
    else:
        sys.exit(run_cli(a.min_vars, a.log, [x for x in a.argv if x != "--"]))
