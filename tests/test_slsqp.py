"""SLSQP driven by motion.slsqp: SciPy's steps from a cold start, and a start from a given
quasi-Newton matrix (the correction rounds of an auto-m study, motion.solver.optimize)."""

from dataclasses import replace

import numpy as np
from scipy.optimize import minimize as scipy_minimize

import motion.solver as solver
from motion import slsqp
from motion.objective import Shortest

# A curved, badly scaled objective with an equality, an inequality and bounds: SLSQP needs
# tens of iterations on it from the identity.
SCALE = np.array([1.0, 30.0, 0.2, 8.0, 3.0])


def _f(x):
    y = SCALE * x
    return float(np.sum((y - 1.0) ** 2) + 0.5 * np.sum(y[:-1] ** 2 * y[1:] ** 2))


def _g(x):
    y = SCALE * x
    dy = 2.0 * (y - 1.0)
    dy[:-1] += y[:-1] * y[1:] ** 2
    dy[1:] += y[:-1] ** 2 * y[1:]
    return dy * SCALE


def _problem(shift=0.0):
    cons = [{"type": "eq", "fun": lambda x: np.array([x.sum() - 1.0 - shift]),
             "jac": lambda x: np.ones((1, x.size))},
            {"type": "ineq", "fun": lambda x: np.array([x[0] - 0.1, 2.0 - x[3] - x[4]]),
             "jac": lambda x: np.array([[1.0, 0, 0, 0, 0], [0, 0, 0, -1.0, -1.0]])}]
    bounds = [(-2.0, 2.0), (-1.0, None), (None, None), (-3.0, 3.0), (0.0, 5.0)]
    return dict(bounds=bounds, constraints=cons)


X0 = np.array([0.5, 0.2, -0.3, 0.1, 0.9])


def test_a_cold_start_takes_scipys_steps_bit_for_bit():
    for maxiter in (3, 100):
        ref = scipy_minimize(_f, X0, jac=_g, method="SLSQP", **_problem(),
                             options={"maxiter": maxiter, "ftol": 1e-12})
        got = slsqp.minimize(_f, _g, X0, **_problem(), maxiter=maxiter, ftol=1e-12)
        assert np.array_equal(got.x, ref.x) and got.fun == ref.fun
        assert (got.nit, got.nfev, got.njev, got.message) == (ref.nit, ref.nfev, ref.njev,
                                                              ref.message)


def test_the_matrix_is_the_identity_before_any_update_and_kept_by_a_warm_entry():
    cold = slsqp.minimize(_f, _g, X0, **_problem(), maxiter=1, ftol=1e-12)
    assert np.array_equal(cold.hessian.matrix(), np.eye(X0.size))
    learnt = slsqp.minimize(_f, _g, X0, **_problem(), maxiter=100, ftol=1e-12).hessian
    B = learnt.matrix()
    assert not np.allclose(B, np.eye(X0.size), atol=0.1)
    assert np.allclose(B, B.T) and np.all(np.linalg.eigvalsh(B) > 0)
    # entered with it and stopped before its first QP: the no-op update left it as it was
    kept = slsqp.minimize(_f, _g, X0, **_problem(), maxiter=1, ftol=1e-12, warm=learnt)
    assert np.allclose(kept.hessian.matrix(), B, rtol=1e-10, atol=1e-12 * np.abs(B).max())


def test_a_round_after_a_small_change_needs_fewer_iterations_from_the_matrix_before():
    first = slsqp.minimize(_f, _g, X0, **_problem(), maxiter=200, ftol=1e-12)
    assert first.success
    # the next round: the equality moved a little, as a correction round's limits do
    cold = slsqp.minimize(_f, _g, first.x, **_problem(0.02), maxiter=200, ftol=1e-12)
    warm = slsqp.minimize(_f, _g, first.x, **_problem(0.02), maxiter=200, ftol=1e-12,
                          warm=first.hessian)
    assert cold.success and warm.success
    assert np.allclose(warm.x, cold.x, atol=1e-5)
    assert warm.nit < cold.nit / 2, (warm.nit, cold.nit)


def test_the_matrix_is_kept_when_a_callback_ends_the_solve(planar_design):
    p, motion, d = planar_design
    obj = Shortest(solver.LoadModel(p.robot, motion, p.dt_s), p.T_n_h, p.safeguards)
    done = solver.solve(obj, d.cases["shortest"].x, maxiter=200, settle=5, keep_hessian=True)
    assert done.converged and done.message.startswith("stopped: the level moved")
    assert done.hessian is not None and done.hessian.n == obj.initial(d.cases["shortest"].x).size
    assert solver.solve(obj, d.cases["shortest"].x, maxiter=200, settle=5).hessian is None


def test_warm_rounds_start_each_later_round_from_the_round_before(planar_design, monkeypatch):
    p, motion, d = planar_design
    calls, real = [], solver.solve

    def rec(obj, x0, **kw):
        out = real(obj, x0, **kw)
        calls.append((kw.get("warm"), out.hessian))
        return out
    monkeypatch.setattr(solver, "solve", rec)
    x0 = d.cases["shortest"].x
    c = replace(p, warm_rounds=True).optimize(motion, [Shortest], x0=x0, verify_drake=False)
    assert c.rounds == len(calls) >= 2
    assert calls[0][0] is None
    assert all(warm is prev[1] for (warm, _), prev in zip(calls[1:], calls))
    calls.clear()
    p.optimize(motion, [Shortest], x0=x0, verify_drake=False)  # the paper's: from the identity
    assert all(warm is None and h is None for warm, h in calls)
