"""Exact gradients (motion.load, motion.objective) against central finite differences.

Everything SLSQP sees is differentiated by hand: the RNEA's forward-mode tangents chained
through the spline basis (``LoadModel.dtau_dx``), the AF sum's derivative (``daf_dx``), the
``Equalize`` objective with its torque-overrun penalty, and the constraint Jacobians of
``Shortest`` (level equalities, windowed hard torque limit, linear speed limit) and of the
optional torque-rate bound. Each is compared with central differences of the value it claims to
differentiate.

Step and tolerance. Central differences with h = 2e-6 rad (close to the optimal eps^(1/3) ~ 6e-6
for O(1) inputs) have truncation error ~h^2 |f'''| ~ 1e-12 and round-off ~eps |f| / h ~ 1e-10
relative, so 1e-5 relative leaves four orders of margin for the true error and catches any wrong
term (a wrong term is O(1) relative). Non-smooth spots: the AF integrand has |omega| (kink at a
speed zero-crossing) and the windowed peaks have argmax switches. The test points are the
paper's uniform start (every joint moves monotonically: speed is zero only at t = 0 and t_f,
where it is zero for every x) and small random perturbations of it, for which this is asserted;
an optimized motion (which may reverse) is checked along random directions only, where a kink
inside [x - h, x + h] is practically impossible.
"""

from pathlib import Path

import numpy as np
import pytest

from altplan.study import build_robot, load_study, poses_rad
from motion.load import LoadModel
from motion.objective import Equalize, Safeguards, Shortest, peak_constraint
from motion.relaxations import Band, MaxMin
from motion.solver import optimize
from motion.trajectory import SplineMotion
from reliability.acceleration import acceleration_factor

ROOT = Path(__file__).resolve().parents[1]
PAPER_STUDY = ROOT / "studies" / "yoo2020.yaml"
PLANAR_STUDY = ROOT / "tests" / "studies" / "planar2.yaml"

H = 2e-6  # finite-difference step [rad]
RTOL = 1e-5
T_F = 2.0
DT = 0.01


# ------------------------------------------------------------------ fixtures and helpers

def _setup(study_path, t_f_s=T_F, dt_s=DT):
    study = load_study(study_path)
    robot = build_robot(study, study_path)
    q0, qf = poses_rad(study)
    motion = SplineMotion(q0, qf, t_f_s, study.motion.control_points, study.motion.spline_order)
    return robot, motion, LoadModel(robot, motion, dt_s)


@pytest.fixture(scope="module")
def paper():
    return _setup(PAPER_STUDY)


@pytest.fixture(scope="module")
def planar():
    return _setup(PLANAR_STUDY)


def _near_uniform(motion, seed, scale=0.01):
    """The uniform start plus N(0, scale^2) rad on every free control point."""
    rng = np.random.default_rng(seed)
    x = motion.initial_x()
    return x + rng.normal(0.0, scale, x.size)


def _assert_monotone(load, x):
    """Precondition of the FD comparison of AFs: no speed zero-crossing inside the motion."""
    qd = load.evaluate(x, grad=False).qd_rad_s[:, 1:-1]
    assert np.all(np.abs(np.sign(qd).sum(axis=1)) == qd.shape[1]), "a joint reverses"


def _fd_jacobian(f, z, h=H):
    """Central-difference Jacobian of a vector function: shape f(z).shape + (len(z),)."""
    z = np.asarray(z, dtype=float)
    cols = []
    for j in range(z.size):
        e = np.zeros_like(z)
        e[j] = h
        cols.append((np.asarray(f(z + e)) - np.asarray(f(z - e))) / (2 * h))
    return np.stack(cols, axis=-1)


def _fd_directional(f, z, d, h=H):
    return (np.asarray(f(z + h * d)) - np.asarray(f(z - h * d))) / (2 * h)


def _assert_rows_close(exact, fd, rtol=RTOL, what=""):
    """Row by row (first axis = joint or constraint): max error <= rtol * the row's largest
    exact entry, so joints with small torques (J4-J6) are held to their own scale."""
    exact, fd = np.asarray(exact, float), np.asarray(fd, float)
    assert exact.shape == fd.shape, (exact.shape, fd.shape)
    e2, f2 = exact.reshape(exact.shape[0], -1), fd.reshape(fd.shape[0], -1)
    scale = np.abs(e2).max(axis=1)
    assert np.all(scale > 0), f"{what}: a row of the exact Jacobian is zero"
    rel = np.abs(e2 - f2).max(axis=1) / scale
    assert np.all(rel <= rtol), f"{what}: relative error per row {rel} > {rtol}"


def _assert_vec_close(exact, fd, rtol=RTOL, what=""):
    exact, fd = np.asarray(exact, float).ravel(), np.asarray(fd, float).ravel()
    scale = np.abs(exact).max()
    assert scale > 0
    rel = np.abs(exact - fd).max() / scale
    assert rel <= rtol, f"{what}: relative error {rel} > {rtol}"


# ------------------------------------------------------------------ LoadModel

@pytest.mark.parametrize("seed", [None, 1, 2])
def test_load_model_dtau_dx_matches_fd(paper, seed):
    robot, motion, load = paper
    x = motion.initial_x() if seed is None else _near_uniform(motion, seed)
    e = load.evaluate(x, grad=True)
    assert e.dtau_dx.shape == (6, load.t_s.size, 6 * motion.n_free)
    fd = _fd_jacobian(lambda y: load.evaluate(y, grad=False).tau_Nm, x)
    _assert_rows_close(e.dtau_dx, fd, what="dtau_dx")


@pytest.mark.parametrize("seed", [None, 1, 2])
def test_load_model_daf_dx_matches_fd(paper, seed):
    robot, motion, load = paper
    x = motion.initial_x() if seed is None else _near_uniform(motion, seed)
    _assert_monotone(load, x)
    e = load.evaluate(x, grad=True)
    assert e.daf_dx.shape == (6, 6 * motion.n_free)
    fd = _fd_jacobian(lambda y: load.evaluate(y, grad=False).af, x)
    _assert_rows_close(e.daf_dx, fd, what="daf_dx")


def test_load_model_planar2_gradients_match_fd(planar):
    """The URDF robot (Drake-parsed chain, welded tool merged) through the same code."""
    robot, motion, load = planar
    x = _near_uniform(motion, 3)
    _assert_monotone(load, x)
    e = load.evaluate(x, grad=True)
    _assert_rows_close(e.dtau_dx, _fd_jacobian(lambda y: load.evaluate(y, grad=False).tau_Nm, x),
                       what="planar2 dtau_dx")
    _assert_rows_close(e.daf_dx, _fd_jacobian(lambda y: load.evaluate(y, grad=False).af, x),
                       what="planar2 daf_dx")


def test_load_model_value_paths_agree(paper):
    """grad=True and grad=False take different RNEA paths; their values must agree, and the AF
    must be Eq. (10) of reliability.acceleration on the same samples."""
    robot, motion, _ = paper
    x = _near_uniform(motion, 4)
    a = LoadModel(robot, motion, DT).evaluate(x, grad=False)
    b = LoadModel(robot, motion, DT).evaluate(x, grad=True)
    np.testing.assert_allclose(b.tau_Nm, a.tau_Nm, rtol=0, atol=1e-10 * np.abs(a.tau_Nm).max())
    np.testing.assert_allclose(b.af, a.af, rtol=1e-12)
    ref = acceleration_factor(a.qd_rad_s, a.tau_Nm, robot.alpha, robot.tau_rate_Nm,
                              robot.speed_rate_rad_s, DT)
    np.testing.assert_allclose(a.af, ref, rtol=1e-12)


def test_load_model_cache_does_not_return_stale_gradients(paper):
    """The evaluation cache is keyed on x: a value-only hit must not stand in for a gradient."""
    robot, motion, _ = paper
    load = LoadModel(robot, motion, DT)
    x = _near_uniform(motion, 5)
    v = load.evaluate(x, grad=False)
    assert v.dtau_dx is None
    g = load.evaluate(x, grad=True)
    assert g.dtau_dx is not None and g.daf_dx is not None
    y = x.copy()
    y[0] += 1e-3
    assert not np.array_equal(load.evaluate(y, grad=True).daf_dx, g.daf_dx)


@pytest.fixture(scope="module")
def paper_equalized(paper):
    robot, motion, _ = paper
    return optimize(robot, motion, [Equalize], 1.0, Safeguards(np.ones(6)), dt_s=DT,
                    verify_drake=False).x


def test_load_model_directional_derivatives_at_optimum(paper, paper_equalized):
    """At an optimized motion (joints may reverse there): J d vs FD along random directions."""
    robot, motion, load = paper
    x = paper_equalized
    e = load.evaluate(x, grad=True)
    rng = np.random.default_rng(7)
    for _ in range(3):
        d = rng.normal(size=x.size)
        d /= np.linalg.norm(d)
        fd_tau = _fd_directional(lambda y: load.evaluate(y, grad=False).tau_Nm, x, d)
        fd_af = _fd_directional(lambda y: load.evaluate(y, grad=False).af, x, d)
        _assert_rows_close(e.dtau_dx @ d, fd_tau, what="dtau_dx . d")
        np.testing.assert_allclose(e.daf_dx @ d, fd_af, rtol=RTOL,
                                   atol=RTOL * np.abs(e.daf_dx).max())


# ------------------------------------------------------------------ Equalize

@pytest.mark.parametrize("T_n_h, margin", [(1.0, 1.0), ([1, 1, 1, 2, 2, 2], 0.9)])
def test_equalize_jac_matches_fd_with_active_penalty(paper, T_n_h, margin):
    """At the uniform start J5 runs at 146 % of tau_max: the overrun penalty is active."""
    robot, motion, load = paper
    obj = Equalize(load, np.asarray(T_n_h, float) * np.ones(6), Safeguards(np.full(6, margin)))
    x = motion.initial_x()
    e = load.evaluate(x, grad=False)
    assert np.abs(e.tau_Nm[4]).max() > 1.4 * robot.tau_max_Nm[4]  # penalty active (J5)
    z = obj.initial(x)
    a = np.exp(obj.log_a(e))
    penalty = obj.fun(z) - (np.log(a.mean()) - np.log(a).mean())
    assert penalty > 1e-3, "the test point must have a non-trivial torque penalty"
    g = obj.jac(z)
    assert g.shape == z.shape and g[-1] == 0.0
    _assert_vec_close(g, _fd_jacobian(obj.fun, z), what="Equalize.jac")


def test_equalize_jac_matches_fd_without_penalty(paper, paper_equalized):
    """Near the equalized motion, with every torque inside its limit: the AM/GM part alone.
    (At the optimum itself objective and gradient are ~0; perturb it to get unequal AFs.)"""
    robot, motion, load = paper
    obj = Equalize(load, np.ones(6), Safeguards(np.ones(6)))
    rng = np.random.default_rng(8)
    x = paper_equalized + rng.normal(0.0, 0.03, paper_equalized.size)
    e = load.evaluate(x, grad=False)
    assert np.all(np.abs(e.tau_Nm).max(axis=1) < robot.tau_max_Nm)  # penalty inactive
    z = obj.initial(x)
    assert obj.fun(z) > 1e-5  # AFs visibly unequal (CV ~ 1 %)
    g = obj.jac(z)
    _assert_vec_close(g, _fd_jacobian(obj.fun, z), what="Equalize.jac (no penalty)")


def test_equalize_jac_near_uniform(paper):
    robot, motion, load = paper
    obj = Equalize(load, np.ones(6), Safeguards(np.ones(6)))
    x = _near_uniform(motion, 9)
    _assert_monotone(load, x)
    z = obj.initial(x)
    _assert_vec_close(obj.jac(z), _fd_jacobian(obj.fun, z), what="Equalize.jac near uniform")


# ------------------------------------------------------------------ Shortest / MaxMin constraints

@pytest.fixture(scope="module")
def shortest(paper):
    robot, motion, load = paper
    return Shortest(load, np.ones(6), Safeguards(np.ones(6)))


def _z(obj, motion, seed):
    x = motion.initial_x() if seed is None else _near_uniform(motion, seed)
    z = obj.initial(x)
    z[-1] += 0.1  # off the level so the s-column is exercised at a generic point
    return z


@pytest.mark.parametrize("seed", [None, 11])
def test_shortest_level_equality_jacobian(paper, shortest, seed):
    robot, motion, load = paper
    z = _z(shortest, motion, seed)
    (con,) = shortest.level_constraints()
    assert con["type"] == "eq"
    J = con["jac"](z)
    assert J.shape == (6, z.size)
    np.testing.assert_array_equal(J[:, -1], -1.0)
    _assert_rows_close(J, _fd_jacobian(con["fun"], z), what="level equalities")


def test_maxmin_level_is_inequality_with_same_jacobian(paper):
    robot, motion, load = paper
    obj = MaxMin(load, np.ones(6), Safeguards(np.ones(6)))
    z = _z(obj, motion, 12)
    (con,) = obj.level_constraints()
    assert con["type"] == "ineq"
    _assert_rows_close(con["jac"](z), _fd_jacobian(con["fun"], z), what="MaxMin level")


def test_band_constraints_jacobian_and_meaning(paper):
    """Band: 2n rows l <= log a_i <= u with exact Jacobians; its start holds every joint."""
    robot, motion, load = paper
    obj = Band(load, np.ones(6), Safeguards(np.ones(6)))
    z = obj.initial(_near_uniform(motion, 14))
    (con,) = obj.level_constraints()
    assert con["type"] == "ineq"
    assert np.all(con["fun"](z) >= -1e-12) and np.min(con["fun"](z)) == pytest.approx(0, abs=1e-12)
    z[-2] -= 0.1  # off the extremes, so both band columns are exercised at a generic point
    z[-1] += 0.1
    J = con["jac"](z)
    assert J.shape == (12, z.size)
    np.testing.assert_array_equal(J[:6, -2], -1.0)
    np.testing.assert_array_equal(J[6:, -1], 1.0)
    _assert_rows_close(J, _fd_jacobian(con["fun"], z), what="Band levels")
    assert obj.fun(z) == pytest.approx(z[-1] - z[-2])
    _assert_vec_close(obj.jac(z), _fd_jacobian(obj.fun, z), what="Band objective")


@pytest.mark.parametrize("seed", [None, 13])
def test_shortest_windowed_torque_jacobian(paper, shortest, seed):
    robot, motion, load = paper
    z = _z(shortest, motion, seed)
    con = shortest.constraints()[-1]
    assert con["type"] == "ineq"
    fun, J = con["fun"](z), con["jac"](z)
    n_win = len(shortest.windows)
    assert fun.shape == (6 * n_win,) and J.shape == (6 * n_win, z.size)
    assert np.all(J[:, -1] == 0.0)
    fd = _fd_jacobian(con["fun"], z)
    scale = np.abs(J).max(axis=1, keepdims=True)
    rel = np.abs(J - fd).max(axis=1, keepdims=True) / scale
    assert np.all(rel <= RTOL), f"windowed torque Jacobian: worst row {rel.max()}"


def test_shortest_windowed_torque_values(paper, shortest):
    """fun = L_i - max_{k in window} |tau_ik| per (joint, window); the windows tile the grid,
    so the worst window of each joint is the global peak."""
    robot, motion, load = paper
    z = _z(shortest, motion, 14)
    tau = load.evaluate(shortest.x_of(z), grad=False).tau_Nm
    fun = shortest.constraints()[-1]["fun"](z).reshape(6, -1)
    windows = shortest.windows
    assert np.array_equal(np.concatenate(windows), np.arange(load.t_s.size))
    expect = np.stack([robot.tau_max_Nm - np.abs(tau[:, w]).max(axis=1) for w in windows], 1)
    np.testing.assert_allclose(fun, expect, rtol=0, atol=1e-12 * robot.tau_max_Nm.max())
    np.testing.assert_allclose(fun.min(axis=1), robot.tau_max_Nm - np.abs(tau).max(axis=1),
                               rtol=0, atol=1e-9)


def test_peak_constraint_envelope_gradient_random():
    """peak_constraint on a smooth random family: gradient of the window max = the peak's."""
    rng = np.random.default_rng(15)
    t = np.linspace(0, 1, 101)
    amp = rng.uniform(0.5, 2.0, size=(3, 1))

    def values(p):  # (3, K), smooth in p (12 parameters)
        P = p.reshape(3, 4)
        return (amp * np.sin(3 * t + P[:, :1]) + P[:, 1:2] * np.cos(5 * t)
                + P[:, 2:3] * t ** 2 + P[:, 3:4])

    def jac(p):  # exact (3, K, 12)
        P = p.reshape(3, 4)
        J = np.zeros((3, t.size, 12))
        for i in range(3):
            J[i, :, 4 * i] = amp[i] * np.cos(3 * t + P[i, 0])
            J[i, :, 4 * i + 1] = np.cos(5 * t)
            J[i, :, 4 * i + 2] = t ** 2
            J[i, :, 4 * i + 3] = 1.0
        return J

    p = rng.normal(size=12)
    windows = list(np.array_split(np.arange(t.size), 8))
    limit = np.array([5.0, 6.0, 7.0])
    fun, J = peak_constraint(values(p), jac(p), limit, windows)
    assert fun.shape == (24,) and J.shape == (24, 12)
    np.testing.assert_allclose(fun.reshape(3, 8), limit[:, None] - np.stack(
        [np.abs(values(p)[:, w]).max(axis=1) for w in windows], axis=1), rtol=1e-14)
    fd = _fd_jacobian(lambda y: peak_constraint(values(y), None, limit, windows)[0], p)
    np.testing.assert_allclose(J, fd, rtol=1e-6, atol=1e-8)


def test_linear_speed_constraint_jacobian_and_meaning(paper, shortest):
    """Linear: FD is exact up to round-off. Meaning (Eqs. 29-33): A x + b are the derivative
    spline's free control points, so c - |A x + b| >= 0 bounds qd everywhere."""
    from scipy.interpolate import BSpline

    robot, motion, load = paper
    z = _z(shortest, motion, 16)
    (con,) = shortest.linear_constraints()
    J = con["jac"](z)
    fd = _fd_jacobian(con["fun"], z, h=1e-3)
    np.testing.assert_allclose(J, fd, rtol=0, atol=1e-8)
    A, b, c = motion.speed_constraint(robot.qd_max_rad_s)
    x = shortest.x_of(z)
    P = motion.control_points(x)
    for i in range(6):
        dspline = BSpline(motion.knots, P[i], motion.k).derivative()
        coef = dspline.c[: motion.m - 1]
        assert coef[0] == pytest.approx(0, abs=1e-12) and coef[-1] == pytest.approx(0, abs=1e-12)
        rows = slice(i * (motion.m - 3), (i + 1) * (motion.m - 3))
        np.testing.assert_allclose((A @ x + b)[rows] * motion.k / (
            motion.knots[motion.k + 2:motion.k + motion.m - 1] - motion.knots[2:motion.m - 1]),
            coef[1:-1], rtol=1e-12, atol=1e-12)
    # and c is qd_max scaled the same way: the constraint is |derivative coefficient| <= qd_max
    np.testing.assert_allclose(
        (c * motion.k / np.tile(motion.knots[motion.k + 2:motion.k + motion.m - 1]
                                - motion.knots[2:motion.m - 1], 6)).reshape(6, -1),
        np.repeat(robot.qd_max_rad_s[:, None], motion.m - 3, axis=1), rtol=1e-12)


def test_shortest_objective_gradient(shortest, paper):
    robot, motion, load = paper
    z = _z(shortest, motion, 17)
    np.testing.assert_allclose(shortest.jac(z), _fd_jacobian(shortest.fun, z), atol=1e-9)


# ------------------------------------------------------------------ torque-rate constraint

RATE = np.array([3000.0, 3000.0, np.inf, 200.0, 150.0, 100.0])  # one joint unbounded


@pytest.mark.parametrize("cls", [Equalize, Shortest])
def test_torque_rate_constraint_jacobian(paper, cls):
    robot, motion, load = paper
    obj = cls(load, np.ones(6), Safeguards(np.ones(6), RATE))
    (con,) = obj.rate_constraints()
    plain = cls(load, np.ones(6), Safeguards(np.ones(6)))
    assert len(obj.constraints()) == len(plain.constraints()) + 1  # SLSQP gets it
    z = _z(obj, motion, 18)
    fun, J = con["fun"](z), con["jac"](z)
    joints = np.flatnonzero(np.isfinite(RATE))
    n_win = sum(1 for w in obj.windows if np.any(w < load.t_s.size - 1))
    assert fun.shape == (joints.size * n_win,) and J.shape == (fun.size, z.size)
    # values: L - max |tau_{k+1} - tau_k| / dt over each window
    tau = load.evaluate(obj.x_of(z), grad=False).tau_Nm
    rate = np.abs(np.diff(tau[joints], axis=1)) / DT
    np.testing.assert_allclose(fun.reshape(joints.size, -1).min(axis=1),
                               RATE[joints] - rate.max(axis=1), rtol=0, atol=1e-8)
    fd = _fd_jacobian(con["fun"], z)
    scale = np.abs(J).max(axis=1, keepdims=True)
    rel = np.abs(J - fd).max(axis=1, keepdims=True) / scale
    assert np.all(rel <= RTOL), f"torque-rate Jacobian: worst row {rel.max()}"


def test_torque_rate_constraint_absent_without_bound(paper):
    robot, motion, load = paper
    for rate in (None, np.full(6, np.inf)):
        obj = Shortest(load, np.ones(6), Safeguards(np.ones(6), rate))
        assert obj.rate_constraints() == []


def test_peak_constraint_picks_the_first_peak_of_uneven_windows_with_ties():
    """The padded windows pick, per joint and window, the same sample as np.argmax over the
    window alone (the first of equal peaks), for windows of unequal length."""
    rng = np.random.default_rng(3)
    values = rng.integers(-3, 4, size=(4, 23)).astype(float)  # many ties
    values[:, 0] = 8.0  # above every other sample: a pad that reached outside its window shows
    jac = rng.normal(size=(4, 23, 5))
    windows = [w for w in np.array_split(np.arange(23), 6)] + [np.array([22])]
    fun, J = peak_constraint(values, jac, np.full(4, 9.0), windows)
    rows = []
    for i in range(4):
        for w in windows:
            k = w[np.argmax(np.abs(values[i, w]))]
            rows.append((9.0 - abs(values[i, k]), -np.sign(values[i, k]) * jac[i, k]))
    np.testing.assert_array_equal(fun, [r[0] for r in rows])  # joint-major, as fun.ravel()
    np.testing.assert_array_equal(J, np.array([r[1] for r in rows]))
