"""IPOPT with exact Hessians on the tool's own problems (issue 15's last unmeasured solver).

The same problem as an :class:`motion.objective.Equalize` or :class:`~motion.objective.Shortest`
instance -- the spline (linear in x), the screw chain's RNEA (:mod:`motion.rnea`, Eqs. 1-6)
written in CasADi, the AFs of Eq. (10) on the objective's own grid and trapezoid weights, the
level rows ``log a_i - s = 0``, the linear speed/acceleration rows, the torque limit, the torque
rate and the gearbox averages -- so CasADi differentiates it twice and IPOPT gets the exact
Hessian of the Lagrangian. Two differences from the SLSQP form, both in IPOPT's favour:
the torque (and rate) limit is imposed at every sample, not on windowed peaks (IPOPT's cost
does not grow with the rows the way SLSQP's does), and ``|v|`` is ``sqrt(v^2 + eps^2)`` so that
the Hessian exists (``EPS_*``; the tool's 1 ms check afterwards uses the exact ``|v|``).
The clearance rows (Coal's distances, no CasADi form) enter as a callback with the tool's own
values and exact Jacobian (:class:`motion.clearance_grid.ClearanceGrid`) whose second derivative is
declared zero: the Hessian is exact for everything else and leaves out the clearance rows'
curvature (the Gauss-Newton part of it).

``solve_casadi(objective, x0, maxiter=..., wall_s=...)`` returns a
:class:`motion.slsqp.SolveResult`, so ``benchmarks/bench_failing_solvers.py`` can swap it in
for SLSQP (method ``casadi``). Needs ``pip install casadi`` (3.8: IPOPT and MUMPS bundled);
not a dependency of the tool.
"""

from __future__ import annotations

import importlib

importlib.import_module("_first")  # first, before numpy: altplan's process settings

import time

import numpy as np

from motion.objective import Shortest
from motion.slsqp import SolveResult
from motion.spatial import ad_matrix, adjoint, inverse

EPS_QD_RAD_S = 1e-4  # |qd| ~ sqrt(qd^2 + eps^2): 1e-4 rad/s moves an AF by < 1e-4 relative
EPS_TAU_NM = 1e-3


def _skew(ca, w):
    return ca.vertcat(ca.horzcat(0, -w[2], w[1]), ca.horzcat(w[2], 0, -w[0]),
                      ca.horzcat(-w[1], w[0], 0))


def _ad(ca, V):
    W, v = _skew(ca, V[:3]), _skew(ca, V[3:])
    return ca.vertcat(ca.horzcat(W, ca.DM.zeros(3, 3)), ca.horzcat(v, W))


def rnea_function(ca, chain):
    """``tau(q, qd, qdd)`` of one sample as a CasADi SX function: the recursion of
    :class:`motion.rnea.InverseDynamics` (same screws, home transforms, inertias, gravity)."""
    n = chain.dof
    S = np.asarray(chain.S, float)
    ad_S = ad_matrix(S)
    Ad_Minv = np.array([adjoint(inverse(M)) for M in np.asarray(chain.M, float)])
    Ad_sin, Ad_cos = ad_S @ Ad_Minv, ad_S @ ad_S @ Ad_Minv
    G = chain.G
    q, qd, qdd = (ca.SX.sym(s, n) for s in ("q", "qd", "qdd"))
    V = ca.SX.zeros(6)
    Vd = ca.SX(np.concatenate([np.zeros(3), -chain.gravity_base_m_s2]))
    Ads, Vs, Vds = [], [], []
    for i in range(n):
        Ad = ca.DM(Ad_Minv[i]) - ca.sin(q[i]) * ca.DM(Ad_sin[i]) \
            + (1 - ca.cos(q[i])) * ca.DM(Ad_cos[i])
        V = ca.mtimes(Ad, V) + ca.DM(S[i]) * qd[i]
        Vd = ca.mtimes(Ad, Vd) - ca.mtimes(ca.DM(ad_S[i]), V) * qd[i] + ca.DM(S[i]) * qdd[i]
        Ads.append(Ad)
        Vs.append(V)
        Vds.append(Vd)
    F, tau = ca.SX.zeros(6), [None] * n
    for i in reversed(range(n)):
        if i + 1 < n:
            F = ca.mtimes(Ads[i + 1].T, F)
        Gi = ca.DM(G[i])
        F = F + ca.mtimes(Gi, Vds[i]) - ca.mtimes(_ad(ca, Vs[i]).T, ca.mtimes(Gi, Vs[i]))
        tau[i] = ca.dot(ca.DM(S[i]), F)
    return ca.Function("rnea", [q, qd, qdd], [ca.vertcat(*tau)])


def clearance_function(ca, grid, nx: int, x0):
    """``grid.values(x)`` as a CasADi function of x with ``grid.jacobian`` as its derivative
    and a structurally zero second derivative (None when no pair is constrained)."""
    rows = grid.values(np.asarray(x0, float)).size  # fixes the pairs (the solve's start)
    if not rows:
        return None

    class Jac(ca.Callback):
        def __init__(self, name, opts):
            ca.Callback.__init__(self)
            self.construct(name, opts)

        def get_n_in(self):
            return 2  # x, the nominal output

        def get_n_out(self):
            return 1

        def get_sparsity_in(self, i):
            return ca.Sparsity.dense(nx if i == 0 else rows, 1)

        def get_sparsity_out(self, i):
            return ca.Sparsity.dense(rows, nx)

        def eval(self, arg):
            return [ca.DM(grid.jacobian(np.asarray(arg[0]).ravel()))]

        def has_jacobian(self):
            return True

        def get_jacobian(self, name, inames, onames, opts):
            ins = [ca.MX.sym("x", nx), ca.MX.sym("out", rows), ca.MX.sym("jac", rows, nx)]
            zero = [ca.MX(ca.Sparsity(rows * nx, nx)), ca.MX(ca.Sparsity(rows * nx, rows))]
            return ca.Function(name, ins, zero, inames, onames, opts)

    class Clearance(ca.Callback):
        def __init__(self):
            ca.Callback.__init__(self)
            self.construct("clearance", {})

        def get_n_in(self):
            return 1

        def get_n_out(self):
            return 1

        def get_sparsity_in(self, i):
            return ca.Sparsity.dense(nx, 1)

        def get_sparsity_out(self, i):
            return ca.Sparsity.dense(rows, 1)

        def eval(self, arg):
            return [ca.DM(grid.values(np.asarray(arg[0]).ravel()))]

        def has_jacobian(self):
            return True

        def get_jacobian(self, name, inames, onames, opts):
            self.jac = Jac(name, opts)  # kept alive with the callback
            return self.jac

    return Clearance()


class CasadiProblem:
    """The objective's problem as a CasADi NLP in ``z = (x, s)``."""

    def __init__(self, objective, x0):
        import casadi as ca

        self.ca, self.o = ca, objective
        load, mo = objective.load, objective.load.motion
        n, nf, K = mo.n, mo.n_free, load.t_s.size
        self.nx = n * nf
        z = ca.MX.sym("z", self.nx + 1)
        X, s = ca.reshape(z[: self.nx], nf, n), z[-1]  # column i: joint i's free points
        fixed = [np.outer(load.B[d][:, :2].sum(axis=1), mo.q0)
                 + np.outer(load.B[d][:, -2:].sum(axis=1), mo.qf) for d in range(3)]
        q, qd, qdd = (ca.mtimes(ca.DM(load.B_free[d]), X) + ca.DM(fixed[d]) for d in range(3))
        tau = rnea_function(ca, load.robot.chain).map(K)(q.T, qd.T, qdd.T)  # (n, K)
        alpha = np.asarray(load.alpha, float) * np.ones(n)
        w = ca.DM(load.w)
        abs_qd = ca.sqrt(qd.T ** 2 + EPS_QD_RAD_S ** 2)
        af = ca.vertcat(*[load.af_scale[i] * ca.mtimes(
            abs_qd[i, :] * (tau[i, :] ** 2 + EPS_TAU_NM ** 2) ** (alpha[i] / 2), w)
            for i in range(n)])
        log_a = ca.log(af) - ca.DM(objective.log_Tn)
        g, lo, hi = [log_a - s], [np.zeros(n)], [np.zeros(n)]
        d = ca.mtimes(ca.DM(objective.A), z[: self.nx]) + ca.DM(objective.b)
        g += [d]
        lo += [-objective.c]
        hi += [objective.c]
        L = objective.tau_limit * np.ones(n)
        if isinstance(objective, Shortest):
            g += [ca.reshape(tau.T, -1, 1)]  # joint-major (i * K + k)
            lo += [np.repeat(-L, K)]
            hi += [np.repeat(L, K)]
            f = -s
        else:  # Equalize: log AM - log GM + the soft torque overrun (Eqs. 28, 36)
            a = ca.exp(log_a)
            Lm = ca.repmat(ca.DM(L), 1, K)
            rho = ca.fmax(0, tau - Lm) - ca.fmax(0, -Lm - tau)
            f = ca.log(ca.sum1(a) / n) - ca.sum1(log_a) / n + ca.sum1(ca.mtimes(rho ** 2, w))
        if objective.rate_limit is not None:
            joints = np.flatnonzero(np.isfinite(objective.rate_limit))
            rate = (tau[joints, 1:] - tau[joints, :-1]) / load.dt_s
            g += [ca.reshape(rate.T, -1, 1)]
            lo += [np.repeat(-objective.rate_limit[joints], K - 1)]
            hi += [np.repeat(objective.rate_limit[joints], K - 1)]
        S1 = ca.vertcat(*[ca.mtimes(abs_qd[i, :], w) for i in range(n)])
        if objective.avg_torque_limit is not None:
            jt = np.flatnonzero(np.isfinite(objective.avg_torque_limit))
            log_teq = (ca.log(af[jt] / ca.DM(load.af_scale[jt])) - ca.log(S1[jt])) / ca.DM(alpha[jt])
            g += [log_teq]
            lo += [np.full(jt.size, -np.inf)]
            hi += [np.log(objective.avg_torque_limit[jt])]
        if objective.avg_speed_limit is not None:
            js = np.flatnonzero(np.isfinite(objective.avg_speed_limit))
            g += [S1[js] / (mo.t_f_s * ca.DM(objective.avg_speed_limit[js]))]
            lo += [np.full(js.size, -np.inf)]
            hi += [np.ones(js.size)]
        self.clearance = None if objective.clearance is None else clearance_function(
            ca, objective.clearance, self.nx, objective.initial(x0)[: self.nx])
        if self.clearance is not None:
            cz = self.clearance(z[: self.nx])
            g += [cz]
            lo += [np.zeros(cz.shape[0])]
            hi += [np.full(cz.shape[0], np.inf)]
        self.nlp = {"x": z, "f": f, "g": ca.vertcat(*g)}
        self.lbg, self.ubg = np.concatenate(lo), np.concatenate(hi)
        b = np.array(objective.bounds(), float)
        self.lbx, self.ubx = b[:, 0], b[:, 1]

    def solve(self, x0, maxiter: int = 500, wall_s: float = 60.0) -> SolveResult:
        ca, o = self.ca, self.o
        t0 = time.perf_counter()
        opts = {"ipopt.max_iter": int(maxiter), "ipopt.max_wall_time": float(wall_s),
                "ipopt.print_level": 0, "print_time": False, "ipopt.tol": 1e-8,
                "ipopt.constr_viol_tol": 1e-8, "ipopt.mu_strategy": "adaptive",
                "ipopt.sb": "yes",
                # SX instead of MX graphs (faster evaluation); a callback cannot be expanded
                "expand": self.clearance is None}
        solver = ca.nlpsol("ipopt", "ipopt", self.nlp, opts)
        r = solver(x0=o.initial(np.asarray(x0, float)), lbx=self.lbx, ubx=self.ubx,
                   lbg=self.lbg, ubg=self.ubg)
        st = solver.stats()
        z = np.asarray(r["x"]).ravel()
        ok = bool(st.get("success", False))
        msg = str(st.get("return_status", "?"))
        its = int(st.get("iter_count", 0))
        return SolveResult(np.asarray(o.x_of(z)), ok, msg, its, its, its,
                           time.perf_counter() - t0)


def solve_casadi(objective, x0, *, maxiter: int = 500, wall_s: float = 60.0, ftol=None):
    """IPOPT (exact Hessian) on ``objective``'s problem from ``x0``."""
    return CasadiProblem(objective, x0).solve(x0, maxiter=maxiter, wall_s=wall_s)
