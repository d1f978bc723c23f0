"""What the acceleration and jerk rows the speed limits imply cost SLSQP (issue 15).

    .venv/bin/python benchmarks/bench_rows.py [--iterations 150] [--out docs/benchmarks.md]

The Panda with libfranka's limits (``tests/studies/panda_1p5kg_auto.yaml``, 2 s and 5 s), one
``Shortest`` solve from the uniform motion per m, a fixed number of iterations, once with
every acceleration and jerk row and once without those the speed rows imply
(:meth:`motion.trajectory.SplineMotion.derivative_constraint`). Prints the rows, SLSQP's own
time per iteration (its Fortran routine, timed around each call), the wall, and the largest
difference of the two solves' common level: the feasible set is the same, so the solves may
only part through rounding.
"""

from __future__ import annotations

import importlib

importlib.import_module("_first")  # first, before numpy: altplan's process settings

import argparse
import contextlib
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from altplan.tasks import _case  # noqa: E402
from motion.load import LoadModel  # noqa: E402
from motion.objective import Shortest  # noqa: E402
from motion.slsqp import solve  # noqa: E402
from motion.trajectory import SplineMotion  # noqa: E402
from fortran_time import fortran_seconds  # noqa: E402
from record import append  # noqa: E402

STUDY = ROOT / "tests" / "studies" / "panda_1p5kg_auto.yaml"


@contextlib.contextmanager
def every_row():
    """Every acceleration and jerk row, implied or not (the solver before this change)."""
    keep = SplineMotion.derivative_constraint
    SplineMotion.derivative_constraint = lambda self, order, limit, qd_max_rad_s=None: keep(
        self, order, limit)
    try:
        yield
    finally:
        SplineMotion.derivative_constraint = keep


def _one(p, motion, iterations):
    ob = Shortest(LoadModel(p.robot, motion, p.dt_s), p.T_n_h, p.safeguards)
    rows = ob.A.shape[0] * 2
    t0 = time.perf_counter()
    with fortran_seconds() as fortran:
        r = solve(ob, motion.initial_x(), maxiter=iterations)
    wall = time.perf_counter() - t0
    level = float(np.min(ob.load.evaluate(r.x, grad=False).af / p.T_n_h))
    return rows, fortran[0] / max(1, r.iterations), wall, level, r.iterations


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--iterations", type=int, default=150)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    lines = ["| t_f | m | linear rows (all / kept) | SLSQP's own ms per iteration (all / kept) "
             "| ratio | iterations | wall s (all / kept) | level difference |",
             "|---:|---:|---|---|---:|---|---|---:|"]
    for t_f in (2.0, 5.0):
        _, p, motion = _case(str(STUDY), t_f)
        for m in (17, 31):
            mo = motion.with_control_points(m)
            with every_row():
                a = _one(p, mo, args.iterations)
            b = _one(p, mo, args.iterations)
            lines.append(f"| {t_f:g} s | {m} | {a[0]} / {b[0]} | {1e3 * a[1]:.1f} / "
                         f"{1e3 * b[1]:.1f} | {a[1] / b[1]:.2f}x | {a[4]} / {b[4]} | {a[2]:.1f} / {b[2]:.1f} | "
                         f"{abs(a[3] / b[3] - 1):.1e} |")
            print(lines[-1], flush=True)
    lines.append(f"\n{args.iterations} iterations of `Shortest` from the uniform motion per "
                 "solve (fewer where SLSQP stopped), the two solves one after the other.")
    print(lines[0]), print(lines[1])
    if args.out:
        append(args.out, "Acceleration and jerk rows the speed limits imply "
               "(`benchmarks/bench_rows.py`)", lines)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
