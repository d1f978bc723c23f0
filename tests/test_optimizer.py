"""Optimized test motions: convergence, equal accelerated test times, limits at 1 ms, Drake.

Every claim the solver makes about a result is re-checked here independently of
``motion.verification.verify``: the motion is re-sampled at 1 ms with ``SplineMotion.sample``,
torques come from Drake (``DrakeInverseDynamics``, the authority) and AFs from Eq. (10) of
``reliability.acceleration``. Tolerance 0.1 % (the paper's Table 7 CV, and verify's tolerance).

Budget: the paper robot's ``equalize`` at t_f = 2 s costs ~0.2 s; the ``shortest`` design at
t_f = 2 s (equalize + two routes) ~5-10 s and is run once (module fixture). Safeguard tests
that need hard limits use the 2-link URDF study.
"""

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import minimize

from altplan.study import build_robot, load_study, poses_rad
from motion.drake_model import DrakeInverseDynamics
from motion.load import LoadModel
from motion.objective import Equalize, Safeguards, Shortest
from motion.problem import Problem
from motion.control_points import SETTLE_ITERATIONS, STALL_ITERATIONS
from motion.relaxations import Reach
from motion.slsqp import STALL_STEP, StallWatch, _within, solve
from motion.solver import CV_TARGET, optimize
from motion.verification import sample_motion
from motion.ranges import PERTURBED_STARTS, reach_joint, reachable, witnessed
from motion.testmode import design
from motion.trajectory import SplineMotion
from reliability.acceleration import acceleration_factor

ROOT = Path(__file__).resolve().parents[1]
PAPER_STUDY = ROOT / "studies" / "yoo2020.yaml"
PLANAR_STUDY = ROOT / "tests" / "studies" / "planar2.yaml"
DT = 0.01
TOL = 1e-3  # 0.1 %
PAPER_TABLE7_SHORTEST_REF = 0.04522  # Table 7, t_f = 2 s, mean optimal AF


def _setup(path):
    study = load_study(path)
    robot = build_robot(study, path)
    q0, qf = poses_rad(study)
    return study, robot, q0, qf


@pytest.fixture(scope="module")
def paper():
    return _setup(PAPER_STUDY)


@pytest.fixture(scope="module")
def planar():
    return _setup(PLANAR_STUDY)


def _motion(setup, t_f_s):
    study, robot, q0, qf = setup
    return SplineMotion(q0, qf, t_f_s, study.motion.control_points, study.motion.spline_order)


def _cv(a):
    a = np.asarray(a, float)
    return float(a.std() / a.mean())


def independent_check(robot, motion, x, dt_s=1e-3):
    """Limits and AFs of x at 1 ms, computed without motion.solver: Drake torques."""
    s = motion.sample(x, motion.time_grid(dt_s))
    tau = DrakeInverseDynamics(robot).torques(s.q_rad, s.qd_rad_s, s.qdd_rad_s2)
    af = acceleration_factor(s.qd_rad_s, tau, robot.alpha, robot.tau_rate_Nm,
                             robot.speed_rate_rad_s, dt_s)
    return {
        "af": af,
        "torque_ratio": np.abs(tau).max(axis=1) / robot.tau_max_Nm,
        "speed_ratio": np.abs(s.qd_rad_s).max(axis=1) / robot.qd_max_rad_s,
        "angle_margin_rad": np.minimum(s.q_rad.min(axis=1) - robot.q_min_rad,
                                       robot.q_max_rad - s.q_rad.max(axis=1)),
        "torque_rate": np.abs(np.diff(tau, axis=1)).max(axis=1) / dt_s,
        "q_start": s.q_rad[:, 0], "q_end": s.q_rad[:, -1],
        "qd_ends": s.qd_rad_s[:, [0, -1]],
    }


def assert_within_limits(robot, motion, case, torque_margin=1.0):
    """Every limit within 0.1 % at 1 ms, by the independent check and as reported."""
    chk = independent_check(robot, motion, case.x)
    margin = np.asarray(torque_margin, float) * np.ones(robot.dof)
    assert np.all(chk["torque_ratio"] <= margin * (1 + TOL)), chk["torque_ratio"] / margin
    assert np.all(chk["speed_ratio"] <= 1 + TOL), chk["speed_ratio"]
    assert np.all(chk["angle_margin_rad"] >= 0), np.degrees(chk["angle_margin_rad"])
    np.testing.assert_allclose(chk["q_start"], motion.q0, atol=1e-12)
    np.testing.assert_allclose(chk["q_end"], motion.qf, atol=1e-12)
    np.testing.assert_allclose(chk["qd_ends"], 0, atol=1e-9)
    v = case.verification
    assert case.feasible and v.violations == []
    np.testing.assert_allclose(v.peak_torque_ratio, chk["torque_ratio"], rtol=1e-9)
    np.testing.assert_allclose(v.peak_speed_ratio, chk["speed_ratio"], rtol=1e-12)
    np.testing.assert_allclose(v.angle_margin_deg, np.degrees(chk["angle_margin_rad"]),
                               atol=1e-9)
    np.testing.assert_allclose(v.af, chk["af"], rtol=1e-8)
    return chk


# ------------------------------------------------------------------ (a) equalize, t_f = 2 s

@pytest.fixture(scope="module")
def eq2(paper):
    study, robot, q0, qf = paper
    return optimize(robot, _motion(paper, 2.0), [Equalize], 1.0, Safeguards(np.ones(6)),
                    dt_s=DT)


def test_equalize_t2_converges_equal_and_feasible(paper, eq2):
    study, robot, _, _ = paper
    motion = _motion(paper, 2.0)
    assert eq2.objective == "equalize" and eq2.t_f_s == 2.0
    assert eq2.solve.converged, eq2.solve.message
    assert eq2.converged_equal
    assert eq2.t_accel_cv <= CV_TARGET <= TOL
    chk = assert_within_limits(robot, motion, eq2)
    assert _cv(1.0 / chk["af"]) <= TOL  # T_accel = T_n / AF with equal T_n
    # the start was far from equal (CV ~ 58 %) and infeasible (J5 at 146 % of tau_max)
    assert _cv(eq2.af_initial) > 0.5
    assert independent_check(robot, motion, motion.initial_x())["torque_ratio"][4] > 1.4
    # history: one entry per accepted iterate plus the start, per-joint AFs
    assert len(eq2.solve.history_objective) == len(eq2.solve.history_af) >= 2
    assert all(len(a) == 6 for a in eq2.solve.history_af)


def test_equalize_x_respects_angle_bounds_and_speed_constraint(paper, eq2):
    """Eq. (30) bounds on the control points and Eqs. (29)-(33) on their differences."""
    study, robot, _, _ = paper
    motion = _motion(paper, 2.0)
    nf = motion.n_free
    assert np.all(eq2.x >= np.repeat(robot.q_min_rad, nf) - 1e-9)
    assert np.all(eq2.x <= np.repeat(robot.q_max_rad, nf) + 1e-9)
    A, b, c = motion.speed_constraint(robot.qd_max_rad_s)
    assert np.all(np.abs(A @ eq2.x + b) <= c * (1 + 1e-6))


# ------------------------------------------------------------------ (b) fast path vs Drake

def test_fast_rnea_matches_drake_on_optimized_trajectory(paper, eq2):
    study, robot, _, _ = paper
    motion = _motion(paper, 2.0)
    assert eq2.verification.drake_max_rel_diff <= 1e-9
    drake = DrakeInverseDynamics(robot)
    s, tau = sample_motion(robot, motion, eq2.x, 1e-3)
    ref = drake.torques(s.q_rad, s.qd_rad_s, s.qdd_rad_s2)
    scale = np.abs(ref).max(axis=1)  # per joint: J4-J6 are 20x smaller than J1-J3
    assert np.all(np.abs(tau - ref).max(axis=1) <= 1e-9 * scale)
    # the 10 ms solve grid (with its gradient path) agrees too
    load = LoadModel(robot, motion, DT)
    e = load.evaluate(eq2.x, grad=True)
    s10 = motion.sample(eq2.x, load.t_s)
    ref10 = drake.torques(s10.q_rad, s10.qd_rad_s, s10.qdd_rad_s2)
    assert np.all(np.abs(e.tau_Nm - ref10).max(axis=1) <= 1e-9 * np.abs(ref10).max(axis=1))


# ------------------------------------------------------------------ (c) determinism

def test_same_solve_twice_is_bit_identical(paper, eq2):
    study, robot, _, _ = paper
    again = optimize(robot, _motion(paper, 2.0), [Equalize], 1.0, Safeguards(np.ones(6)),
                     dt_s=DT, verify_drake=False)
    assert np.array_equal(again.x, eq2.x)
    assert again.verification.af == eq2.verification.af
    assert again.solve.iterations == eq2.solve.iterations
    assert again.solve.history_objective == eq2.solve.history_objective


# ------------------------------------------------------------------ (d) non-convergence

def test_iteration_limit_is_reported_not_hidden(paper):
    study, robot, _, _ = paper
    motion = _motion(paper, 2.0)
    guards = Safeguards(np.ones(6))
    # SciPy's own message for this problem and limit
    obj = Equalize(LoadModel(robot, motion, DT), np.ones(6), guards)
    ref = minimize(obj.fun, obj.initial(motion.initial_x()), jac=obj.jac, method="SLSQP",
                   bounds=obj.bounds(), constraints=obj.constraints(),
                   options={"maxiter": 1, "ftol": obj.ftol})
    assert not ref.success

    s = solve(Equalize(LoadModel(robot, motion, DT), np.ones(6), guards), motion.initial_x(),
              maxiter=1)
    assert s.converged is False
    assert s.message == str(ref.message)
    assert "iteration" in s.message.lower()

    c = optimize(robot, motion, [Equalize], 1.0, guards, dt_s=DT, maxiter=1, verify_drake=False)
    assert c.solve.converged is False and c.converged_equal is False
    assert c.solve.message == str(ref.message)
    assert c.rounds == 1  # no correction rounds on top of a failed solve
    # the motion it stopped at is still verified, and its J5 overrun is reported
    assert not c.feasible
    assert any(v.startswith("J5 torque") for v in c.verification.violations)


def test_non_converged_case_is_flagged_and_never_recommended(paper):
    from altplan.results import case_record, recommend
    from motion.modes import Design

    study, robot, _, _ = paper
    c = optimize(robot, _motion(paper, 2.0), [Equalize], 1.0, Safeguards(np.ones(6)),
                 dt_s=DT, maxiter=1, verify_drake=False)
    rec = case_record("equalize", Design({"equalize": c}), study, "a.csv", "b.csv")
    assert rec["converged"] is False and rec["feasible"] is False
    assert rec["equal_life"] == "not found" and "--ranges" in rec["status_reason"]
    assert c.solve.message in rec["message"]
    assert rec["violations"]
    assert recommend([rec]) is None


# ------------------------------------------------------------------ (e) shortest, t_f = 2 s

@pytest.fixture(scope="module")
def shortest2(paper):
    study, robot, _, _ = paper
    out = design(Problem(robot, np.ones(6), Safeguards(np.ones(6)), DT), _motion(paper, 2.0),
                 ["shortest"])
    assert list(out.cases) == ["shortest"]
    return out


def test_shortest_t2_reaches_five_times_paper_af(paper, shortest2, eq2):
    study, robot, _, _ = paper
    motion = _motion(paper, 2.0)
    c = shortest2.cases["shortest"]
    assert c.objective == "shortest"
    assert c.solve.converged, c.solve.message
    assert c.converged_equal and c.t_accel_cv <= TOL
    chk = assert_within_limits(robot, motion, c)
    assert _cv(chk["af"]) <= TOL
    assert chk["af"].min() >= 5 * PAPER_TABLE7_SHORTEST_REF  # 0.226
    assert chk["af"].mean() > 10 * np.mean(eq2.verification.af)
    # a shortest test sits on its limits: some torque within 1 % of tau_max
    assert chk["torque_ratio"].max() >= 0.99
    assert any("torque" in a for a in c.verification.active_limits)
    assert c.verification.drake_max_rel_diff <= 1e-9
    assert len(c.alternatives) == len(shortest2.routes["shortest"]) - 1  # routes not taken


def test_ranges_contain_every_reported_af_and_bound_the_shortest(shortest2):
    """The reachable range of each joint holds the AFs of the design's own motions, and no
    equal-life level exceeds the bound the weakest joint sets."""
    c, R = shortest2.cases["shortest"], shortest2.ranges
    af = np.asarray(c.verification.af)
    assert np.all(R.lo <= af) and np.all(af <= R.hi)
    bound, j = R.level_bound(c.T_n_h)
    assert np.min(af / c.T_n_h) <= bound * (1 + 1e-12)
    assert R.overlap(c.T_n_h)[0]
    assert R.solves >= 2 * 6
    assert all(R.hi_searched) and all(R.lo_searched)


def test_bound_only_ranges_maximise_the_joints_that_set_the_bound(paper, shortest2):
    """``minima=False`` (a found auto-m case) maximises the lowest joint until the lowest is
    one already maximised: the joint that sets the bound was searched, every joint left out
    already lies above it, and no minimum was searched."""
    _, robot, _, _ = paper
    motion, c = _motion(paper, 2.0), shortest2.cases["shortest"]
    T_n = np.asarray(c.T_n_h, float)
    R = reachable(Problem(robot, T_n, Safeguards(np.ones(6)), DT), motion,
                  [motion.initial_x(), c.x], minima=False)
    bound, j = R.level_bound(T_n)
    assert R.hi_searched[j] and not any(R.lo_searched)
    for k in np.flatnonzero(~np.asarray(R.hi_searched)):
        assert R.hi[k] / T_n[k] >= bound
    # one start at a time: the joint that sets the bound from every start, those from fewer
    # starts above it (more starts could only raise them); fewer solves than every start of
    # every joint searched (14 instead of 24 measured)
    every = 2 + PERTURBED_STARTS
    assert R.hi_starts[j] == every and not any(R.lo_starts)
    for k in np.flatnonzero(np.asarray(R.hi_starts) < every):
        assert R.hi[k] / T_n[k] >= bound
    assert R.solves == sum(R.hi_starts) < R.hi_searched.count(True) * every
    # a joint that needs a million times the others' test hours sets the bound alone
    T_far = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1e6])
    R1 = reachable(Problem(robot, T_far, Safeguards(np.ones(6)), DT), motion, [c.x],
                   minima=False)
    assert R1.hi_searched == [False] * 5 + [True] and R1.level_bound(T_far)[1] == 5


@pytest.mark.slow
def test_bound_one_start_at_a_time_is_the_bound_of_every_start(paper, shortest2):
    """The lazy bound's searches one start at a time end at the bound that searching every
    start of each joint in turn gives (paper robot, 2 s: 0.67946 both, 14 solves against 24)."""
    _, robot, _, _ = paper
    motion, c = _motion(paper, 2.0), shortest2.cases["shortest"]
    T_n = np.asarray(c.T_n_h, float)
    p = Problem(robot, T_n, Safeguards(np.ones(6)), DT)
    starts = [motion.initial_x(), c.x]
    R = reachable(p, motion, starts, minima=False)
    F = witnessed(p, motion, starts)
    while not F.hi_searched[j := int(np.argmin(F.hi / T_n))]:
        reach_joint(p, motion, j, 1.0, starts, F)
    assert R.level_bound(T_n)[0] == pytest.approx(F.level_bound(T_n)[0], rel=1e-3)
    assert R.solves < F.solves


def test_a_settled_shortest_solve_stops_within_every_constraint_at_its_level(paper):
    """``settle`` (auto-m studies): a Shortest solve whose level moved < 0.1 % over the window
    stops there, before SLSQP's own test, within every constraint and at equal life (paper robot,
    5 s, from the uniform motion); an objective that does not settle (a range search) runs as it
    would. How much level the stop gives up depends on the path, which the last bits of the
    machine's arithmetic change: 0.013 % (iteration 350 of 393) on one machine, 2.6 % (245 of
    343) on another; its effect on the robustness cases is measured, not asserted here
    (motion.control_points.SETTLE_ITERATIONS)."""
    _, robot, _, _ = paper
    motion = _motion(paper, 5.0)
    guards = Safeguards(np.ones(6))
    runs = {}
    for window in (0, SETTLE_ITERATIONS):
        obj = Shortest(LoadModel(robot, motion, DT), np.ones(6), guards)
        r = solve(obj, motion.initial_x(), settle=window)
        runs[window] = (obj, r, obj.log_a(obj.load.evaluate(r.x, grad=False)))
    (_, plain, _), (obj, settled, la) = runs[0], runs[SETTLE_ITERATIONS]
    assert plain.converged and plain.message.startswith("Optimization terminated")
    assert settled.converged and settled.message.startswith("stopped: the level moved")
    assert SETTLE_ITERATIONS < settled.iterations < plain.iterations
    assert _within(obj.constraints(), np.append(settled.x, la.mean()))
    assert la.max() - la.min() < 1e-4
    reach = Reach.of(0, 1.0)(LoadModel(robot, motion, DT), np.ones(6), guards)
    assert solve(reach, motion.initial_x(), settle=5, maxiter=40).message \
        == solve(reach, motion.initial_x(), maxiter=40).message



def test_the_stall_watch_fires_only_on_iterates_that_stopped_moving():
    """``stall``: n iterates and the one before them within STALL_STEP of the newest."""
    z = np.array([0.3, -1.2, 2.0])
    w = StallWatch(5)
    assert not any(w.stalled(z + 0.3 * STALL_STEP * k / 5) for k in range(5))  # 5 of 6 seen
    assert w.stalled(z + 0.3 * STALL_STEP)  # the sixth, all within STALL_STEP
    w = StallWatch(5)
    steps = [w.stalled(z + np.array([0.0, 0.0, 0.6 * STALL_STEP * k])) for k in range(12)]
    assert not any(steps)  # creeping on: 6 iterates span 3 STALL_STEPs
    assert not any(StallWatch(0).stalled(z) for _ in range(50))


def test_a_stall_rule_leaves_a_moving_solve_as_it_was(paper):
    """Solves that move, or stand within every constraint, run as without the rule (paper
    robot, 2 s: equalize converges, a 40-iteration range search stops on its limit)."""
    _, robot, _, _ = paper
    motion = _motion(paper, 2.0)
    guards = Safeguards(np.ones(6))
    for obj, it in ((Equalize, 500), (Reach.of(0, 1.0), 40)):
        a, b = (solve(obj(LoadModel(robot, motion, DT), np.ones(6), guards), motion.initial_x(),
                      maxiter=it, stall=st) for st in (0, STALL_ITERATIONS))
        assert (a.message, a.iterations) == (b.message, b.iterations)
        np.testing.assert_array_equal(a.x, b.x)

# ------------------------------------------------------------------ (f) different T_n per joint

def test_equalize_with_unequal_T_n_equalizes_test_times_not_afs(paper):
    study, robot, _, _ = paper
    motion = _motion(paper, 2.0)
    T_n = np.array([1.0, 1.0, 1.0, 2.0, 2.0, 2.0])
    c = optimize(robot, motion, [Equalize], T_n, Safeguards(np.ones(6)), dt_s=DT,
                 verify_drake=False)
    assert c.converged_equal, c.solve.message
    np.testing.assert_array_equal(c.T_n_h, T_n)
    chk = assert_within_limits(robot, motion, c)
    assert _cv(T_n / chk["af"]) <= TOL
    assert c.t_accel_cv <= TOL
    # AFs are NOT equal: joints 4-6 need twice the AF of joints 1-3
    assert _cv(chk["af"]) > 0.3
    np.testing.assert_allclose(chk["af"][3:] / chk["af"][:3].mean(), 2.0, rtol=2 * TOL)


# ------------------------------------------------------------------ (g) safeguards

def test_torque_margin_respected_at_1ms_paper_equalize(paper):
    """t_f = 4 s: without a margin the equalized J5 runs at ~100 % of tau_max, so a 0.9 margin
    has to bind; the soft penalty plus the 1 ms correction rounds must keep it."""
    study, robot, _, _ = paper
    motion = _motion(paper, 4.0)
    free = optimize(robot, motion, [Equalize], 1.0, Safeguards(np.ones(6)), dt_s=DT,
                    verify_drake=False)
    assert max(free.verification.peak_torque_ratio) > 0.9 * (1 + TOL)  # the margin matters
    c = optimize(robot, motion, [Equalize], 1.0, Safeguards(np.full(6, 0.9)), dt_s=DT,
                 verify_drake=False)
    assert c.converged_equal, c.solve.message
    chk = assert_within_limits(robot, motion, c, torque_margin=0.9)
    assert chk["torque_ratio"].max() <= 0.9 * (1 + TOL)
    assert chk["torque_ratio"].max() >= 0.89  # binding, not trivially satisfied


def test_torque_margin_respected_at_1ms_planar2_shortest(planar):
    """Hard windowed torque limit (Shortest) with margin 0.9 on the 2-link arm, t_f = 2 s."""
    from altplan.tasks import zero_failure_hours

    study, robot, _, _ = planar
    motion = _motion(planar, 2.0)
    out = design(Problem(robot, zero_failure_hours(study), Safeguards(np.full(2, 0.9)), DT),
                 motion, ["equalize", "shortest"]).cases
    c = out["shortest"]
    assert c.converged_equal, c.solve.message
    chk = assert_within_limits(robot, motion, c, torque_margin=0.9)
    assert chk["torque_ratio"].max() <= 0.9 * (1 + TOL)
    assert chk["torque_ratio"].max() >= 0.89
    assert np.mean(chk["af"]) > np.mean(out["equalize"].verification.af)


def test_torque_rate_bound_respected_at_1ms_planar2(planar):
    """A finite torque_rate_max (70 % of the unconstrained solution's rate) holds at 1 ms."""
    from altplan.tasks import zero_failure_hours

    study, robot, _, _ = planar
    motion = _motion(planar, 1.0)
    T_n = zero_failure_hours(study)
    free = optimize(robot, motion, [Equalize], T_n, Safeguards(np.ones(2)), dt_s=DT,
                    verify_drake=False)
    rate = 0.7 * np.asarray(free.verification.peak_torque_rate_Nm_s)
    # through the design's routes, as a study runs it: the single solve from the uniform motion
    # broke down on one machine ("Singular matrix E in LSQ subproblem", AMD EPYC) and converged
    # on another; what is tested here is the bound at 1 ms of the mode found
    c = design(Problem(robot, T_n, Safeguards(np.ones(2), rate), DT), motion,
               ["equalize"]).cases["equalize"]
    assert c.converged_equal, c.solve.message
    chk = assert_within_limits(robot, motion, c)
    assert np.all(chk["torque_rate"] <= rate * (1 + TOL)), chk["torque_rate"] / rate
    assert _cv(T_n / chk["af"]) <= TOL


def test_shortest_objective_alone_from_equalized_start(paper, eq2):
    """``optimize([Shortest], x0=equalized)`` keeps equal test times while raising the level."""
    study, robot, _, _ = paper
    motion = _motion(paper, 2.0)
    # a cheap, short run: only the direction of travel is checked here
    c = optimize(robot, motion, [Shortest], 1.0, Safeguards(np.ones(6)), dt_s=DT, x0=eq2.x,
                 maxiter=15, max_rounds=1, verify_drake=False)
    hist = np.asarray(c.solve.history_af)
    assert hist.shape[1] == 6 and len(hist) >= 2
    assert np.mean(hist[-1]) > np.mean(hist[0])


def _with_gearbox_limits(robot, **limits):
    """The robot with catalogue limits (per-joint arrays, inf = none) on its joints."""
    from dataclasses import replace
    joints = tuple(replace(j, **{k: float(v[i]) for k, v in limits.items()})
                   for i, j in enumerate(robot.joints))
    return replace(robot, joints=joints)


def _independent_averages(robot, motion, x):
    """Eq. (8) equivalent torque and Eq. (9) average speed from Drake torques at 1 ms."""
    from reliability.acceleration import equivalent_speed, equivalent_torque
    s = motion.sample(x, motion.time_grid(1e-3))
    tau = DrakeInverseDynamics(robot).torques(s.q_rad, s.qd_rad_s, s.qdd_rad_s2)
    return (equivalent_torque(s.qd_rad_s, tau, robot.alpha, 1e-3),
            equivalent_speed(s.qd_rad_s, 1e-3))


@pytest.mark.parametrize("which, dt_s, af_dt_s", [("avg_torque", DT, None),
                                                  ("avg_speed", DT, None),
                                                  ("avg_torque", 0.05, 1e-3)])
def test_gearbox_average_limits_hold_at_1ms(planar, which, dt_s, af_dt_s):
    """A catalogue limit on the average torque (or output speed) of 85 % of what the free
    shortest equal-life motion uses binds, and holds at 1 ms (Drake torques, independent
    Eqs. 8-9). (The shoulder must average 17.5 rpm to get there in 1 s; the free shortest
    motion averages 28.9 rpm, so 85 % of it is reachable.) Also with the AFs on a 1 ms grid
    from a 50 ms solve grid (auto m's): the correction rounds fold in what the solve sees, not
    the solve grid's own trapezoid sum, which would loosen the limit by its error."""
    from altplan.tasks import zero_failure_hours

    study, robot, _, _ = planar
    motion = _motion(planar, 1.0)
    T_n = zero_failure_hours(study)
    free = design(Problem(robot, T_n, Safeguards(np.ones(2)), DT), motion,
                  ["shortest"]).cases["shortest"]
    teq, weq = _independent_averages(robot, motion, free.x)
    inf = np.full(2, np.inf)
    if which == "avg_torque":
        lim = np.array([0.85 * teq[0], np.inf])
        limited = _with_gearbox_limits(robot, tau_avg_max_Nm=lim, speed_avg_max_rad_s=inf)
    else:
        lim = np.array([0.85 * weq[0], np.inf])
        limited = _with_gearbox_limits(robot, tau_avg_max_Nm=inf, speed_avg_max_rad_s=lim)
    c = design(Problem(limited, T_n, Safeguards(np.ones(2)), dt_s, af_dt_s=af_dt_s), motion,
               ["shortest"]).cases["shortest"]
    assert c.converged_equal and c.feasible, (c.solve.message, c.verification.violations)
    got = _independent_averages(limited, motion, c.x)[0 if which == "avg_torque" else 1]
    assert got[0] <= lim[0] * (1 + 1e-4), got[0] / lim[0]  # the rounds aim 2e-4 under
    assert got[0] >= 0.99 * lim[0]  # binding
    assert _cv(T_n / np.asarray(c.verification.af)) <= TOL


def test_lazy_ranges_search_the_minima_only_until_the_ranges_overlap(paper, shortest2):
    """``lazy`` (auto m): the overlap of the motions met decides "not found" without the
    minima (from an equal-life mode none is searched); where they do not overlap -- a joint
    that needs a million times the others' hours cannot meet them -- the two extremes that
    decide (the highest minimum, the weakest joint's maximum) are searched, not the others."""
    _, robot, _, _ = paper
    motion, c = _motion(paper, 2.0), shortest2.cases["shortest"]
    T_n = np.asarray(c.T_n_h, float)
    guards = Safeguards(np.ones(6))
    R0 = reachable(Problem(robot, T_n, guards, DT), motion, [c.x], lazy=True)
    assert R0.overlap(T_n)[0] and not any(R0.lo_searched)
    T_far = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1e6])
    R = reachable(Problem(robot, T_far, guards, DT), motion, [c.x], lazy=True, perturbed=0)
    assert not R.overlap(T_far)[0]
    j_lo, j_hi = R.overlap(T_far)[1], R.level_bound(T_far)[1]
    assert R.lo_searched[j_lo] and R.hi_searched[j_hi]
    assert not all(R.lo_searched)  # the other minima decide nothing


def test_ranges_pickled_before_the_start_counts_count_from_zero_and_say_so():
    """A run resumed across the change: ranges unpickled without the counts get zeros and
    ``starts_known`` False (results.json then writes no counts), new ones keep theirs."""
    import pickle

    from motion.ranges import JointRanges

    R = JointRanges(np.zeros(2), np.ones(2), [None] * 2, [None] * 2, [True] * 2, [True] * 2,
                    [1, 2], [3, 4])
    assert pickle.loads(pickle.dumps(R)).hi_starts == [3, 4] and R.starts_known
    state = dict(vars(R))
    del state["lo_starts"], state["hi_starts"]
    old = JointRanges.__new__(JointRanges)
    old.__setstate__(state)
    assert old.lo_starts == old.hi_starts == [0, 0] and not old.starts_known
