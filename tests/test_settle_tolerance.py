"""The settle rule's "within every constraint" is each row's own tolerance, 0.1 % of its limit
(motion.objective.SETTLE_REL), and the searches of one joint's AF (Reach) settle too; the
stall rule keeps the absolute SETTLE_TOL (motion.slsqp)."""

from dataclasses import replace

import numpy as np

import motion.slsqp as slsqp
from motion.load import LoadModel
from motion.objective import SETTLE_CLEARANCE_M, SETTLE_REL, Shortest
from motion.relaxations import Reach
from motion.subspace import JointControlPoints
from motion.trajectory import SplineMotion


def _row(value, tol=None):
    c = {"type": "ineq", "fun": lambda z: np.array([value])}
    return c if tol is None else {**c, "tol": tol}


def test_a_row_just_outside_is_within_its_own_tolerance_only():
    z = np.zeros(1)
    near = [_row(-5e-4, tol=1e-3)]  # 5e-4 N m over a row whose tolerance is 1e-3 N m
    assert slsqp._within(near, z, own=True)
    assert not slsqp._within(near, z)  # the stall rule's absolute test
    assert not slsqp._within([_row(-2e-3, tol=1e-3)], z, own=True)
    assert not slsqp._within([_row(-5e-4)], z, own=True)  # no tolerance of its own: 1e-6
    assert slsqp._within([_row(0.0), {"type": "eq", "fun": lambda z: np.array([5e-5])}], z)


def test_every_row_group_carries_its_tolerance_through_a_restriction(planar_design):
    p, motion, _ = planar_design
    sh = Shortest(LoadModel(p.robot, motion, p.grid(motion)), p.T_n_h, p.safeguards)
    ineq = [c for c in sh.constraints() if c["type"] == "ineq"]
    torque = ineq[-1]  # Shortest adds its torque rows last
    assert torque["tol"] == SETTLE_REL * float(np.min(sh.tau_limit))
    speed = ineq[0]
    assert np.allclose(speed["tol"], SETTLE_REL * np.concatenate([sh.c, sh.c]))
    assert all("tol" in c for c in ineq)
    assert SETTLE_CLEARANCE_M == 1e-5
    fine = SplineMotion(motion.q0, motion.qf, motion.t_f_s, 17, 3)
    load = LoadModel(p.robot, fine, p.grid(fine))
    restricted = JointControlPoints.of(fine, motion, [1]).stage(Shortest)(load, p.T_n_h,
                                                                          p.safeguards)
    tols = [c.get("tol") for c in Shortest(load, p.T_n_h, p.safeguards).constraints()]
    kept = [c.get("tol") for c in restricted.constraints()]
    assert len(kept) == len(tols) and all(
        (a is None and b is None) or np.array_equal(a, b) for a, b in zip(kept, tols))


def test_a_search_of_one_joints_af_asks_the_settle_rule(planar_design, monkeypatch):
    p, motion, _ = planar_design
    asked, real = [], slsqp._within

    def within(cons, z, own=False):
        asked.append(own)
        return real(cons, z, own)
    monkeypatch.setattr(slsqp, "_within", within)
    for window in (0, 1):
        asked.clear()
        c = replace(p, settle_iterations=window).optimize(
            motion, [Reach.of(0, 1.0)], x0=motion.initial_x(), verify_drake=False)
        assert (True in asked) == (window > 0)
        # a search settles on its AF, not on a common level (its message says which)
        assert c.solve.message.startswith("stopped: the AF moved") == (window > 0)
