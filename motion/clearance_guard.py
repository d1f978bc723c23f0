"""The pairs a solve does not constrain one by one, kept out of collision by one row per window.

:class:`motion.collision.ClearanceGrid` constrains, per window, each pair that comes within
``ACTIVE_MARGIN_M`` of the clearance on the motion a solve starts from (UR5 with its payload,
t_f = 2 s: 7 of 30 pairs). The other pairs were not constrained at all, and solves ran through
them: robustness seed 16 case03 (UR5, 1.13 kg, 5.7 s, m = 17), the max-min relaxation from the
uniform motion ended with wrist_2_link 404 mm below the floor, and wrist_3's maximisation 438 mm
below it; the 1 ms check then rejects such a motion, and the re-solve starting inside the floor
rarely gets out (``docs/solvers_failing.md``, point 3: 70-150 mm inside pairs not constrained on
the issue-15 cases). Constraining every pair instead cost 1.7x the wall there (the clearance rows
grow 49 -> 210 at m = 10).

So the other pairs get one row per window: ``min_{p, k in w} min(d_pk, c + GUARD_M) - c >= 0``
(``c`` the required clearance). The cap makes the row exactly ``GUARD_M`` while every such pair
stays ``GUARD_M`` beyond the clearance (zero gradient: no constraint on the step), and the
nearest pair's distance, with its gradient, once one comes closer. A min of continuous functions,
it is continuous; its gradient is the nearest pair's at its sample (as for the windowed peaks).

The distances are queried only where they can be below the cap: from the last distance known for
each pair and sample, a pair's distance changes by at most its lever arms times the joints'
motion (:func:`motion.sampled_distances.lever_arms`); a bound above the cap needs no query. At
the solve's start no pair needs one (they are all beyond ``ACTIVE_MARGIN_M`` > ``GUARD_M``).
"""

from __future__ import annotations

import numpy as np

GUARD_M = 0.05  # beyond the clearance: half of ClearanceGrid.ACTIVE_MARGIN_M


class Guard:
    """One clearance row per window for ``pairs`` (indices into ``scene.pairs``), the pairs a
    :class:`motion.collision.ClearanceGrid` does not constrain one by one; ``D0`` (pairs, K)
    their distances at the start ``Q0`` (N, K)."""

    def __init__(self, scene, pairs, D0, Q0, required_m: float, windows):
        self.scene, self.pairs = scene, np.asarray(pairs, int)
        self.cap_m = float(required_m) + GUARD_M
        self.required_m = float(required_m)
        self.windows = windows
        arms = scene.lever_arms
        self.arms = None if arms is None else arms[self.pairs]  # (P, N)
        # the last distance known of each pair and sample, and the configuration it was known at
        self.D_ref = np.array(D0, float)
        self.Q_ref = np.repeat(np.asarray(Q0, float)[None], len(self.pairs), axis=0)  # (P, N, K)
        self.queries = 0

    def capped(self, Q) -> np.ndarray:
        """(P, K): ``min(d, cap)`` at configurations Q (N, K), queried where a bound allows less."""
        P, K = self.D_ref.shape
        if not P:
            return self.D_ref
        if self.arms is None:  # no bound (a joint that is not revolute): query every distance
            need = np.ones((P, K), bool)
        else:
            moved = np.einsum("pn,pnk->pk", self.arms, np.abs(np.asarray(Q)[None] - self.Q_ref))
            need = self.D_ref - moved <= self.cap_m
        for k in np.flatnonzero(need.any(axis=0)).tolist():
            rows = np.flatnonzero(need[:, k])
            self.D_ref[rows, k] = self.scene.distances(Q[:, [k]], self.pairs[rows])[:, 0]
            self.Q_ref[rows, :, k] = Q[:, k]
            self.queries += rows.size
        out = np.full((P, K), self.cap_m)
        out[need] = np.minimum(self.D_ref[need], self.cap_m)
        return out

    def rows(self, C) -> np.ndarray:
        """The rows (one per window) of capped distances ``C`` (:meth:`capped`)."""
        if not C.shape[0]:
            return np.full(len(self.windows), GUARD_M)
        return np.array([C[:, w].min() for w in self.windows]) - self.required_m

    def nearest(self, C) -> list[tuple[int, int] | None]:
        """Per window: (pair index into ``scene.pairs``, sample) of its row's value, or None
        where the row is at the cap (no pair near: zero gradient)."""
        out = []
        for w in self.windows:
            if not C.shape[0]:
                out.append(None)
                continue
            p, k = np.unravel_index(int(np.argmin(C[:, w])), (C.shape[0], w.size))
            out.append(None if C[p, w[k]] >= self.cap_m else (int(self.pairs[p]), int(w[k])))
        return out
