"""The clearance constraints of a solve: per checked pair and window, on a coarse time grid.

The 1 ms verification (:func:`motion.collision.check`) checks every pair at every sample; a
solve constrains only the pairs that can come near the clearance, on a coarse grid, and the
correction rounds of :func:`motion.solver.optimize` fold in what that grid missed.
"""

from __future__ import annotations

import numpy as np

from .collision import Scene
from .trajectory import peak_windows

# The solve checks clearance every CLEARANCE_DT_S and the 1 ms verification corrects what falls
# between (the minimum of a smooth distance curve is flat: d ~ d0 + a t^2 / 2 misses at most
# a h^2 / 8, 2 mm for a = 10 m/s^2 and h = 40 ms); WINDOWS_PER_SPAN minima per pair and knot
# span are constraints. UR5 with its payload, t_f = 2 s, both objectives and ranges: 20 ms and
# 2 windows took 85 s, 40 ms and 1 window 38 s, for the same status (found).
CLEARANCE_DT_S = 0.04
WINDOWS_PER_SPAN = 1  # up to m = 10's 7 spans; half as many per span beyond (peak_windows)


class ClearanceGrid:
    """Clearance constraints of a spline motion on a coarse grid: per checked pair and window,
    the smallest distance minus the required one (>= 0), and its exact x-gradient.

    Only pairs within ``ACTIVE_MARGIN_M`` of the clearance somewhere on the motion a solve
    starts from are constraints of that solve (UR5 with its payload, t_f = 2 s: 7 of 30 pairs
    from the uniform motion), and the pairs named in ``pairs`` wherever they are; the 1 ms
    verification checks every pair, and a pair it finds too close is a constraint of the round
    that follows, which starts from the motion that came too close; if that round ends deep
    inside too, the rounds start again from their first start with the pairs hit named
    (:func:`motion.solver.optimize`)."""

    ACTIVE_MARGIN_M = 0.10

    def __init__(self, scene: Scene, motion, solve_dt_s: float, required_m: float,
                 times_s=(), pairs=()):
        self.scene, self.motion, self.required_m = scene, motion, float(required_m)
        self.named = np.isin(scene.names, list(pairs))  # constrained from wherever they start
        stride = max(1, round(CLEARANCE_DT_S / solve_dt_s))
        t = motion.time_grid(solve_dt_s)[::stride]
        if t[-1] < motion.t_f_s:
            t = np.append(t, motion.t_f_s)
        if len(times_s):  # pinned where the 1 ms check found the clearance missed
            t = np.unique(np.concatenate([t, np.clip(times_s, 0.0, motion.t_f_s)]))
        self.t_s = t
        self.B_all = motion.basis(t, 0)  # (K, m)
        self.B = self.B_all[:, 2:motion.m - 2]  # (K, nf): dq_i/dx_il
        spans = motion.m - motion.k
        self.windows = [w for w in np.array_split(np.arange(t.size),
                                                  peak_windows(spans, WINDOWS_PER_SPAN))
                        if w.size]
        self.active = None  # pair indices, chosen at the first evaluation (the solve's start)
        self._key = None

    def _distances(self, x) -> np.ndarray:
        key = np.asarray(x, float).tobytes()
        if key != self._key:
            Q = self.motion.control_points(x) @ self.B_all.T
            if self.active is None:
                D = self.scene.distances(Q)
                self.active = np.flatnonzero((D.min(axis=1) < self.required_m
                                              + self.ACTIVE_MARGIN_M) | self.named)
                D = D[self.active]
            else:
                D = self.scene.distances(Q, self.active)
            self._key, self._D, self._Q = key, D, Q
        return self._D

    def values(self, x) -> np.ndarray:
        D = self._distances(x)
        if not D.shape[0]:
            return np.zeros(0)
        return np.concatenate([D[:, w].min(axis=1) for w in self.windows]) - self.required_m

    def jacobian(self, x) -> np.ndarray:
        D = self._distances(x)
        n, nf = self.motion.n, self.motion.n_free
        P, W = D.shape[0], len(self.windows)
        if not P:
            return np.zeros((0, n * nf))
        # the sample of each (window, pair) minimum: row iw * P + ip (windows are disjoint, so
        # no (sample, pair) is asked twice)
        k_min = np.stack([w[np.argmin(D[:, w], axis=1)] for w in self.windows]).ravel()  # (W*P)
        ip = np.tile(np.arange(P), W)
        _, g = self.scene.gradient_rows(self._Q, k_min, self.active[ip])  # (W*P, N)
        return (g[:, :, None] * self.B[k_min][:, None, :]).reshape(P * W, n * nf)
