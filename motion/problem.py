"""What every solve of one study's cases shares, in one frozen value (issue 16).

A :class:`Problem` holds the robot, each joint's zero-failure test time ``T_n`` (Eq. 7), the
safeguards (torque margin and rate, the gearbox averages) and the solve grid ``dt_s``; the
limits themselves are :data:`motion.limits.JOINT_LIMITS`. The design functions of
:mod:`motion.testmode`, :mod:`motion.ranges` and :mod:`motion.control_points` take one instead
of the same four loose values, and :mod:`altplan.tasks` builds it once per worker and study.
What changes from solve to solve -- the motion (cycle time, m), the start, the stages -- stays
an argument.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .objective import Safeguards
from .robot import Robot
from .solver import CaseResult, optimize
from .verification import Verification, verify
from .trajectory import SplineMotion


@dataclass(frozen=True, eq=False)
class Problem:
    robot: Robot
    T_n_h: np.ndarray  # per joint [h], Eq. (7)
    safeguards: Safeguards
    dt_s: float  # the optimizer's grid (the study's motion.dt_s)
    # Shortest solves stop once their level settled over this many iterations (0: SLSQP's own
    # test, as in the paper; motion.slsqp.solve)
    settle_iterations: int = 0
    # every solve stops, unconverged, once its iterates stopped moving over this many
    # iterations (0: never; motion.slsqp.solve's ``stall``)
    stall_iterations: int = 0
    # equal-life solves stop, unconverged, once their joints came no closer over this many
    # iterations (0: never; motion.slsqp.solve's ``progress``)
    progress_iterations: int = 0
    # the solves' AFs on this finer grid from the solve grid's dynamics (motion.quadrature;
    # None: on the solve grid, the paper's sum)
    af_dt_s: float | None = None
    # the max-min relaxations that rank the starts of Shortest's routes stop at this many
    # iterations (motion.testmode._maxmin_routes; 200: the paper study's, to their own test)
    relaxation_maxiter: int = 200
    # the solve grids put a sample on every knot, each grid's step shortened to a whole
    # fraction of a knot span (SplineMotion.knot_grid_dt); False: the study's step as it is,
    # the paper's
    knot_grid: bool = False

    def __post_init__(self):
        T = np.asarray(self.T_n_h, dtype=float) * np.ones(self.robot.dof)
        T.setflags(write=False)
        object.__setattr__(self, "T_n_h", T)

    def optimize(self, motion: SplineMotion, stages, **kw) -> CaseResult:
        """:func:`motion.solver.optimize` of ``stages`` on this problem (``dt_s`` may be given:
        the ranges solve on a coarser grid; either is put on the knots with ``knot_grid``)."""
        kw["dt_s"] = self.grid(motion, kw.get("dt_s"))
        kw.setdefault("settle", self.settle_iterations)
        kw.setdefault("stall", self.stall_iterations)
        kw.setdefault("progress", self.progress_iterations)
        kw.setdefault("af_dt_s", self.af_dt_s)
        return optimize(self.robot, motion, stages, self.T_n_h, self.safeguards, **kw)

    def grid(self, motion: SplineMotion, dt_s: float | None = None) -> float:
        """The step of a solve grid of ``motion`` asked at ``dt_s`` (None: the study's)."""
        dt = self.dt_s if dt_s is None else dt_s
        return motion.knot_grid_dt(dt) if self.knot_grid else dt

    def check(self) -> dict:
        """The keyword arguments of :func:`motion.verification.verify` for these safeguards (no
        Drake comparison: the designs run it once on what they return)."""
        return dict(torque_margin=np.asarray(self.safeguards.torque_margin, float)
                    * np.ones(self.robot.dof),
                    torque_rate_max_Nm_s=self.safeguards.torque_rate_max_Nm_s,
                    speed_margin=self.safeguards.speed_margin, drake=False)

    def verify(self, motion: SplineMotion, x) -> Verification:
        """Every limit of motion ``x`` at 1 ms (:func:`motion.verification.verify`)."""
        return verify(self.robot, motion, x, **self.check())
