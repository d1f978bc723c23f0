"""Benchmark of the run's parallel speed-up (issue 9): the same design search with 1 and 2 local
workers in one run of this script, and the cost of one solve split into dynamics + gradients
and the rest (SLSQP itself, constraint assembly, verification).

    .venv/bin/python benchmarks/bench_parallel.py [--study studies/yoo2020_search.yaml]
        [--objective shortest|equalize|both] [--cycle-times 2,3] [--scheduler local]

The default is the paper study searched in 2-10 s for m = 10, 15, 20 (~10 min with 2 workers,
~20 min with 1).

Prints the wall time of each run, the ratio, whether the numbers agree, and for t_f = 2 s the
split of one ``shortest`` design's time.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import pstats
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from record import recorded  # noqa: E402


def _run(study: str, out: Path, jobs: int, a) -> tuple[float, list]:
    cmd = [sys.executable, "-m", "altplan.cli", "run", study, "-o", str(out), "--no-pdf",
           "--jobs", str(jobs)] + (["--objective", a.objective] if a.objective else [])
    if a.cycle_times:
        cmd += ["--cycle-times", a.cycle_times]
    if a.scheduler:
        cmd += ["--scheduler", a.scheduler]
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, capture_output=True, check=False)
    wall = time.perf_counter() - t0
    doc = json.loads((out / "results.json").read_text())
    return wall, [(c["t_f_s"], c["control_points"], c["start"], c["objective"], c["af_optimal"])
                  for c in doc["cases"]]


def _split(study: str, t_f_s: float) -> None:
    from altplan.tasks import design_case

    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.runcall(design_case, study, t_f_s, ["equalize", "shortest"])
    total = time.perf_counter() - t0
    st = pstats.Stats(prof)
    dyn = sum(v[3] for k, v in st.stats.items()
              if k[2] in ("torques", "torques_and_jacobian") and "pin_dynamics" in k[0])
    grad = sum(v[3] for k, v in st.stats.items()
               if k[2] == "_evaluate_with_gradient" and "load.py" in k[0])
    geo = sum(v[3] for k, v in st.stats.items()
              if k[2] in ("distances", "gradients") and "collision.py" in k[0])
    rest = total - dyn - grad - geo
    print(f"one design at t_f = {t_f_s:g} s (equalize + shortest + ranges): {total:.1f} s; "
          f"dynamics (Pinocchio RNEA and derivatives) {dyn:.1f} s ({100 * dyn / total:.0f} %), "
          f"AF gradient chain rule {grad:.1f} s ({100 * grad / total:.0f} %), clearance queries "
          f"{geo:.1f} s, the rest (SLSQP, constraint assembly, 1 ms verification) "
          f"{rest:.1f} s ({100 * rest / total:.0f} %)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--study", default="studies/yoo2020_search.yaml")
    ap.add_argument("--objective", default=None, help="default: the study's objectives")
    ap.add_argument("--cycle-times", default="")
    ap.add_argument("--scheduler", default=None)
    ap.add_argument("--out", help="also append the output to this Markdown file (stamped)")
    a = ap.parse_args()
    with recorded(a.out, "Workers: one against two (bench_parallel.py)"):
        with tempfile.TemporaryDirectory() as tmp:
            w1, n1 = _run(a.study, Path(tmp) / "one", 1, a)
            w2, n2 = _run(a.study, Path(tmp) / "two", 2, a)
        print(f"{a.study}, objective {a.objective or 'the study'}'s, cycle times "
              f"{a.cycle_times or 'the study'}'s: {len(n1)} cases")
        print(f"1 worker: {w1:.1f} s; 2 workers: {w2:.1f} s; speed-up {w1 / w2:.2f}x; "
              f"same numbers: {n1 == n2}")
        _split(a.study, 2.0)


if __name__ == "__main__":
    main()
