"""Benchmark on the paper's study: both objectives at all nine cycle times, against the paper's
Table 5 and against a finite-difference-gradient Drake baseline measured in the same run.

    make bench            # or: .venv/bin/python benchmarks/bench_paper.py [--jobs 2] [--times 2,3]
                          #     [--objectives shortest] [--control-points 15] [--no-baseline]

Prints per case wall seconds, iterations, function and gradient evaluations, the ratio to the
paper's Table 5 computation time, and, for t_f = 2 and 3 s, the ratio of the same solve with
finite-difference gradients of Drake's inverse dynamics (one Drake call per sample, forward
differences over all variables) to the same solve with the exact forward-mode gradients.
"""

from __future__ import annotations

import importlib

importlib.import_module("_first")  # first, before numpy: altplan's process settings

import argparse
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from altplan.tasks import design_case, safeguards, zero_failure_hours  # noqa: E402
from altplan.study import build_robot, load_study, poses_rad  # noqa: E402
from motion.drake_model import DrakeInverseDynamics  # noqa: E402
from motion.load import LoadEval, LoadModel  # noqa: E402
from motion.objective import Equalize, Shortest  # noqa: E402
from motion.slsqp import solve  # noqa: E402
from motion.trajectory import SplineMotion  # noqa: E402
from record import recorded  # noqa: E402

STUDY = str(ROOT / "studies" / "yoo2020.yaml")
TABLE5_S = {2: 449, 3: 324, 4: 511, 5: 704, 6: 1458, 7: 1918, 8: 3207, 9: 3054, 10: 3886}
TABLE7_MEAN = {2: 4.522e-2, 3: 2.452e-2, 4: 1.172e-2, 5: 6.347e-3, 6: 3.837e-3, 7: 2.331e-3,
               8: 1.743e-3, 9: 1.435e-3, 10: 1.209e-3}


class DrakeFiniteDifferenceLoad(LoadModel):
    """The baseline: torques from Drake, gradients by forward differences (step 1e-7 rad)."""

    STEP = 1e-7

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.drake = DrakeInverseDynamics(self.robot)

    def _value(self, x):
        q, qd, qdd = self._states(x)
        tau = self.drake.torques(q, qd, qdd)
        return qd, tau, self.acceleration_factors(qd, tau)

    def evaluate(self, x, grad: bool = True) -> LoadEval:
        x = np.asarray(x, dtype=float)
        key = (x.tobytes(), grad)
        if key in self._cache:
            return self._cache[key]
        qd, tau, af = self._value(x)
        if not grad:
            out = LoadEval(qd, tau, af)
        else:
            dtau = np.empty(tau.shape + (x.size,))
            daf = np.empty((af.size, x.size))
            for j in range(x.size):
                xp = x.copy()
                xp[j] += self.STEP
                _, tau_p, af_p = self._value(xp)
                dtau[..., j] = (tau_p - tau) / self.STEP
                daf[:, j] = (af_p - af) / self.STEP
            out = LoadEval(qd, tau, af, dtau, daf)
        self._cache = {key: out}
        return out


def _sweep(objective: str, times, jobs: int, control_points: int | None = None):
    t0 = time.perf_counter()
    order = sorted(times, reverse=True)  # longest first, as altplan run does
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        results = list(pool.map(design_case, [STUDY] * len(order), order,
                                [[objective]] * len(order), [control_points] * len(order)))
    wall = time.perf_counter() - t0
    return wall, sorted((r.cases[objective] for r in results), key=lambda c: c.t_f_s)


def _print_sweep(objective: str, wall: float, cases, m: int) -> None:
    paper = sum(TABLE5_S[int(round(c.t_f_s))] for c in cases)
    print(f"\n== {objective}, m = {m}: {len(cases)}-case sweep wall {wall:.1f} s "
          f"(paper Table 5 for these cases {paper} s -> {paper / wall:.0f}x)")
    print(f"{'t_f':>5} {'ok':>3} {'feas':>4} {'iter':>5} {'nfev':>5} {'njev':>5} {'wall_s':>7} "
          f"{'Table5_s':>8} {'x faster':>8} {'AF mean':>10} {'Table7':>10} {'ratio':>6}  active limits")
    for c in cases:
        t = int(round(c.t_f_s))
        af = float(np.mean(c.verification.af))
        print(f"{c.t_f_s:5.0f} {'y' if c.converged_equal else 'N':>3} {'y' if c.feasible else 'N':>4} "
              f"{c.solve.iterations:5d} {c.solve.nfev:5d} {c.solve.njev:5d} {c.solve.wall_s:7.2f} "
              f"{TABLE5_S[t]:8d} {TABLE5_S[t] / c.solve.wall_s:8.0f} {af:10.4e} "
              f"{TABLE7_MEAN[t]:10.4e} {af / TABLE7_MEAN[t]:6.2f}  "
              f"{', '.join(c.verification.active_limits) or '-'}")


def _baseline(t_f_s: float) -> list[str]:
    """Same solves with exact and with finite-difference Drake gradients, one process."""
    study = load_study(STUDY)
    robot = build_robot(study, STUDY)
    q0, qf = poses_rad(study)
    motion = SplineMotion(q0, qf, t_f_s, study.motion.control_points)
    T_n, guards, dt = zero_failure_hours(study), safeguards(study), study.motion.dt_s
    lines = []
    x_eq = None
    for cls in (Equalize, Shortest):
        row = {}
        for name, model in (("exact", LoadModel), ("fd-drake", DrakeFiniteDifferenceLoad)):
            load = model(robot, motion, dt)
            x0 = motion.initial_x() if cls is Equalize else x_eq
            r = solve(cls(load, T_n, guards), x0, maxiter=500)
            row[name] = r
            if cls is Equalize and name == "exact":
                x_eq = r.x
        e, f = row["exact"], row["fd-drake"]
        per_it = (f.wall_s / max(f.iterations, 1)) / (e.wall_s / max(e.iterations, 1))
        lines.append(f"{t_f_s:5.0f} {cls.name:>9} exact {e.wall_s:7.2f} s / {e.iterations:4d} it | "
                     f"fd-drake {f.wall_s:7.2f} s / {f.iterations:4d} it | per iteration "
                     f"{per_it:6.1f}x, per solve {f.wall_s / e.wall_s:6.1f}x")
    return lines


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    p.add_argument("--times", default=",".join(str(t) for t in TABLE5_S),
                   help="cycle times, e.g. 2,5,10 (default: all nine of Table 5)")
    p.add_argument("--objectives", default="equalize,shortest")
    p.add_argument("--control-points", type=int, default=None, help="override the study's m")
    p.add_argument("--no-baseline", action="store_true", help="skip the finite-difference baseline")
    p.add_argument("--out", help="also append the output to this Markdown file (stamped)")
    args = p.parse_args()
    times = [float(t) for t in args.times.split(",")]
    m = args.control_points or load_study(STUDY).motion.control_points
    with recorded(args.out, "The paper study, Tables 5 and 7 (bench_paper.py)"):
        print(f"altplan benchmark: {STUDY}, jobs = {args.jobs}, cores = {os.cpu_count()}, "
              f"m = {m}")
        for objective in args.objectives.split(","):
            wall, cases = _sweep(objective, times, args.jobs, args.control_points)
            _print_sweep(objective, wall, cases, m)
        if not args.no_baseline:
            print("\n== exact forward-mode gradients vs finite-difference Drake baseline "
                  "(same machine)")
            for t in (2.0, 3.0):
                print("\n".join(_baseline(t)), flush=True)


if __name__ == "__main__":
    main()
