"""Report part: the independent re-check of the recommended case against its trajectory CSVs
(Eq. (10) of Yoo et al. 2020 and the 1 ms limit peaks), next to the runner's values."""

from __future__ import annotations



import numpy as np
from .fmt import DASH, RPM_PER_RAD_S, fmt_fixed, fmt_pct, fmt_sci, fmt_tf, wrap_name
from .load import Trajectory



# Tolerances of the renderer's independent re-check against the trajectory CSVs.
RECHECK_TOL = {"af_rel": 0.01, "ratio_abs": 0.005, "angle_deg": 0.1, "rate_rel": 0.05,
               "pose_deg": 0.05, "end_speed_rpm": 0.05, "t_f_s": 1.5e-3}


def acceleration_factors(tr: Trajectory, joints: list[dict]) -> np.ndarray:
    """Eq. (10), trapezoidal rule: (1/t_f)∫|ω||τ|^α dt / (τ_rate^α ω_rate), ω in rpm."""
    out = []
    t_f = tr.t[-1] - tr.t[0]
    for j, jt in enumerate(joints):
        a = float(jt["alpha"])
        f = np.abs(tr.qd[j] * RPM_PER_RAD_S) * np.abs(tr.tau[j]) ** a
        integral = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(tr.t)))
        out.append(integral / t_f / (float(jt["tau_rate_Nm"]) ** a * float(jt["speed_rate_rpm"])))
    return np.array(out)


def limit_peaks(tr: Trajectory, joints: list[dict]) -> dict[str, np.ndarray]:
    qdeg = np.rad2deg(tr.q)
    qmin = np.array([float(j["q_min_deg"]) for j in joints])[:, None]
    qmax = np.array([float(j["q_max_deg"]) for j in joints])[:, None]
    return {
        "torque": np.max(np.abs(tr.tau), axis=1) / np.array([float(j["tau_max_Nm"]) for j in joints]),
        "speed": np.max(np.abs(tr.qd * RPM_PER_RAD_S), axis=1)
        / np.array([float(j["qd_max_rpm"]) for j in joints]),
        "angle": np.min(np.minimum(qdeg - qmin, qmax - qdeg), axis=1),
        "rate": np.max(np.abs(np.gradient(tr.tau, tr.t, axis=1)), axis=1),
    }


def recheck_case(case: dict, opt: Trajectory, init: Trajectory | None,
                 joints: list[dict]) -> dict:
    """Recompute AF (Eq. 10) and the limit peaks from the CSVs, compare with results.json."""
    tol = RECHECK_TOL
    af = acceleration_factors(opt, joints)
    af0 = acceleration_factors(init, joints) if init is not None else None
    pk = limit_peaks(opt, joints)
    rows, all_ok = [], True
    for j, jt in enumerate(joints):
        d_af = abs(af[j] / case["af_optimal"][j] - 1.0)
        d_af0 = abs(af0[j] / case["af_initial"][j] - 1.0) if af0 is not None else None
        d_tau = abs(pk["torque"][j] - case["peak_torque_ratio"][j])
        d_qd = abs(pk["speed"][j] - case["peak_speed_ratio"][j])
        d_ang = abs(pk["angle"][j] - case["angle_margin_deg"][j])
        rep_rate = float(case["peak_torque_rate_Nm_s"][j])
        d_rate = abs(pk["rate"][j] / rep_rate - 1.0) if rep_rate else abs(pk["rate"][j])
        ok = (d_af <= tol["af_rel"] and (d_af0 is None or d_af0 <= tol["af_rel"])
              and d_tau <= tol["ratio_abs"] and d_qd <= tol["ratio_abs"]
              and d_ang <= tol["angle_deg"] and d_rate <= tol["rate_rel"])
        all_ok &= ok
        rows.append({"joint": wrap_name(jt["name"]), "af_reported": fmt_sci(case["af_optimal"][j]),
                     "af_csv": fmt_sci(af[j]), "d_af": fmt_pct(d_af, 3),
                     "d_af0": fmt_pct(d_af0, 3) if d_af0 is not None else DASH,
                     "d_tau": fmt_fixed(100 * d_tau, 3), "d_qd": fmt_fixed(100 * d_qd, 3),
                     "d_ang": fmt_fixed(d_ang, 3), "d_rate": fmt_pct(d_rate, 2),
                     "ok": ok})
    checks = []

    def add(label: str, ok: bool, detail: str) -> None:
        nonlocal all_ok
        all_ok &= ok
        checks.append({"label": label, "ok": ok, "detail": detail})

    t_f = float(case["t_f_s"])
    dt = np.diff(opt.t)
    add("Cycle time of the optimal CSV equals t_f",
        abs(opt.t[-1] - opt.t[0] - t_f) <= tol["t_f_s"],
        f"{opt.t[-1] - opt.t[0]:.4f} s vs t_f = {fmt_tf(t_f)} s")
    add("Sampling step 1 ms", bool(np.all(np.abs(dt - 1e-3) < 1e-5)),
        f"{dt.min() * 1e3:.4f}…{dt.max() * 1e3:.4f} ms")
    q0 = np.rad2deg(opt.q[:, 0])
    qf = np.rad2deg(opt.q[:, -1])
    dpose = max(max(abs(q0[j] - float(jt["start_deg"])), abs(qf[j] - float(jt["end_deg"])))
                for j, jt in enumerate(joints))
    add("Start and end pose q(0) = q0, q(t_f) = qf", dpose <= tol["pose_deg"],
        f"max deviation {dpose:.4f} deg")
    vend = float(np.max(np.abs(opt.qd[:, [0, -1]]))) * RPM_PER_RAD_S
    add("At rest at start and end, q̇(0) = q̇(t_f) = 0", vend <= tol["end_speed_rpm"],
        f"max |q̇| {vend:.4f} rpm")
    return {"rows": rows, "checks": checks, "ok": all_ok,
            "tolerances": (f"AF {fmt_pct(tol['af_rel'], 0)} relative, peak ratios "
                           f"{100 * tol['ratio_abs']:g} percentage points, angle margin "
                           f"{tol['angle_deg']:g} deg, torque rate {fmt_pct(tol['rate_rel'], 0)}")}


# ------------------------------------------------------------------------------ figures
