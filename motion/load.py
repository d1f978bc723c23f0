"""Gearbox load of a test motion: torques, acceleration factors and their exact x-gradients.

``LoadModel.evaluate(x)`` samples the spline (linear in x), runs the vectorised RNEA with
forward-mode tangents, and chains ``dtau/dx = dtau/dq B + dtau/dqd B' + dtau/dqdd B''``
per sample. AFs follow Eq. (10) on the same samples (trapezoidal rule, see
:mod:`reliability.acceleration`); their gradient is the exact derivative of that sum.
With ``af_dt_s`` the AFs are taken on that finer grid instead, from the same samples' dynamics
(:mod:`motion.quadrature`); the torques stay the solve grid's. The last few evaluations are
cached: SLSQP asks for objective, constraints and their Jacobians at the same x separately.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from reliability.acceleration import acceleration_factor, trapezoid_weights

from .pin_dynamics import PinocchioDynamics
from .quadrature import FineAF
from .robot import Robot
from .trajectory import SplineMotion


@dataclass(frozen=True)
class LoadEval:
    """One evaluated motion. Arrays are (N, K); gradients carry x in the last axis."""

    qd_rad_s: np.ndarray
    tau_Nm: np.ndarray
    af: np.ndarray
    dtau_dx: np.ndarray | None = None  # (N, K, nx)
    daf_dx: np.ndarray | None = None  # (N, nx)


class LoadModel:
    """Torques and AFs of the spline motion ``motion`` on ``robot`` sampled every ``dt_s``."""

    def __init__(self, robot: Robot, motion: SplineMotion, dt_s: float, cache_size: int = 4,
                 af_dt_s: float | None = None):
        self.robot = robot
        self.motion = motion
        self.dt_s = float(dt_s)
        self.t_s = motion.time_grid(dt_s)
        # Pinocchio's C++ RNEA and its derivatives: 2.4x faster than the numpy RNEA per gradient
        # (1.31 vs 3.14 ms at K = 201, 5.9 vs 15.6 ms at K = 1001, paper robot; same on UR5 and
        # Panda) and 2.3x per value; both agree to 1e-15 (tests/test_dynamics.py)
        self.dynamics = PinocchioDynamics(robot.chain)
        m = motion.m
        self.B = np.stack([motion.basis(self.t_s, d) for d in range(3)])  # (3, K, m)
        self.B_free = self.B[:, :, 2:m - 2]  # (3, K, m-4)
        self.w = trapezoid_weights(self.t_s.size, self.dt_s)
        alpha = robot.alpha
        self.alpha = alpha
        self.af_scale = 1.0 / (motion.t_f_s * robot.tau_rate_Nm ** alpha * robot.speed_rate_rad_s)
        # AFs on this finer grid from the solve grid's dynamics (motion.quadrature); None: on
        # the solve grid itself (the paper's sum)
        self.fine = None if af_dt_s is None or af_dt_s >= self.dt_s else FineAF(
            motion, self.t_s, self.B_free, alpha, self.af_scale, af_dt_s)
        self._cache: OrderedDict[bytes, LoadEval] = OrderedDict()
        self._cache_size = cache_size

    def _states(self, x):
        P = self.motion.control_points(x)
        return [P @ self.B[d].T for d in range(3)]  # q, qd, qdd (N, K)

    def acceleration_factors(self, qd, tau) -> np.ndarray:
        return acceleration_factor(qd, tau, self.alpha, self.robot.tau_rate_Nm,
                                   self.robot.speed_rate_rad_s, self.dt_s)

    def speed_integral(self, e: LoadEval, grad: bool = False):
        """``S1_i = integral |qd_i| dt`` (Eq. 9 times t_f) and, with ``grad``, dS1/dx (N, nx).

        Floored at 1e-300 so that a joint at rest has a finite log.
        """
        S1 = np.maximum(np.abs(e.qd_rad_s) @ self.w, 1e-300)
        if not grad:
            return S1, None
        n, nf = self.motion.n, self.motion.n_free
        own = (self.w * np.sign(e.qd_rad_s)) @ self.B_free[1]  # (N, nf)
        dS1 = np.zeros((n, n * nf))
        for i in range(n):
            dS1[i, i * nf:(i + 1) * nf] = own[i]
        return S1, dS1

    def averages(self, e: LoadEval) -> tuple[np.ndarray, np.ndarray]:
        """The equivalent torque (Eq. 8) and average speed (Eq. 9) per joint as the solve
        constrains them (:meth:`motion.objective.Objective.average_constraints`): from ``e``'s
        AF (on ``af_dt_s``'s grid if set) and the solve grid's speed integral."""
        S1, _ = self.speed_integral(e)
        return ((e.af / self.af_scale) / S1) ** (1.0 / self.alpha), S1 / self.motion.t_f_s

    def evaluate(self, x, grad: bool = True) -> LoadEval:
        x = np.asarray(x, dtype=float)
        key = x.tobytes()
        hit = self._cache.get(key)
        if hit is not None and (hit.dtau_dx is not None or not grad):
            self._cache.move_to_end(key)
            return hit
        q, qd, qdd = self._states(x)
        if not grad:
            tau = self.dynamics.torques(q, qd, qdd)
            if self.fine is None:
                out = LoadEval(qd, tau, self.acceleration_factors(qd, tau))
            else:
                qd_f, tau_f, _ = self.fine.torques(self.motion.control_points(x), tau, qdd,
                                                   self.dynamics.mass_matrices(q))
                out = LoadEval(qd, tau, self.fine.af(qd_f, tau_f))
        else:
            out = self._evaluate_with_gradient(x, qd, qdd,
                                               *self.dynamics.torques_and_jacobian(q, qd, qdd))
        self._cache[key] = out
        while len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)
        return out

    def _evaluate_with_gradient(self, x, qd, qdd, tau, J) -> LoadEval:
        n, nf = self.motion.n, self.motion.n_free
        K = tau.shape[1]
        # J (K, N, 3N) -> (3, K, N, N): d tau_i / d{q, qd, qdd}_j ; x index = j * nf + l
        Jd = J.reshape(K, n, 3, n).transpose(2, 0, 1, 3)
        dtau_dx = np.einsum("dkij,dkl->ikjl", Jd, self.B_free, optimize=True).reshape(n, K, n * nf)
        if self.fine is not None:  # d tau / d qdd is M
            qd_f, tau_f, M_f = self.fine.torques(self.motion.control_points(x), tau, qdd, Jd[2])
            return LoadEval(qd, tau, self.fine.af(qd_f, tau_f), dtau_dx,
                            self.fine.af_gradient(qd_f, tau_f, M_f, dtau_dx))
        a = self.alpha[:, None]
        abs_tau = np.abs(tau)
        # d/dx of sum_k w |qd| |tau|^alpha: speed term (own joint only) + torque term
        g_tau = self.w * np.abs(qd) * a * abs_tau ** (a - 1) * np.sign(tau)  # (N, K)
        g_qd = self.w * np.sign(qd) * abs_tau ** a  # (N, K)
        daf = np.einsum("ik,ikx->ix", g_tau, dtau_dx)
        own = g_qd @ self.B_free[1]  # (N, nf)
        for i in range(n):
            daf[i, i * nf:(i + 1) * nf] += own[i]
        daf *= self.af_scale[:, None]
        return LoadEval(qd, tau, self.acceleration_factors(qd, tau), dtau_dx, daf)
