"""Inverse dynamics and its derivatives with Pinocchio (C++), built from the same screw chain.

The chain of :mod:`motion.robot` (a screw table, or a URDF read off Drake's plant with its
payload and locked joints merged) becomes a Pinocchio ``Model``: link i's joint frame sits on
its screw axis (at ``r_i = w_i x v_i`` in link i) with link i's orientation, so
``T_{i-1,i}(q) = M_i Trans(r_i) Rot(w_i, q) Trans(-r_i)`` exactly as Eq. (2); link inertias are
moved into that frame. ``PinocchioDynamics`` has the interface of :class:`motion.rnea.
InverseDynamics` (torques (N, K) and the Jacobian (K, N, 3N)), one C++ call per sample.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .robot import ScrewChain


def _se3(R, p) -> "pin.SE3":
    return pin.SE3(np.asarray(R, float), np.asarray(p, float))


def pinocchio_model(chain: ScrewChain) -> "pin.Model":
    """A Pinocchio model of the serial revolute ``chain`` (welded bodies already merged)."""
    model = pin.Model()
    model.gravity = pin.Motion(chain.gravity_base_m_s2, np.zeros(3))
    G = chain.G  # (N, 6, 6) spatial inertia in link frames, angular part first
    parent, r_prev = 0, np.zeros(3)
    for i in range(chain.dof):
        w, v = np.asarray(chain.S[i, :3], float), np.asarray(chain.S[i, 3:], float)
        r = np.cross(w, v)  # a point on the axis, in link i's frame
        M = np.asarray(chain.M[i], float)
        placement = _se3(np.eye(3), -r_prev) * _se3(M[:3, :3], M[:3, 3]) * _se3(np.eye(3), r)
        jid = model.addJoint(parent, pin.JointModelRevoluteUnaligned(w), placement, f"j{i + 1}")
        mass = G[i][3, 3]
        cx = G[i][:3, 3:] / mass  # m [c] -> [c]
        com = np.array([cx[2, 1], cx[0, 2], cx[1, 0]])
        I_cog = G[i][:3, :3] + mass * cx @ cx
        inertia = pin.Inertia(mass, com - r, I_cog)  # CoM in the joint frame (link frame - r)
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        parent, r_prev = jid, r
    return model


class PinocchioDynamics:
    """Torques and ``d tau / d(q, qd, qdd)`` over a sampled motion, Pinocchio's RNEA."""

    def __init__(self, chain: ScrewChain):
        self.model = pinocchio_model(chain)
        self.data = self.model.createData()
        self.n = chain.dof

    @staticmethod
    def _rows(*arrays):
        """(K, N) C-contiguous copies: Pinocchio reads each sample as one contiguous vector."""
        return [np.ascontiguousarray(np.atleast_2d(np.asarray(a, dtype=float)).T) for a in arrays]

    def torques(self, q, qd, qdd) -> np.ndarray:
        q, qd, qdd = self._rows(q, qd, qdd)
        m, d = self.model, self.data
        tau = np.empty_like(q)
        for k in range(q.shape[0]):
            tau[k] = pin.rnea(m, d, q[k], qd[k], qdd[k])
        return tau.T

    def mass_matrices(self, q) -> np.ndarray:
        """Joint-space inertia M(q) per sample (K, N, N), Pinocchio's CRBA."""
        (q,) = self._rows(q)
        m, d = self.model, self.data
        M = np.empty((q.shape[0], self.n, self.n))
        for k in range(q.shape[0]):
            M[k] = pin.crba(m, d, q[k])
        return np.triu(M) + np.swapaxes(np.triu(M, 1), 1, 2)  # CRBA fills the upper half only

    def torques_and_jacobian(self, q, qd, qdd):
        q, qd, qdd = self._rows(q, qd, qdd)
        K, n = q.shape
        m, d = self.model, self.data
        tau = np.empty((K, n))
        Jq, Jv, Ja = (np.empty((K, n, n)) for _ in range(3))
        for k in range(K):  # the returned matrices are Pinocchio's buffers: copy them out
            Jq[k], Jv[k], Ja[k] = pin.computeRNEADerivatives(m, d, q[k], qd[k], qdd[k])
            tau[k] = d.tau
        upper = np.triu(np.ones((n, n), dtype=bool))  # Pinocchio fills M's upper half only
        Ja = np.where(upper, Ja, np.swapaxes(Ja, 1, 2))
        return tau.T, np.concatenate([Jq, Jv, Ja], axis=2)
