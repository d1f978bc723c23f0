"""Solver comparison on the shipped robots: SciPy SLSQP (the paper's) vs Drake's SNOPT and IPOPT.

Every solver gets the same problem on the study's 10 ms grid with the same exact gradients,
from the same start, without altplan's 1 ms correction rounds; each result is then verified at
1 ms (equal-life CV, every limit). Per robot, t_f = 2 s:

* equalize from the uniform motion (the paper's start),
* shortest from the SLSQP equalize optimum,
* reach: the largest AF of the joint that sets the bound, from the uniform motion.

``.venv/bin/python benchmarks/bench_solvers.py [--studies a.yaml,b.yaml] [--t-f 2]``
"""

from __future__ import annotations

import importlib

importlib.import_module("_first")  # first, before numpy: altplan's process settings

import argparse
import logging
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from altplan.tasks import safeguards, zero_failure_hours  # noqa: E402
from altplan.study import build_robot, load_study, poses_rad  # noqa: E402
from motion.drake_solvers import solve_drake  # noqa: E402
from motion.load import LoadModel  # noqa: E402
from motion.objective import Equalize, Shortest  # noqa: E402
from motion.problem import Problem  # noqa: E402
from motion.relaxations import Reach  # noqa: E402
from motion.ranges import reachable  # noqa: E402
from motion.slsqp import solve  # noqa: E402
from motion.verification import verify  # noqa: E402
from motion.trajectory import SplineMotion  # noqa: E402
from record import recorded  # noqa: E402

STUDIES = ["yoo2020.yaml", "yoo2020_f2.yaml", "ur5_payload.yaml", "panda_payload.yaml"]
SOLVERS = ("slsqp", "snopt", "ipopt")


def _run(solver, objective, x0):
    if solver == "slsqp":
        return solve(objective, x0)
    return solve_drake(objective, x0, solver)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--studies", default=",".join(STUDIES))
    p.add_argument("--t-f", type=float, default=2.0)
    p.add_argument("--out", help="also append the output to this Markdown file (stamped)")
    args = p.parse_args()
    logging.getLogger("drake").setLevel(logging.ERROR)  # IPOPT's iteration-limit hints
    with recorded(args.out, "Solvers on the shipped studies (bench_solvers.py)"):
        _table(args)


def _table(args) -> None:
    print(f"{'robot':<20} {'problem':<9} {'solver':<6} {'calls':>6} {'wall_s':>7} "
          f"{'AF':>9} {'CV_%':>8} {'feas':>4}  status")
    for name in args.studies.split(","):
        study = load_study(ROOT / "studies" / name)
        robot = build_robot(study)
        q0, qf = poses_rad(study)
        motion = SplineMotion(q0, qf, args.t_f, study.motion.control_points)
        T_n, guards, dt = zero_failure_hours(study), safeguards(study), study.motion.dt_s
        load = LoadModel(robot, motion, dt)
        check = Problem(robot, T_n, guards, dt).check()
        x_eq = solve(Equalize(load, T_n, guards), motion.initial_x()).x
        j = reachable(Problem(robot, T_n, guards, dt), motion, [motion.initial_x()],
                      perturbed=0).level_bound(T_n)[1]
        problems = [("equalize", Equalize, motion.initial_x()), ("shortest", Shortest, x_eq),
                    (f"reach J{j + 1}", Reach.of(j, 1.0), motion.initial_x())]
        for label, cls, x0 in problems:
            for solver in SOLVERS:
                r = _run(solver, cls(load, T_n, guards), x0)
                v = verify(robot, motion, r.x, **check)
                af = np.asarray(v.af)
                shown = af[j] if label.startswith("reach") else float(np.mean(af))
                cv = 100 * float(np.std(T_n / af) / np.mean(T_n / af))
                print(f"{study.name:<20} {label:<9} {solver:<6} {r.nfev:6d} {r.wall_s:7.2f} "
                      f"{shown:9.4g} {cv:8.3f} {'y' if v.feasible else 'N':>4}  "
                      f"{'converged' if r.converged else 'NOT converged'}: {r.message[:40]}",
                      flush=True)


if __name__ == "__main__":
    main()
