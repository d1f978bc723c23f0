"""What one joint alone at m = 31 saves per SLSQP iteration against every joint at m = 31.

    .venv/bin/python benchmarks/bench_joint_m.py [--iterations 60] [--out docs/benchmarks.md]

The Panda with libfranka's limits (``tests/studies/panda_1p5kg_auto.yaml``, 2 s and 5 s) and a
UR5 with 4 kg (``tests/studies/ur5_4kg_auto.yaml``, 2 s): one ``Shortest`` solve from the
uniform motion, a fixed number of iterations, once over every joint's m = 31 control points and
once with only the last joint at m = 31 and the others on m = 17 curves
(:mod:`motion.subspace`). Prints the variables, SLSQP's own time per iteration (its Fortran
routine, timed around each call), the rest of the time per iteration (torques, clearance,
constraint rows) and the wall.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from altplan.tasks import _case  # noqa: E402
from motion.load import LoadModel  # noqa: E402
from motion.objective import Shortest  # noqa: E402
from motion.slsqp import solve  # noqa: E402
from motion.subspace import JointControlPoints, Restricted  # noqa: E402
from fortran_time import fortran_seconds  # noqa: E402
from record import append  # noqa: E402

CASES = (("panda_1p5kg_auto.yaml", 2.0), ("panda_1p5kg_auto.yaml", 5.0),
         ("ur5_4kg_auto.yaml", 2.0))


def _one(p, motion, iterations, joints=None):
    ob = Shortest(LoadModel(p.robot, motion, p.dt_s), p.T_n_h, p.safeguards)
    if joints is not None:
        ob = Restricted(ob, joints)
    x0 = motion.initial_x() if joints is None else joints.project(motion.initial_x())
    nvar = len(ob.bounds())
    t0 = time.perf_counter()
    with fortran_seconds() as fortran:
        r = solve(ob, x0, maxiter=iterations)
    wall = time.perf_counter() - t0
    it = max(1, r.iterations)
    return nvar, fortran[0] / it, (wall - fortran[0]) / it, wall, r.iterations


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--iterations", type=int, default=60)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    lines = ["| case | t_f | variables (all / one) | SLSQP's own ms per iteration (all / one) "
             "| ratio | the rest, ms per iteration (all / one) | iterations | wall s (all / one) |",
             "|---|---:|---|---|---:|---|---|---|"]
    for study, t_f in CASES:
        _, p, motion = _case(str(ROOT / "tests" / "studies" / study), t_f)
        fine, coarse = motion.with_control_points(31), motion.with_control_points(17)
        joints = JointControlPoints.of(fine, coarse, [fine.n - 1])
        a = _one(p, fine, args.iterations)
        b = _one(p, fine, args.iterations, joints)
        lines.append(f"| {study} | {t_f:g} s | {a[0]} / {b[0]} | {1e3 * a[1]:.1f} / "
                     f"{1e3 * b[1]:.1f} | {a[1] / b[1]:.2f}x | {1e3 * a[2]:.1f} / "
                     f"{1e3 * b[2]:.1f} | {a[4]} / {b[4]} | {a[3]:.1f} / {b[3]:.1f} |")
        print(lines[-1], flush=True)
    lines.append(f"\n{args.iterations} iterations of `Shortest` from the uniform motion per "
                 "solve (fewer where SLSQP stopped), the two solves one after the other.")
    print(lines[0]), print(lines[1])
    if args.out:
        append(args.out, "One joint alone at m = 31 (`benchmarks/bench_joint_m.py`)", lines)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
