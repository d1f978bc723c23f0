"""An equal-life solve stops once its joints came no closer (issue 15): over ``progress``
iterations the smallest spread of its iterates' log AFs shrank by less than PROGRESS_SHRINK
(motion.slsqp.ProgressWatch). Only auto-m studies set it (tests/test_later_rounds.py); the
paper's runs are unchanged."""

from types import SimpleNamespace

import numpy as np

from motion.slsqp import (NO_PROGRESS, PROGRESS_NEAR, PROGRESS_SHRINK, UNFINISHED,
                           ProgressWatch, solve)


def _spreads(watch, spreads):
    return [watch.stuck(np.array([0.0, s])) for s in spreads]


def test_the_watch_fires_once_the_smallest_spread_shrank_too_little():
    n = 4
    assert PROGRESS_SHRINK == 0.05
    # shrinking 10 % per iterate: never
    assert not any(_spreads(ProgressWatch(n), [2.0 * 0.9 ** k for k in range(30)]))
    # a plateau: the first iterate whose window (n back) shrank less than 5 %
    hits = _spreads(ProgressWatch(n), [2.0, 1.0, 0.99, 0.98, 0.97, 0.96, 0.955])
    assert hits == [False] * 5 + [True, True]  # 0.96 vs 1.0: 4 %; 0.97 vs 2.0 did not fire
    # the best so far counts, not the last iterate: a wander up does not reset the window
    hits = _spreads(ProgressWatch(n), [1.0, 0.5, 3.0, 4.0, 3.0, 0.49])
    assert hits == [False] * 5 + [True]
    # near equal life it is left alone, and n = 0 never fires
    assert not any(_spreads(ProgressWatch(n), [0.9 * PROGRESS_NEAR] * 20))
    assert not any(_spreads(ProgressWatch(0), [1.0] * 20))


class _Apart:
    """Rosenbrock from (-1.2, 1) (SLSQP needs tens of iterations) with two 'joints' whose AFs
    stay 10x apart whatever the iterate."""

    ftol = 1e-10

    def __init__(self, watches):
        self.watches_spread = watches
        self.load = SimpleNamespace(evaluate=lambda x, grad=False: SimpleNamespace(
            af=np.array([1.0, 10.0])))

    def x_of(self, z):
        return np.asarray(z)

    def initial(self, x0):
        return np.asarray(x0, float)

    def bounds(self):
        return None

    def constraints(self):
        return []

    def log_a(self, e):
        return np.log(e.af)

    def fun(self, z):
        return float(100 * (z[1] - z[0] ** 2) ** 2 + (1 - z[0]) ** 2)

    def jac(self, z):
        return np.array([-400 * z[0] * (z[1] - z[0] ** 2) - 2 * (1 - z[0]),
                         200 * (z[1] - z[0] ** 2)])


def test_a_solve_whose_joints_come_no_closer_stops_unconverged():
    x0 = [-1.2, 1.0]
    free = solve(_Apart(True), x0, maxiter=200)
    assert free.converged and free.iterations > 10
    np.testing.assert_allclose(free.x, [1.0, 1.0], atol=1e-4)
    cut = solve(_Apart(True), x0, maxiter=200, progress=5)
    assert not cut.converged and cut.iterations == 5
    assert cut.message.startswith(NO_PROGRESS) and cut.message.startswith(UNFINISHED)
    assert cut.message.endswith("in 5 iterations (still 10x apart at best)")
    # an objective that does not aim at equal life (relaxations, the band) is left alone
    other = solve(_Apart(False), x0, maxiter=200, progress=5)
    assert (other.message, other.iterations) == (free.message, free.iterations)
