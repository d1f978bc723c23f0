"""Auxiliary objectives: stages and searches of the design, never a test mode themselves.

* :class:`MaxMin` -- the weakest joint's level, a relaxation of :class:`Shortest` (a start).
* :class:`MinMax` -- the strongest joint's lowest level: how low every joint can be held at
  once (:func:`motion.ranges.ceiling`).
* :class:`Reach` -- one joint's extreme AF within every limit (:mod:`motion.ranges`).
* :class:`Spread` -- the nearest equal-life motion in the least-squares sense (a start).
* :class:`Band` -- the narrowest band of the joints' levels (a start, and how close the
  joints can come to equal life at all: :func:`motion.ranges.closest`).

Each keeps :class:`motion.objective.Shortest`'s constraints (hard torque limits at the windowed
peaks, speeds, angles, rates, averages, clearance) and changes only what is optimised.
"""

from __future__ import annotations

import numpy as np

from .objective import Shortest


class MaxMin(Shortest):
    """Relaxation of :class:`Shortest`: ``max s`` s.t. ``log a_i(x) >= s`` -- the weakest joint.

    Its feasible set contains Shortest's, so from the uniform motion it can climb without
    holding six equalities at once; Shortest started from its optimum then only has to trim the
    joints that ended above the weakest. A stage of the ``shortest`` design, never a result.
    """

    name = "maxmin"
    settles = False  # run to its own test: a start, a bound or a width, not a level
    watches_spread = False  # it lifts the weakest joint, whatever the others do
    level_type = "ineq"
    ftol = 1e-6  # only a starting point for Shortest

    def initial(self, x0):
        e = self.load.evaluate(np.asarray(x0, float), grad=False)
        return np.concatenate([x0, [float(np.min(self.log_a(e)))]])


class MinMax(Shortest):
    """``min u`` s.t. ``log a_i(x) <= u`` for every joint: the lowest level under which every
    joint can be held at once, within every limit -- the mirror of :class:`MaxMin`.

    Every equal-life motion at level L has ``max_i a_i = L``, so L is no lower than this
    ceiling, and no higher than the bound (the weakest joint's maximum alone): a ceiling above
    the bound means the joints' ranges, held together, do not overlap
    (:meth:`motion.ranges.JointRanges.held_apart`). Measured at m = 17 and 31 from the uniform
    motion on robustness seed 34 (2026-12-25): four UR10 cases not found (the payload's CoM
    1.1-6.6 cm off the flange axis) and a Panda one came to 3.1x-13.9x above their bounds
    (wrist_3's or joint 7's maximum alone), converged in 470-1820 iterations (5-64 s); ten found
    cases' ceilings were 2.5x-310x below their found levels, as they must be. A search may
    stop once its ceiling is below ``stop_level``: from there it can decide nothing.
    """

    name = "minmax"
    settles = False  # run to its own test: a bound, not a level
    equal_life = False
    watches_spread = False  # it lowers the strongest joint, whatever the others do
    ftol = 1e-6
    stop_level = 0.0  # 1 / h: a ceiling below it decides nothing (0: run to the end)
    done_message = "stopped: the ceiling is below the bound, so it decides nothing"

    @classmethod
    def below(cls, stop_level: float) -> type:
        return type("MinMax", (cls,), {"stop_level": float(stop_level)})

    def done(self, z) -> bool:
        if self.stop_level <= 0:
            return False
        e = self.load.evaluate(self.x_of(z), grad=False)
        return bool(np.max(np.exp(self.log_a(e))) < self.stop_level)

    def initial(self, x0):
        e = self.load.evaluate(np.asarray(x0, float), grad=False)
        return np.concatenate([x0, [float(np.max(self.log_a(e)))]])

    def fun(self, z):
        return float(z[-1])

    def jac(self, z):
        g = np.zeros(len(z))
        g[-1] = 1.0
        return g

    def level_constraints(self):
        """``u - log a_i(x) >= 0`` for every joint."""
        def fun(z):
            return z[-1] - self.log_a(self.load.evaluate(self.x_of(z), grad=False))

        def jac(z):
            e = self.load.evaluate(self.x_of(z), grad=True)
            return np.hstack([-e.daf_dx / e.af[:, None], np.ones((self.n, 1))])

        return [{"type": "ineq", "fun": fun, "jac": jac}]


class Reach(Shortest):
    """The extreme AF one joint can reach within every limit: ``max`` (``sense = +1``) or
    ``min`` (``-1``) of ``log AF_j`` -- no equal-life condition, hard torque limits as in
    :class:`Shortest`, the same speed, angle, rate and average constraints.

    The largest common level of any equal-life motion is ``min_j max AF_j / T_n,j``, so these
    solves bound what ``shortest`` can reach and tell whether equal life is possible at all.
    Build one with :meth:`of`.
    """

    name = "reach"
    # may stop once its AF settled, as Shortest's level (motion.slsqp.solve's ``settle``):
    # UR5 + 4 kg at 2 s, its bound searched again at m = 31 was flat within 0.1 % from about
    # iteration 120 and ran 895 (64.6 s of the case's 123 s; benchmarks.md)
    settles = True
    settles_on = "AF"  # the settle rule's message: one joint's AF, not a common level
    n_extra = 0
    equal_life = False
    watches_spread = False
    # on log AF: stop when an iteration gains < 1e-4 relative. Paper robot, t_f = 2 s, three
    # starts per joint: maxima within 0.3 % of those at 1e-6, in 7.7 s instead of 13.5 s
    ftol = 1e-4
    joint, sense = 0, 1.0
    stop_af = 0.0  # a minimum below this AF is deep enough: the solve ends there
    done_message = "stopped: AF below the level that can matter"

    @classmethod
    def of(cls, joint: int, sense: float, stop_af: float = 0.0) -> type:
        word = "max" if sense > 0 else "min"
        return type(f"Reach{word.title()}{joint}", (cls,), {
            "joint": int(joint), "sense": float(np.sign(sense)), "stop_af": float(stop_af)})

    def done(self, z) -> bool:
        if self.sense > 0 or self.stop_af <= 0:
            return False
        return bool(self.load.evaluate(self.x_of(z), grad=False).af[self.joint] < self.stop_af)

    def level_constraints(self):
        return []

    def initial(self, x0):
        return np.asarray(x0, dtype=float).copy()

    def fun(self, z):
        e = self.load.evaluate(self.x_of(z), grad=False)
        return -self.sense * float(np.log(e.af[self.joint]))

    def jac(self, z):
        e = self.load.evaluate(self.x_of(z), grad=True)
        return -self.sense * e.daf_dx[self.joint] / e.af[self.joint]


class Spread(Shortest):
    """``min 1/2 sum_i (log a_i - s)^2`` over x and s, with hard torque limits: the nearest
    equal-life motion in the least-squares sense, a *start* for :class:`Equalize` and
    :class:`Shortest` where their equality constraints cannot be met from far away.

    Why: from a motion whose AFs differ by decades (Panda at t_f = 2 s: 1.4e-4 ... 0.35), SLSQP
    with six or seven equalities takes steps it cannot complete ("Positive directional
    derivative", CV 150-200 % after 400-500 iterations); the least-squares residual has no
    constraint to violate and its Gauss-Newton structure gives BFGS a well-scaled Hessian (UR5
    with its 4 kg payload: CV 0.03 % after 30 iterations from the uniform motion).
    """

    name = "spread"
    settles = False  # run to its own test: a start, a bound or a width, not a level
    ftol = 1e-12

    def level_constraints(self):
        return []

    def fun(self, z):
        r = self.log_a(self.load.evaluate(self.x_of(z), grad=False)) - z[-1]
        return 0.5 * float(r @ r)

    def jac(self, z):
        e = self.load.evaluate(self.x_of(z), grad=True)
        r = self.log_a(e) - z[-1]
        return np.append(r @ (e.daf_dx / e.af[:, None]), -r.sum())


class Band(Shortest):
    """``min u - l`` s.t. ``l <= log a_i <= u`` for every joint: the narrowest band that holds
    every joint's level, within every limit. Zero width is equal life.

    Why: :class:`Spread`'s least squares and the equalities of :class:`Equalize` and
    :class:`Shortest` all stall on cases where one joint can only rise with the others (Panda,
    payload 3.9 cm off the flange axis: joint 7 at AF 0.003 with joints 1-6 at 0.01-0.014,
    unmoved for 3000 iterations). The band's constraints are inequalities that any motion meets
    with ``l`` and ``u`` set to its extremes, so SLSQP never starts infeasible, and its optimum
    says how close to equal life the joints can come from that start: that case's optimum at
    m = 17 is joints 1-6 equal at AF 0.0128 with joint 7 at 0.0029 (4.5x apart), while the UR5 +
    4 kg case ends within 15 % and a Shortest solve from there is found (AF 0.0307).
    """

    name = "band"
    settles = False  # run to its own test: a start, a bound or a width, not a level
    n_extra = 2  # l, u after x
    equal_life = False
    watches_spread = False  # its width is its objective, run to its own test (closest's verdict)
    ftol = 1e-9

    def initial(self, x0):
        la = self.log_a(self.load.evaluate(np.asarray(x0, float), grad=False))
        return np.concatenate([x0, [float(la.min()), float(la.max())]])

    def fun(self, z):
        return float(z[-1] - z[-2])

    def jac(self, z):
        g = np.zeros(len(z))
        g[-2], g[-1] = -1.0, 1.0
        return g

    def level_constraints(self):
        one, zero = np.ones((self.n, 1)), np.zeros((self.n, 1))

        def fun(z):
            la = self.log_a(self.load.evaluate(self.x_of(z), grad=False))
            return np.concatenate([la - z[-2], z[-1] - la])

        def jac(z):  # rows: d/d(x, l, u) of log a_i - l, then of u - log a_i
            e = self.load.evaluate(self.x_of(z), grad=True)
            d = e.daf_dx / e.af[:, None]
            return np.vstack([np.hstack([d, -one, zero]), np.hstack([-d, zero, one])])

        return [{"type": "ineq", "fun": fun, "jac": jac}]
