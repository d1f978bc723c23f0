"""The results document of a run (results.json) beyond its cases: provenance, the inputs as the
model used them, the work cell, the sample-size trade-off (docs/results.md)."""

from __future__ import annotations

import hashlib
import os
import platform
import subprocess
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from motion.collision import robot_scene

from . import __version__
from . import kernels as _kernels
from . import plan
from . import results as res
from . import search
from .bundle import input_files
from .study import Study, robot_file, sha256


def git_commit() -> str | None:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=5)
        return out.stdout.strip() or None if out.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None


def versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    def v(name):
        try:
            return version(name)
        except PackageNotFoundError:
            return "unknown"

    return {"python": platform.python_version(),
            **{name: v(name) for name in ("numpy", "scipy", "drake", "pin", "coal", "weasyprint")},
            "cpu": cpu(), "kernels": kernels()}


def cpu() -> str:
    """The machine and numpy's SIMD level. The optimum a non-convex solve reaches depends on
    rounding, and numpy picks its loops by the CPU: :mod:`altplan.kernels` holds them (and
    OpenBLAS's kernels) to one level where it can, and :func:`kernels` says whether it did.
    Recorded so that a re-run elsewhere can be told apart."""
    return f"{platform.machine()} {_kernels.level()}"


# whether the numbers are those of any held machine (altplan.kernels.describe)
kernels = _kernels.describe


def _payload(robot) -> dict | None:
    """The payload the model really contains, as welded into Drake and merged into the RNEA."""
    p = robot.payload
    if p is None:
        return None
    parent = p.parent + 1 if isinstance(p.parent, int) else p.parent  # link numbers from 1
    M = np.asarray(p.M, float)
    return {"parent_link": parent, "p_m": M[:3, 3].tolist(), "R": M[:3, :3].tolist(),
            "mass_kg": p.body.mass_kg, "com_m": list(p.body.com_m),
            "inertia_kgm2": [list(r) for r in p.body.inertia_cog_kgm2]}


def inputs(study: Study, robot, objectives: list[str], cycle_times: list[float],
            searched: bool) -> dict:
    joints = []
    margin, speed = study.per_joint("torque_margin"), study.per_joint("speed_margin")
    rate = study.torque_rate_bound()
    sources = study.origin.limit_sources
    sized = plan.sizing(study)
    for i, (j, rj) in enumerate(zip(study.joints, robot.joints)):
        g = j.gearbox
        joints.append({"name": j.name, "q_min_deg": j.q_min_deg, "q_max_deg": j.q_max_deg,
                       "qd_max_rpm": j.qd_max_rpm,
                       "tau_max_Nm": rj.tau_max_Nm,  # the cap every ratio refers to
                       "tau_max_robot_Nm": j.tau_max_Nm, "limit_sources": sources.get(j.name, {}),
                       "tau_rate_Nm": g.rated_torque_Nm, "speed_rate_rpm": g.rated_speed_rpm,
                       "alpha": g.alpha, "gearbox": g.type, "gearbox_source": g.source,
                       "peak_torque_Nm": g.peak_torque_Nm,
                       "momentary_torque_Nm": g.momentary_torque_Nm,
                       "avg_torque_max_Nm": g.avg_torque_max_Nm,
                       "avg_speed_max_rpm": g.avg_speed_max_rpm, "life_h": g.life_h,
                       "min_stroke_deg": g.min_stroke_deg,
                       "life_p": g.life_p, "weibull_beta": g.weibull_beta,
                       "weibull_beta_range": None if g.weibull_beta_range is None
                       else list(g.weibull_beta_range), **sized[i].to_dict(),
                       "torque_margin": float(margin[i]),
                       "torque_rate_max_Nm_s": None if np.isinf(rate[i]) else float(rate[i]),
                       "speed_margin": float(speed[i]),
                       "qdd_max_rad_s2": j.qdd_max_rad_s2, "qddd_max_rad_s3": j.qddd_max_rad_s3,
                       "limits_source": j.limits_source,
                       "start_deg": j.start_deg, "end_deg": j.end_deg})
    m = study.motion
    o = study.origin
    return {
        "robot": {"name": robot.name, "source": robot.source, "dof": robot.dof,
                  "payload": _payload(robot), "total_mass_kg": robot.chain.total_mass_kg,
                  "rated_payload_kg": study.robot.rated_payload_kg,
                  "mount_rpy_deg": list(study.robot.mount_rpy_deg),
                  "gravity_base_m_s2": robot.chain.gravity_base_m_s2.tolist(),
                  "controller": getattr(study.robot, "controller", None),
                  "controller_period_s": getattr(study.robot, "controller_period_s", None),
                  "rated_payload_source": study.robot.rated_payload_source,
                  "robot_file": None if o.robot_path is None else o.shown(o.robot_path),
                  "urdf": None if o.urdf_path is None else o.shown(o.urdf_path),
                  "locked_joints": dict(getattr(study.robot, "locked_joints", {}) or {}),
                  "model_notes": list(robot.model_notes)},
        "joints": joints, "reliability": plan.resolved(study),
        "workcell": _workcell(study, robot),
        "motion": {"control_points": m.control_points_list(), "spline_order": m.spline_order,
                   "dt_s": m.dt_s, "cycle_times_s": cycle_times, "starts": m.starts,
                   "cycle_time_search": None if not searched else {
                       "min_s": m.cycle_times_s.min_s, "max_s": m.cycle_times_s.max_s,
                       "resolution_s": search.resolution_s(m),
                       "coarse_points": search.COARSE_POINTS,
                       "method": "coarse grid, then bisection of the gaps next to each "
                                 "series' best cycle time; the joints' ranges (bound) at each "
                                 "series' best"},
                   "objectives": objectives,
                   "objective_descriptions": {
                       "equalize": "the paper's: minimise log(AM/GM) of the joints' AFs plus a "
                                   "torque-overrun penalty (Eqs. 16, 28, 36), equal AFs imposed",
                       "shortest": "maximise the common AF (shortest test) with equal "
                                   "accelerated test times for all joints and hard torque "
                                   "limits"}},
        "warnings": list(study.origin.warnings),  # likely unit mistakes (altplan.traps)
        "assumptions": [dict(a) if isinstance(a, dict) else a.model_dump()
                        for a in (*o.robot_assumptions, *study.assumptions)],
    }


def _workcell(study: Study, robot) -> dict:
    """What the clearance check covers; ``checked`` False says why nothing is."""
    w, o = study.workcell, study.origin
    out = {"floor_z_m": w.floor_z_m, "clearance_m": w.clearance_m,
           "boxes": [{"name": n, **b.model_dump(exclude={"name"})}
                     for n, b in zip(w.box_names(), w.boxes)],
           "srdf": None if o.srdf_path is None else o.shown(o.srdf_path)}
    scene = robot_scene(robot)
    if scene is None:
        out.update(checked=False, why="the robot has no collision geometry (a screw table, or a "
                   "URDF without <collision> and no payload shape): clearance is not checked")
        return out
    g = robot.geometry
    out.update(checked=True, pairs_checked=scene.n_pairs, pairs=scene.names,
               ignored=[{"pair": [a, b], "why": why} for a, b, why in g.ignored],
               payload_shape=None if g.payload is None else (
                   {"box_m": list(g.payload.box_m)} if g.payload.box_m is not None
                   else {"sphere_m": g.payload.sphere_m}))
    return out


def build(study: Study, study_path: str, robot, objectives: list[str], cases: list[dict],
          searched: bool, jobs: int) -> dict:
    """results.json without its run wall time: provenance, inputs, the recommendation (None when
    no found case fits the calendar limit), the shortest found plan and the cases."""
    times_done = sorted({c["t_f_s"] for c in cases})
    limit_days = study.reliability.max_calendar_days
    best, rec = res.shortest_found(cases), res.recommend(cases, limit_days)
    doc = {"study": study.name, "description": study.description,
           "provenance": {"altplan_version": __version__, "git_commit": git_commit(),
                          "study_file": study_path, "study_sha256": sha256(study_path),
                          "robot_file": _rel(robot_file(study), study_path),
                          "robot_sha256": sha256(robot_file(study)),
                          # the robot file (gearboxes, limits) when the model is a URDF
                          "robot_yaml_file": None if study.origin.robot_path is None
                          else _rel(study.origin.robot_path, study_path),
                          "robot_yaml_sha256": None if study.origin.robot_path is None
                          else sha256(study.origin.robot_path),
                          "input_files": input_file_list(study, study_path),
                          "versions": versions(),
                          "run_date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                          "wall_s": None, "jobs": jobs, "host_cores": os.cpu_count()},
           "inputs": inputs(study, robot, objectives, times_done, searched),
           "recommended": None if rec is None else
           {"t_f_s": cases[rec]["t_f_s"], "objective": cases[rec]["objective"], "index": rec},
           "shortest_found": None if best is None else
           {"t_f_s": cases[best]["t_f_s"], "objective": cases[best]["objective"],
            "index": best, "calendar_days": cases[best]["calendar_days"],
            "max_calendar_days": limit_days,
            "samples_within_limit": plan.samples_within(cases[best], study, limit_days)},
           "sample_size_tradeoff": [] if best is None else plan.tradeoff(study, cases[best]),
           "procedure": None,
           "cases": cases}
    named = rec if rec is not None else best
    if named is not None:  # the case the report details: its odds of passing, its procedure
        odds = plan.pass_probability(study, cases[named])
        cases[named]["pass_probability"] = odds.pop("curve")
        cases[named]["pass_probability_basis"] = odds
        doc["procedure"] = {"case_index": named, **plan.procedure(study, cases[named])}
    return doc


def _rel(path, study_path) -> str:
    """``path`` relative to the study's folder (as the study names its files)."""
    return os.path.relpath(Path(path).resolve(), Path(study_path).resolve().parent)


def input_file_list(study: Study, study_path: str) -> list[dict]:
    """Every input file, relative to the study's folder, with its SHA-256; the collision
    meshes as one entry (their folder, count and one hash over names and bytes)."""
    out = []
    for role, paths in input_files(study, study_path).items():
        if role != "meshes":
            out += [{"role": role, "path": _rel(p, study_path), "sha256": sha256(p)}
                    for p in paths]
        elif paths:
            root = Path(os.path.commonpath([str(p.parent) for p in paths]))
            h = hashlib.sha256()
            for p in paths:
                h.update(str(p.relative_to(root)).encode() + b"\0" + p.read_bytes())
            out.append({"role": f"meshes ({len(paths)} files)", "path": _rel(root, study_path),
                        "sha256": h.hexdigest()})
    return out
