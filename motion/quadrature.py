"""AFs of Eq. (10) at the 1 ms verification's accuracy from the solve grid's dynamics.

The solve grid (10 ms) integrates ``|omega| |tau|^alpha`` with an error of 0.1-0.5 % at m = 17
and 1-2 % at m = 31 against the 1 ms check: the torque peaks between its samples and the kinks
of ``|omega|``. A solve that ends equal on the grid is then apart at 1 ms, and
:func:`motion.solver.optimize` solves again with the 1 ms / grid ratios folded in, SLSQP's
quasi-Newton matrix reset. Measured on robustness seed 19 (2026-12-23): at m = 17, 14 solves of
four cases, 5 took a second round because their 1 ms CV was 0.04-0.17 % (5 more for the
clearance), 39 % of all iterations in later rounds; at m = 31 (UR10, 9.41 kg, 1.7 s) the first
rounds ended at 0.96 % and 2.1 % and the second rounds did not converge.

Here ``omega`` and ``qdd`` come from the spline itself on the fine grid, exactly, and the torque
``tau = M(q) qdd + h(q, qd)`` is rebuilt there from its smooth parts: ``M`` and ``h = tau - M
qdd`` on the solve grid, each interpolated by local cubics (Catmull-Rom), times the exact
``qdd``. Measured against the 1 ms RNEA (seed 19, UR10 and Panda, m = 17 and 31, the uniform
motion and a Shortest optimum): AF within 1e-6 - 2e-5 (one joint of a Panda uniform motion
3.5e-4), against 1.2e-3 - 2.3e-2 for the grid's trapezoid and 6e-5 - 2.9e-3 for the torque
itself interpolated the same way.

Gradient: the value is ``C tau_g + (C M_g)(qdd_f - C qdd_g)`` (``C`` the interpolation
matrix), identical to the above; its derivative is taken exactly but for ``dM/dx``, which only
multiplies ``qdd_f - C qdd_g``, the interpolation error of ``qdd``.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse

from reliability.acceleration import damage_rate, trapezoid_weights

from .trajectory import SplineMotion


def catmull_rom(t_grid: np.ndarray, t_fine: np.ndarray) -> sparse.csr_matrix:
    """Matrix C (fine, grid) of local cubic (Catmull-Rom) interpolation on the uniform grid
    ``t_grid``; the ends use a neighbour extrapolated linearly. Exact for quadratics inside."""
    h = t_grid[1] - t_grid[0]
    K = t_grid.size
    i = np.clip(np.floor((t_fine - t_grid[0]) / h + 1e-9).astype(int), 0, K - 2)
    u = np.clip((t_fine - t_grid[i]) / h, 0.0, 1.0)
    w = 0.5 * np.stack([-u + 2 * u**2 - u**3, 2 - 5 * u**2 + 3 * u**3,
                        u + 4 * u**2 - 3 * u**3, -u**2 + u**3], axis=1)  # on i-1 .. i+2
    rows = np.repeat(np.arange(t_fine.size), 4)
    cols = (i[:, None] - 1 + np.arange(4)).ravel()
    vals = w.ravel()
    lo, hi = cols < 0, cols > K - 1  # extrapolated: y_-1 = 2 y_0 - y_1, y_K = 2 y_K-1 - y_K-2
    keep = ~(lo | hi)
    rows = np.concatenate([rows[keep], rows[lo], rows[lo], rows[hi], rows[hi]])
    cols = np.concatenate([cols[keep], np.zeros(lo.sum(), int), np.ones(lo.sum(), int),
                           np.full(hi.sum(), K - 1), np.full(hi.sum(), K - 2)])
    vals = np.concatenate([vals[keep], 2 * vals[lo], -vals[lo], 2 * vals[hi], -vals[hi]])
    return sparse.csr_matrix((vals, (rows, cols)), shape=(t_fine.size, K))  # sums duplicates


class FineAF:
    """Eq. (10) on the fine grid ``dt_s`` of ``motion`` from the dynamics on ``t_grid``."""

    def __init__(self, motion: SplineMotion, t_grid: np.ndarray, B_free_grid: np.ndarray,
                 alpha: np.ndarray, af_scale: np.ndarray, dt_s: float):
        self.motion, self.alpha, self.af_scale = motion, alpha, af_scale
        self.t_s = motion.time_grid(dt_s)
        self.C = catmull_rom(t_grid, self.t_s)
        m = motion.m
        self.B1 = motion.basis(self.t_s, 1)  # (F, m)
        self.B2 = motion.basis(self.t_s, 2)
        self.B1_free = self.B1[:, 2:m - 2]
        # d(qdd_f - C qdd_g)/dx of a joint's own free control points: constant
        self.D = self.B2[:, 2:m - 2] - self.C @ B_free_grid[2]
        self.w = trapezoid_weights(self.t_s.size, dt_s)

    def states(self, P: np.ndarray):
        """Exact speed and acceleration (N, F) on the fine grid of control points ``P``."""
        return P @ self.B1.T, P @ self.B2.T

    def torques(self, P, tau_g, qdd_g, M_g):
        """Fine-grid speed, torque and the interpolated mass matrices (F, N, N)."""
        n = tau_g.shape[0]
        qd_f, qdd_f = self.states(P)
        M_f = np.asarray(self.C @ M_g.reshape(M_g.shape[0], -1)).reshape(-1, n, n)
        miss = (qdd_f.T - self.C @ qdd_g.T)  # (F, N): what interpolating qdd would miss
        tau_f = (self.C @ tau_g.T + np.einsum("fij,fj->fi", M_f, miss)).T
        return qd_f, tau_f, M_f

    def af(self, qd_f, tau_f) -> np.ndarray:
        return damage_rate(qd_f, tau_f, self.alpha) @ self.w * self.af_scale

    def af_gradient(self, qd_f, tau_f, M_f, dtau_dx_g) -> np.ndarray:
        """d AF / dx (N, nx) from the grid's exact torque Jacobian ``dtau_dx_g`` (N, K, nx)."""
        n, nf = self.motion.n, self.motion.n_free
        a = self.alpha[:, None]
        abs_tau = np.abs(tau_f)
        p = abs_tau ** (a - 1)  # one power for both terms: |tau|^a = p |tau|
        g_tau = (self.w * a) * np.abs(qd_f) * p * np.sign(tau_f)  # (N, F)
        g_qd = self.w * np.sign(qd_f) * (p * abs_tau)
        daf = np.einsum("ik,ikx->ix", (self.C.T @ g_tau.T).T, dtau_dx_g)  # C tau_g
        # (C M_g)(qdd_f - C qdd_g): joint j's own control points move its qdd
        A = (g_tau.T[:, :, None] * M_f).reshape(-1, n * n)  # (F, N N): g_if M_f,ij
        daf += (A.T @ self.D).reshape(n, n * nf)  # sum over f of g_if M_f,ij D_fl
        own = g_qd @ self.B1_free  # (N, nf)
        for i in range(n):
            daf[i, i * nf:(i + 1) * nf] += own[i]
        return daf * self.af_scale[:, None]
