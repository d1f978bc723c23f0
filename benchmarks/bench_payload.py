"""Issue 18: what the payload design gains, and how well its screening ranks.

    .venv/bin/python benchmarks/bench_payload.py gains [--studies ur5 panda ur10] [--out F]
    .venv/bin/python benchmarks/bench_payload.py ranks [--study ur5] [--ranks 1 5 20 60 150 300]

``gains``: each robot's study with its fixed payload (``studies/<robot>_payload.yaml``) and the
same study designing its payload (``<robot>_payload_design.yaml``), each ``altplan run ...
--jobs 2 --no-pdf``: the shortest found test of each, their ratio, the designed block and the
run's wall time. ``ranks``: the candidates at the given places of the screening's ranking,
each designed in full at t_f = 2 s (``shortest``): proxy against the verified level and their
rank correlation (Spearman) -- whether designing the screening's best is the right bet.
"""

from __future__ import annotations

import importlib

importlib.import_module("_first")  # first, before numpy: altplan's process settings

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from record import append  # noqa: E402


def _run(study: Path, out: Path, *extra) -> tuple[dict | None, float, str]:
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "altplan.cli", "run", str(study), "-o", str(out),
                        "--jobs", "2", "--no-pdf", *extra], cwd=ROOT, capture_output=True,
                       text=True)
    wall = time.perf_counter() - t0
    try:
        return json.loads((out / "results.json").read_text()), wall, p.stderr
    except OSError:
        return None, wall, p.stderr


def _shortest(doc: dict | None) -> dict | None:
    if not doc or doc["shortest_found"] is None:
        return None
    return doc["cases"][doc["shortest_found"]["index"]]


def gains(robots: list[str], folder: Path) -> list[str]:
    lines = ["| robot | fixed payload: shortest found | designed payload | shorter by | "
             "designed block | wall fixed / design |", "|---|---|---|---|---|---|"]
    for r in robots:
        fixed, w0, _ = _run(ROOT / "studies" / f"{r}_payload.yaml", folder / f"{r}_fixed")
        design, w1, err = _run(ROOT / "studies" / f"{r}_payload_design.yaml", folder / f"{r}_pd")
        a, b = _shortest(fixed), _shortest(design)
        ta = "not found" if a is None else f"{a['test_hours']:,.0f} h ({a['t_f_s']:g} s)"
        tb = "not found" if b is None else f"{b['test_hours']:,.0f} h ({b['t_f_s']:g} s)"
        ratio = "-" if a is None or b is None else f"{a['test_hours'] / b['test_hours']:.1f}x"
        blk = "-"
        if design and design.get("payload_design"):
            x = design["payload_design"]["payload"]
            e = x["edges_m"]
            blk = (f"{x['mass_kg']:g} kg, {1000 * x['com_offset_m']:.0f} mm off, "
                   f"{1000 * e['radial']:.0f} x {1000 * e['tangential']:.0f} x "
                   f"{1000 * e['axial']:.0f} mm, {x['angle_deg']:g} deg")
        elif design is None:
            blk = (err.strip().splitlines() or ["no output"])[-1][:80]
        lines.append(f"| {r} | {ta} | {tb} | {ratio} | {blk} | {w0:.0f} s / {w1:.0f} s |")
        print(lines[-1], flush=True)
    return lines


def ranks(robot: str, places: list[int], folder: Path) -> list[str]:
    from altplan import payload_design as pd
    from altplan.study import build_robot, load_study
    path = ROOT / "studies" / f"{robot}_payload_design.yaml"
    study = load_study(path)
    bare = build_robot(study)
    blocks, _ = pd.grid(study.robot.payload_design, bare.chain.gravity_m_s2,
                        study.robot.rated_payload_kg, study.robot.payload_chart)
    ranked = pd.screen(study, bare, blocks)
    raw = yaml.safe_load(path.read_text())
    lines = ["| rank | block | proxy AF | shortest at 2 s: status | level 1/h | test h |",
             "|---|---|---|---|---|---|"]
    proxy, level = [], []
    for k in places:
        c = ranked[k - 1]
        data = pd.rebased(pd.study_data(raw, c.block, study.robot.payload_design.parent_link,
                                        True), path, folder)
        f = folder / f"rank{k}.yaml"
        f.write_text(yaml.safe_dump(data, sort_keys=False))
        doc, wall, _ = _run(f, folder / f"rank{k}_out", "--cycle-times", "2", "--objective",
                            "shortest")
        s = _shortest(doc)
        lv = None if s is None else min(a / t for a, t in zip(s["af_optimal"], s["T_n_h"]))
        proxy.append(c.proxy_af)
        level.append(0.0 if lv is None else lv)
        hours = "-" if s is None else f"{s['test_hours']:,.0f}"
        shown = "-" if lv is None else f"{lv:.3g}"
        lines.append(f"| {k} | {c.words()} | {c.proxy_af:.3g} | "
                     f"{'found' if s else 'not found'} | {shown} | {hours} |")
        print(lines[-1], f"({wall:.0f} s)", flush=True)
    rp, rl = (np.argsort(np.argsort(v)) for v in (proxy, level))
    rho = float(np.corrcoef(rp, rl)[0, 1])
    lines.append(f"\nSpearman rank correlation, proxy vs verified level ({len(places)} "
                 f"candidates of {len(ranked)}): {rho:.2f}")
    print(lines[-1])
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=["gains", "ranks"])
    ap.add_argument("--studies", nargs="+", default=["ur5", "panda", "ur10"])
    ap.add_argument("--study", default="ur5")
    ap.add_argument("--ranks", nargs="+", type=int, default=[1, 5, 20, 60, 150, 300])
    ap.add_argument("--out", default=None, help="append the table to this markdown file")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        if a.what == "gains":
            lines = gains(a.studies, Path(tmp))
            title = "Payload design: fixed payload vs designed (issue 18)"
        else:
            lines = ranks(a.study, a.ranks, Path(tmp))
            title = f"Payload screening: proxy rank vs verified level, {a.study} (issue 18)"
    if a.out:
        append(a.out, title, lines)
    return 0


if __name__ == "__main__":
    sys.exit(main())
