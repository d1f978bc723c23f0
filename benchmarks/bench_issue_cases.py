"""Issue 15's four vendor cases, written from the issue's descriptions as a user would
(``tests/studies/*_auto.yaml``), each run as ``altplan run CASE --jobs 1 --no-pdf`` with
``control_points`` left to its default:

    .venv/bin/python benchmarks/bench_issue_cases.py [--jobs 2] [--out docs/benchmarks.md]

UR5 + 4 kg 3 cm off axis at 2 s; UR10 (example-robot-data) + 10 kg 8 cm off axis at 2 s;
Panda + 1.5 kg on panda_hand, fingers locked, at 2 s; UR5 without payload at 4 s. Prints each
case's status per objective, the m used, the shortest mode's bound fraction, how far apart the
joints stayed when searched together (cases not found) and the wall time. Only the first runs
in ``make test-all`` (tests/test_vendor_auto.py): the others take 13-35 min each here.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_robustness import run_case  # noqa: E402
from record import append  # noqa: E402

CASES = ["ur5_4kg_auto", "ur10_10kg_auto", "panda_1p5kg_auto", "ur5_bare_auto"]


def line(row: dict) -> str:
    words = []
    for o in ("equalize", "shortest"):
        w = f"{o} {row.get(o, 'error')} (m = {row.get(o + '_m')})"
        if row.get(o + "_apart") is not None:
            w += f", joints {row[o + '_apart']:.3g}x apart together"
        words.append(w)
    frac = row.get("bound_fraction")
    return (f"| {row['name']} | " + " | ".join(words)
            + f" | {'' if frac is None else f'{100 * frac:.0f} %'} | {row['wall_s']:.0f} s |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", help="append the table to this Markdown file")
    a = ap.parse_args(argv)
    folder = Path(tempfile.mkdtemp(prefix="altplan_issue15_"))
    cases = [{"name": n, "robot": n.split("_")[0], "mass_kg": 0.0, "offset_m": 0.0,
              "t_f_s": 0.0, "study": str(ROOT / "tests" / "studies" / f"{n}.yaml")}
             for n in CASES]
    with ThreadPoolExecutor(a.jobs) as pool:
        rows = list(pool.map(lambda c: run_case(c, folder), cases))
    lines = ["| case | equalize | shortest | bound | wall |", "|---|---|---|---:|---:|"]
    lines += [line(r) for r in rows]
    print("\n".join(lines))
    if a.out:
        append(a.out, f"Issue 15's four cases, --jobs {a.jobs}", lines)
    return 0


if __name__ == "__main__":
    sys.exit(main())
