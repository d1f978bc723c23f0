"""Where a case's ranges go: every ``Reach`` search of its design, by m (issue 15).

    .venv/bin/python benchmarks/bench_ranges.py STUDY:T_F [STUDY:T_F ...] [--out docs/benchmarks.md]

Designs each case (both objectives, the study's control points) in this process with
:func:`motion.ranges.reach_from` wrapped, and prints each search (m, joint, sense, the joint's
extreme in the ranges after it, iterations, wall) and per m the searches and their seconds.
Measured the same way (a probe with this wrapper) on four found cases of robustness seed 30
(benchmarks.md, "Where a found case's ranges go"): the bound searched again at m = 31 after
the climb was two thirds of the ranges' time.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
importlib.import_module("_first")  # first, before numpy: altplan's process settings

import motion.ranges as ranges  # noqa: E402
from altplan.tasks import design_case  # noqa: E402
from motion.modes import _found  # noqa: E402
from record import recorded  # noqa: E402


def logged(searches: list):
    """``ranges.reach_from`` that appends, per call, (m, joint, sense, the joint's extreme in the
    ranges after it, iterations, seconds)."""
    inner = ranges.reach_from

    def reach_from(p, motion, j, sense, x0, r, af_initial, stop=0.0):
        n = r.iterations
        t0 = time.perf_counter()
        inner(p, motion, j, sense, x0, r, af_initial, stop)
        af = (r.hi if sense > 0 else r.lo)[j]
        searches.append((motion.m, j, sense, float(af), r.iterations - n,
                         time.perf_counter() - t0))
    return reach_from


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases", nargs="+", help="study.yaml:t_f_s")
    ap.add_argument("--out", help="append the output to this Markdown file")
    args = ap.parse_args(argv)
    with recorded(args.out, "Where a case's ranges go (every Reach search, by m)"):
        for spec in args.cases:
            path, t_f = spec.rsplit(":", 1)
            searches: list = []
            ranges.reach_from = logged(searches)
            t0 = time.perf_counter()
            d = design_case(path, float(t_f), ["equalize", "shortest"])
            wall = time.perf_counter() - t0
            by_m = defaultdict(lambda: [0, 0, 0.0])
            for m, j, sense, af, it, s in searches:
                print(f"  m = {m:2d} joint {j} {'max' if sense > 0 else 'min'} "
                      f"(range now AF {af:.4g}) {it:4d} iterations {s:6.1f} s")
                by_m[m][0] += 1
                by_m[m][1] += it
                by_m[m][2] += s
            found = {k: _found(c) for k, c in d.cases.items()}
            print(f"{Path(path).name} at {t_f} s: {wall:.0f} s in all, found {found}; "
                  + "; ".join(f"m = {m}: {n} searches, {it} iterations, {s:.1f} s"
                              for m, (n, it, s) in sorted(by_m.items())))


if __name__ == "__main__":
    main()
