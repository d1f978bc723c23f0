"""Recursive Newton-Euler inverse dynamics in Lie-group form, Eqs. (1)-(6), vectorised over time.

``InverseDynamics(chain).torques(q, qd, qdd)`` evaluates all K samples of a motion at once.
``torques_and_jacobian`` also returns ``d tau / d(q, qd, qdd)`` by forward-mode differentiation:
every twist and wrench is a (K, 6, C) array whose column 0 is the value and columns 1..3N its
tangents with respect to (q, qd, qdd), and each step of the recursion applies the product rule.
The only q-dependence is through ``Ad_{T_{i,i-1}}``, whose derivative in ``q_i`` is
``-ad_{S_i} Ad``. Drake's ``CalcInverseDynamics`` is the authority this is tested against.
"""

from __future__ import annotations

import numpy as np

from .robot import ScrewChain
from .spatial import ad_matrix, adjoint, coad_matrix, inverse


class InverseDynamics:
    """Numpy RNEA for one :class:`ScrewChain`; stateless after construction."""

    def __init__(self, chain: ScrewChain):
        self.n = chain.dof
        self.S = np.asarray(chain.S, dtype=float)
        self.ad_S = ad_matrix(self.S)  # (N, 6, 6)
        self.Ad_Minv = np.array([adjoint(inverse(M)) for M in np.asarray(chain.M, float)])
        # A revolute screw satisfies ad_S^3 = -ad_S, so Ad_{exp(-S q)} = 1 - sin q ad_S
        # + (1 - cos q) ad_S^2: one broadcast sum per joint instead of an exponential per sample.
        self._Ad_sin = self.ad_S @ self.Ad_Minv
        self._Ad_cos = self.ad_S @ self.ad_S @ self.Ad_Minv
        self.G = chain.G
        # the base accelerates against gravity (angular part first)
        self.Vd0 = np.concatenate([np.zeros(3), -chain.gravity_base_m_s2])

    def torques(self, q, qd, qdd) -> np.ndarray:
        """Joint torques (N, K) for joint angles, speeds, accelerations of shape (N, K)."""
        return self._rnea(q, qd, qdd, derivatives=False)[..., 0].T

    def torques_and_jacobian(self, q, qd, qdd):
        """``tau`` (N, K) and ``dtau`` (K, N, 3N): ``dtau[k, i, :]`` = d tau_i / d(q, qd, qdd)."""
        out = self._rnea(q, qd, qdd, derivatives=True)
        return out[..., 0].T, out[..., 1:]

    def _rnea(self, q, qd, qdd, derivatives: bool) -> np.ndarray:
        q, qd, qdd = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (q, qd, qdd))
        n, K = q.shape
        C = 1 + 3 * n if derivatives else 1
        # Ad_{T_{i,i-1}} = Ad_{exp(-S_i q_i)} Ad_{M_i^-1}, one 6x6 per sample.
        sin, one_minus_cos = np.sin(q)[..., None, None], (1.0 - np.cos(q))[..., None, None]
        Ad = self.Ad_Minv[:, None] - sin * self._Ad_sin[:, None] + one_minus_cos * self._Ad_cos[:, None]

        def add_input(X, values, block, i):
            """X += S_i * u for input u = values[i], seeded in its own tangent direction."""
            X[..., 0] += values[i][:, None] * self.S[i]
            if derivatives:
                X[..., 1 + block * n + i] += self.S[i]

        def transport(i, X):
            Y = Ad[i] @ X
            if derivatives:
                Y[..., 1 + i:2 + i] -= self.ad_S[i] @ Y[..., :1]
            return Y

        V = np.zeros((K, 6, C))
        Vd = np.zeros((K, 6, C))
        Vd[:, :, 0] = self.Vd0
        Vs, Vds = [], []
        for i in range(n):
            V = transport(i, V)
            add_input(V, qd, 1, i)
            # ad_V (S qd) = -(ad_S V) qd: a constant matrix, then the dual product with qd
            adSV = self.ad_S[i] @ V
            Vd = transport(i, Vd)
            Vd -= adSV * qd[i][:, None, None]
            if derivatives:
                Vd[..., 1 + n + i] -= adSV[..., 0]
            add_input(Vd, qdd, 2, i)
            Vs.append(V)
            Vds.append(Vd)

        F = np.zeros((K, 6, C))
        tau = np.empty((K, n, C))
        for i in reversed(range(n)):
            if i + 1 < n:
                AdT = np.swapaxes(Ad[i + 1], -1, -2)
                F_next = F
                F = AdT @ F_next
                if derivatives:  # d/dq_{i+1} (Ad^T F) = -Ad^T ad_S^T F
                    F[..., 2 + i:3 + i] -= AdT @ (self.ad_S[i + 1].T @ F_next[..., :1])
            V_i, G = Vs[i], self.G[i]
            # ad_V^T (G V); product rule: d = (ad_V^T G + coad(G V)) dV, one 6x6 per sample
            adVT = np.swapaxes(ad_matrix(V_i[..., 0]), -1, -2)
            P0 = V_i[..., :1]
            P0 = G @ P0
            coriolis = np.empty_like(V_i)
            coriolis[..., :1] = adVT @ P0
            if derivatives:
                coriolis[..., 1:] = (adVT @ G + coad_matrix(P0[..., 0])) @ V_i[..., 1:]
            F = F + G @ Vds[i] - coriolis
            tau[:, i, :] = np.einsum("j,kjc->kc", self.S[i], F)
        return tau
