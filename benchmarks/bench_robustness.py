"""Robustness on vendor cases nobody tuned for (issue 15): random robots, payloads, poses and
cycle times, each run as a user would run it, with the shipped defaults.

    .venv/bin/python benchmarks/bench_robustness.py --seed 1 --cases 40 [--jobs 2]
        [--keep DIR [--reuse | --finished]] [--out docs/benchmarks.md]

A case: a robot (UR5 or Panda from ``robots/``, UR10 from the installed example-robot-data
package, ``robots/ur10.yaml``), a steel block on the flange (mass up to the maker's rated
payload, CoM up to 15 cm off the flange axis and 2-10 cm out along it), start and end poses
inside the joint limits (10 % in from each end), clear of the floor and of the robot itself by
the study's 2 cm and holdable (static torque <= 90 % of the cap at both), t_f in 1.5-6 s, both
objectives, floor and SRDF, ``control_points`` left to its default. Each case is one
``altplan run CASE -o OUT --jobs 1 --no-pdf``; ``--jobs`` cases run side by side.

Prints per case the status of each objective, m used, the shortest mode's bound fraction and
the wall time; then found / impossible / not found, the bound fraction's median and 10th
percentile over found shortest modes, the median wall per case and where the time went
(each m's design, the ranges, the routes from their maximisers, the rest). ``--reuse``
continues a stopped run in ``--keep``; ``--finished`` only summarises the cases finished
there. ``--out`` appends the summary to a Markdown file with the commit, date and core count.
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
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from altplan import packages  # noqa: E402
from altplan.study import build_robot, load_study, poses_rad  # noqa: E402
from altplan.studyfile import StudyError  # noqa: E402
from motion import urdf as urdf_io  # noqa: E402
from motion.pin_dynamics import PinocchioDynamics  # noqa: E402
from record import append  # noqa: E402

STEEL_KG_M3 = 7850.0
ROBOTS = {  # robot file, flange link, rated payload [kg] (makers' data sheets)
    "ur5": ("ur5.yaml", "tool0", 5.0),
    "ur10": ("ur10.yaml", "tool0", 10.0),
    "panda": ("panda.yaml", "panda_hand_tcp", 3.0),
}
HOLD_FRACTION = 0.9  # a pose whose static torque exceeds this share of the cap is redrawn
MAX_REDRAWS = 1000  # per case (seed 10: 126 redraws for 40 cases)
# How the cases are drawn (f8dd145: the robot first); a --keep folder records it, and one drawn
# otherwise is refused by --reuse and --finished (the same seed draws other cases there)
DRAW = "robot first"


def _block(rng, mass_kg: float) -> tuple[list[float], dict]:
    """A steel block of ``mass_kg``: edges in ratio ~ (1.6 : 1 : 0.5) with random jitter."""
    ratio = np.array([1.6, 1.0, 0.5]) * rng.uniform(0.8, 1.25, 3)
    edge = (mass_kg / STEEL_KG_M3 / np.prod(ratio)) ** (1 / 3) * ratio
    a, b, c = edge
    m = mass_kg
    inertia = {"Ixx": m / 12 * (b * b + c * c), "Iyy": m / 12 * (a * a + c * c),
               "Izz": m / 12 * (a * a + b * b), "Ixy": 0.0, "Ixz": 0.0, "Iyz": 0.0}
    return [round(float(e), 4) for e in edge], {k: float(v) for k, v in inertia.items()}


def _limits(robot_file: Path) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Joint names and angle limits of a robot file (the URDF's <limit>, as the study reads
    them when the robot file gives none)."""
    data = yaml.safe_load(robot_file.read_text())
    names = [j["name"] for j in data["joints"]]
    path = packages.resolve(data["robot"]["urdf"], robot_file.parent, "robot.urdf")
    _, ujoints = urdf_io.parse(path.read_text())
    return (names, np.array([ujoints[n].lower for n in names]),
            np.array([ujoints[n].upper for n in names]))


def _study(name, robot_file: Path, payload, names, q0_deg, qf_deg, t_f_s) -> dict:
    d = {"name": name, "robot": {"file": str(robot_file)},
         "joints": [{"name": n, "start_deg": round(float(a), 2), "end_deg": round(float(b), 2)}
                    for n, a, b in zip(names, q0_deg, qf_deg)],
         "motion": {"cycle_times_s": [float(t_f_s)], "dt_s": 0.01,
                    "objectives": ["equalize", "shortest"]},
         "reliability": {"confidence": 0.9, "samples": 1, "duty_h_per_day": 20}}
    if payload is not None:
        d["robot"]["payload"] = payload
        d["workcell"] = {"floor_z_m": 0.0, "clearance_m": 0.02}
    return d


def _holdable(study_path: Path) -> bool:
    study = load_study(study_path)
    robot = build_robot(study, study_path)
    dyn = PinocchioDynamics(robot.chain)
    for q in poses_rad(study):
        z = np.zeros((robot.dof, 1))
        tau = dyn.torques(q[:, None], z, z)[:, 0]
        if np.any(np.abs(tau) > HOLD_FRACTION * robot.tau_max_Nm):
            return False
    return True


def draw(seed: int, count: int, folder: Path) -> list[dict]:
    """``count`` random cases written as studies into ``folder``. The robot is drawn first and
    kept while its payload, poses and cycle time are redrawn: redrawing the robot too made a
    robot's share follow how often its random poses pass (seeds 8 and 9, drawn so before
    this change: Panda 30 and 27 of 40, UR5 7 and 5, UR10 3 and 8)."""
    rng = np.random.default_rng(seed)
    limits = {k: _limits(ROOT / "robots" / f) for k, (f, _, _) in ROBOTS.items()}
    cases, redrawn = [], 0
    while len(cases) < count:
        key = str(rng.choice(list(ROBOTS)))
        file, flange, rated = ROBOTS[key]
        names, lo, hi = limits[key]
        name = f"case{len(cases):02d}_{key}"
        path = folder / f"{name}.yaml"
        for attempt in range(MAX_REDRAWS + 1):
            if attempt == MAX_REDRAWS:
                raise SystemExit(f"{key}: no holdable pose clear of floor and self in "
                                 f"{MAX_REDRAWS} draws: check robots/{file}")
            mass = float(rng.uniform(0.2, 1.0) * rated)
            r, phi = float(rng.uniform(0.0, 0.15)), float(rng.uniform(0, 2 * np.pi))
            edge, inertia = _block(rng, mass)
            payload = {"parent_link": flange, "p_m": [0.0, 0.0, 0.0], "mass_kg": round(mass, 3),
                       "com_m": [round(float(r * np.cos(phi)), 4),
                                 round(float(r * np.sin(phi)), 4),
                                 round(float(rng.uniform(0.02, 0.10)), 4)],
                       "inertia_kgm2": inertia, "shape": {"box_m": edge}}
            span = hi - lo
            q0 = lo + span * rng.uniform(0.1, 0.9, lo.size)
            qf = np.clip(q0 + np.radians(rng.uniform(-90, 90, lo.size)), lo + 0.1 * span,
                         hi - 0.1 * span)
            t_f = round(float(rng.uniform(1.5, 6.0)), 1)
            path.write_text(yaml.safe_dump(_study(name, ROOT / "robots" / file, payload, names,
                                                  np.degrees(q0), np.degrees(qf), t_f),
                                           sort_keys=False))
            try:
                ok = _holdable(path)
            except StudyError:  # a pose in the floor or in the robot itself: a user picks another
                ok = False
            if ok:
                break
            redrawn += 1
        cases.append({"name": name, "robot": key, "mass_kg": round(mass, 2),
                      "offset_m": round(r, 3), "t_f_s": t_f, "study": str(path)})
    print(f"drew {count} cases (seed {seed}); {redrawn} draws redrawn (pose in collision or "
          "not holdable)", flush=True)
    return cases


def run_case(case: dict, folder: Path, reuse: bool = False) -> dict:
    out = folder / (case["name"] + "_out")
    done = out / "results.json"
    if reuse and done.exists():  # a case of a stopped run: its own run wall, as measured then
        wall = json.loads(done.read_text())["provenance"]["wall_s"]
        return _row(dict(case, wall_s=wall, exit=0, reused=True), out, None)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "altplan.cli", "run", case["study"], "-o",
                           str(out), "--jobs", "1", "--no-pdf"], cwd=ROOT, capture_output=True,
                          text=True)
    wall = time.perf_counter() - t0
    return _row(dict(case, wall_s=round(wall, 1), exit=proc.returncode), out, proc)


def _row(row: dict, out: Path, proc) -> dict:
    try:
        doc = json.loads((out / "results.json").read_text())
    except OSError:
        row["error"] = (proc.stderr.strip().splitlines() or ["no output"])[-1] if proc else \
            "no results.json"
        return row
    for c in doc["cases"]:
        row[c["objective"]] = c["equal_life"]
        row[f"{c['objective']}_m"] = c["control_points"]
        together = c.get("closest_together") or {}
        row[f"{c['objective']}_apart"] = together.get("ratio")  # searched together: how far
        row[f"{c['objective']}_apart_decides"] = bool(together.get("apart"))
        # the ceiling (how low every joint was held at once) over the bound, and whether it
        # decided the case
        held = c.get("ceiling_together") or {}
        if held and c.get("bound"):
            row[f"{c['objective']}_ceiling"] = held["level_per_h"] / c["bound"]["level_per_h"]
        row[f"{c['objective']}_held_apart"] = bool(held.get("held_apart"))
        if c["objective"] == "shortest":
            row["bound_fraction"] = c["bound_fraction"]
    first = doc["cases"][0] if doc["cases"] else {}
    # where the case's time went: each m's design (both objectives), then its ranges
    tried = first.get("control_points_tried", [])
    row["stage_wall_s"] = {str(t["m"]): t["wall_s"] for t in tried if not t.get("climb_only")}
    # a found case's climb past CLIMB_MAX_M after its ranges (motion.climb): its wall, and the
    # level it reached over the level it started from (the row before)
    row["climb_wall_s"] = sum(t["wall_s"] for t in tried if t.get("climb_only"))
    for before, t in zip(tried, tried[1:]):
        if t.get("climb_only"):
            row["climb_kept"] = t["outcome"].get("shortest") == "found"
            if t["level_per_h"] and before["level_per_h"]:
                row["climb_gain"] = t["level_per_h"] / before["level_per_h"]
    row["ranges_wall_s"] = first.get("ranges_wall_s") or 0.0
    row["ranges_routes_wall_s"] = first.get("ranges_routes_wall_s") or 0.0
    return row


def _together(ratio) -> str:
    """The console line's words for how close the joints came together (None: not searched;
    inf: no motion within every limit was met)."""
    if ratio is None:
        return ""
    if not np.isfinite(ratio):
        return ", no motion within every limit met"
    return f", joints {ratio:.3g}x apart together"


def summary(rows: list[dict]) -> list[str]:
    if not rows:  # --finished before any case finished
        return ["0 cases finished"]
    statuses = [r.get(o, "error") for r in rows for o in ("equalize", "shortest")]
    n = len(statuses)
    counts = {s: statuses.count(s) for s in ("found", "impossible", "not found", "error")}
    fr = np.array([r["bound_fraction"] for r in rows if r.get("bound_fraction") is not None])
    walls = np.array([r["wall_s"] for r in rows])
    ms = [r.get("shortest_m") for r in rows if r.get("shortest") == "found"]
    # impossible because the joints searched together stayed apart (ranges overlapping one by
    # one), told apart from ranges that do not overlap at all
    apart, held = (sum(1 for r in rows for o in ("equalize", "shortest")
                       if r.get(o) == "impossible" and r.get(f"{o}_{k}"))
                   for k in ("apart_decides", "held_apart"))
    lines = [f"{len(rows)} cases x 2 objectives = {n}: " + ", ".join(
        f"{k} {v} ({100 * v / n:.0f} %)" for k, v in counts.items() if v)
        + (f"; of the impossible, {apart} overlap one by one but stay apart together, {held} "
           "cannot be held down together" if counts["impossible"] else "")]
    # by robot: where the not found and impossible objectives are (seeds 29-31: UR10 and Panda)
    by_robot = []
    for robot in sorted({r["robot"] for r in rows}):
        mine = [r.get(o, "error") for r in rows if r["robot"] == robot
                for o in ("equalize", "shortest")]
        by_robot.append(f"{robot} {len(mine) // 2} cases: " + ", ".join(
            f"{k} {mine.count(k)}" for k in counts if mine.count(k)))
    lines.append("by robot: " + "; ".join(by_robot))
    if fr.size:
        lines.append(f"shortest found: bound fraction median {100 * np.median(fr):.0f} %, "
                     f"10th percentile {100 * np.percentile(fr, 10):.0f} % ({fr.size} cases)")
    lines.append(f"wall per case: median {np.median(walls):.0f} s, max {walls.max():.0f} s; "
                 f"m used by found shortest modes: " +
                 ", ".join(f"{m}: {ms.count(m)}" for m in sorted(set(ms))))
    climbs = [r for r in rows if "climb_kept" in r]
    if climbs:
        gains = [r["climb_gain"] for r in climbs if r.get("climb_kept") and "climb_gain" in r]
        lines.append(f"climbed past CLIMB_MAX_M after the ranges: {len(climbs)} cases, kept in "
                     f"{sum(r['climb_kept'] for r in climbs)}" + (
                         f"; level gained median {np.median(gains):.2f}x (min {min(gains):.2f}x, "
                         f"max {max(gains):.2f}x)" if gains else ""))
    return lines + time_split(rows)


def time_split(rows: list[dict]) -> list[str]:
    """Shares of the cases' wall: each m's design, the ranges, the routes from their
    maximisers, the climbs past the cap, the rest; and the median wall by the highest m a case
    was designed at."""
    rows = [r for r in rows if r.get("stage_wall_s") is not None]
    total = sum(r["wall_s"] for r in rows)
    if not rows or total <= 0:
        return []
    stage: dict[str, float] = {}
    for r in rows:
        for m, w in r["stage_wall_s"].items():
            stage[m] = stage.get(m, 0.0) + w
    ranges = sum(r["ranges_wall_s"] for r in rows)
    routes = sum(r.get("ranges_routes_wall_s", 0.0) for r in rows)
    parts = [f"m = {m} {100 * w / total:.0f} %" for m, w in sorted(stage.items(),
                                                                  key=lambda kv: int(kv[0]))]
    climbs = sum(r.get("climb_wall_s", 0.0) for r in rows)
    rest = total - sum(stage.values()) - ranges - routes - climbs
    out = [f"where the time went ({total:.0f} s): " + ", ".join(parts)
           + f", the ranges {100 * ranges / total:.0f} %, the routes from the ranges' maximisers "
           f"{100 * routes / total:.0f} %"
           + (f", the climbs past the cap {100 * climbs / total:.0f} %" if climbs else "")
           + f", the rest {100 * rest / total:.0f} %"]
    top = {}
    for r in rows:
        if r["stage_wall_s"]:
            top.setdefault(max(int(m) for m in r["stage_wall_s"]), []).append(r["wall_s"])
    out.append("by the highest m designed (a climb past the cap not counted): " + ", ".join(
        f"m = {m}: {len(w)} cases, median {np.median(w):.0f} s" for m, w in sorted(top.items())))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cases", type=int, default=40)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--keep", help="folder for the studies and outputs (default: a temp dir)")
    ap.add_argument("--out", help="append the summary to this Markdown file")
    ap.add_argument("--reuse", action="store_true",
                    help="take the cases already finished in --keep as they are (a stopped run, "
                    "continued; their walls are those of that run)")
    ap.add_argument("--finished", action="store_true",
                    help="with --keep: summarise the cases already finished there, run nothing")
    a = ap.parse_args(argv)
    folder = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix="altplan_robust_"))
    folder.mkdir(parents=True, exist_ok=True)
    mark, drawn = folder / "draw.json", {"seed": a.seed, "draw": DRAW}
    kept = json.loads(mark.read_text()) if mark.exists() else None
    if kept != drawn and any(folder.glob("*_out")):
        raise SystemExit(f"--keep {folder}: its cases were drawn "
                         f"{kept or 'before f8dd145 (robot redrawn with the poses)'}, this bench "
                         f"draws {drawn}: run the bench of the commit that drew them")
    mark.write_text(json.dumps(drawn))
    # --finished draws into a folder of its own: the studies in --keep may be in use
    cases = draw(a.seed, a.cases, Path(tempfile.mkdtemp()) if a.finished else folder)
    if a.finished:
        cases = [c for c in cases if (folder / (c["name"] + "_out") / "results.json").exists()]
        a.reuse = True
    t0 = time.perf_counter()
    rows = []
    with ThreadPoolExecutor(a.jobs) as pool:
        for row in pool.map(lambda c: run_case(c, folder, a.reuse), cases):
            rows.append(row)
            print(f"{row['name']:<14} {row['robot']:<5} {row['mass_kg']:5.2f} kg "
                  f"{100 * row['offset_m']:4.1f} cm t_f {row['t_f_s']:.1f} s: equalize "
                  f"{row.get('equalize', '-')} (m {row.get('equalize_m')}), shortest "
                  f"{row.get('shortest', '-')} (m {row.get('shortest_m')}"
                  + (f", {100 * row['bound_fraction']:.0f} % of bound"
                     if row.get("bound_fraction") is not None else "")
                  + _together(row.get("shortest_apart"))
                  + (f", ceiling {row['shortest_ceiling']:.3g}x the bound"
                     if row.get("shortest_ceiling") else "")
                  + f"), {row['wall_s']:.0f} s" + (f" ERROR {row['error']}" if "error" in row
                                                   else ""), flush=True)
    lines = summary(rows) + ([] if a.finished else
                             [f"total wall {time.perf_counter() - t0:.0f} s with {a.jobs} jobs"])
    print("\n".join(lines))
    (folder / "rows.json").write_text(json.dumps(rows, indent=1))
    if a.out:
        which = f"{len(rows)} of {a.cases} cases" if a.finished else f"{a.cases} cases"
        append(a.out, f"Robustness, seed {a.seed}, {which}, --jobs {a.jobs}",
               [f"- {x}" for x in lines])
    return 0


if __name__ == "__main__":
    sys.exit(main())
