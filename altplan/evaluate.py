"""``altplan evaluate``: the paper's initial "uniform" motion at every cycle time (Table 6).

AFs use the study's sampling step (the paper's 10 ms), so they compare with Table 6; peak
torque and speed are taken on a 1 ms grid, where peaks between samples are not missed.
"""

from __future__ import annotations

import numpy as np

from motion.control_points import AUTO_CONTROL_POINTS
from motion.load import LoadModel
from motion.verification import sample_motion
from motion.trajectory import SplineMotion

from .schema import AUTO
from .search import first_times
from .study import build_robot, load_study, poses_rad, warn

PEAK_DT_S = 1e-3


def initial_case(robot, q0, qf, t_f_s: float, n_ctrl: int, dt_s: float) -> dict:
    motion = SplineMotion(q0, qf, t_f_s, n_ctrl)
    x = motion.initial_x()
    af = LoadModel(robot, motion, dt_s).evaluate(x, grad=False).af
    s, tau = sample_motion(robot, motion, x, PEAK_DT_S)
    return {"t_f_s": float(t_f_s), "control_points": int(n_ctrl), "af_initial": af.tolist(),
            "peak_torque_ratio": (np.abs(tau).max(axis=1) / robot.tau_max_Nm).tolist(),
            "peak_speed_ratio": (np.abs(s.qd_rad_s).max(axis=1) / robot.qd_max_rad_s).tolist()}


def evaluate_study(path) -> dict:
    study = load_study(path)
    warn(study)
    robot = build_robot(study, path)
    q0, qf = poses_rad(study)
    m = study.motion
    designed = {"payload_designed": True} if study.robot.payload_design is not None else {}
    return {"study": study.name, "joints": [j.name for j in robot.joints], **designed,
            "cases": [initial_case(robot, q0, qf, t, AUTO_CONTROL_POINTS[0] if n == AUTO else n,
                                   m.dt_s) for n in m.control_points_list()
                      for t in first_times(m)]}


def format_table(result: dict) -> str:
    cases, names = result["cases"], result["joints"]
    w = max(11, 1 + max(len(n) for n in names))
    head = f"{'t_f [s]':>8}  {'quantity':<18}" + "".join(f"{n:>{w}}" for n in names)
    what = (" without a payload (robot.payload_design: `altplan run` designs it)"
            if result.get("payload_designed") else "")
    lines = [f"study {result['study']}: initial (uniform) motion{what}", head, "-" * len(head)]
    rows = (("AF", "af_initial", ".4e"), ("peak |tau|/tau_max", "peak_torque_ratio", ".3f"),
            ("peak |qd|/qd_max", "peak_speed_ratio", ".3f"))
    prev = None
    several_m = len({c["control_points"] for c in cases}) > 1
    for c in cases:
        if several_m and c["control_points"] != prev:
            lines.append(f"m = {c['control_points']} control points per joint")
        prev = c["control_points"]
        for i, (label, key, fmt) in enumerate(rows):
            t = f"{c['t_f_s']:8.2f}" if i == 0 else " " * 8
            lines.append(f"{t}  {label:<18}" + "".join(f"{v:{w}{fmt}}" for v in c[key]))
    flags = [f"t_f = {c['t_f_s']:g} s, m = {c['control_points']}: {names[i]} {what} over its limit"
             for c in cases for key, what in (("peak_torque_ratio", "torque"),
                                               ("peak_speed_ratio", "speed"))
             for i, v in enumerate(c[key]) if v > 1.001]
    if flags:
        lines += ["", "LIMITS EXCEEDED by the initial motion:"] + [f"  {f}" for f in flags]
    return "\n".join(lines)
