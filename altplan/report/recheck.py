"""Report part: the independent re-check of the recommended case against its trajectory CSVs
(Eq. (10) of Yoo et al. 2020 and the 1 ms limit peaks), next to the runner's values."""

from __future__ import annotations



import numpy as np

from motion.limits import JOINT_LIMITS

from .fmt import DASH, RPM_PER_RAD_S, fmt_fixed, fmt_pct, fmt_sci, fmt_tf, wrap_name
from .load import Trajectory



# Tolerances of the renderer's independent re-check against the trajectory CSVs.
RECHECK_TOL = {"af_rel": 0.01, "pose_deg": 0.05, "end_speed_rpm": 0.05, "t_f_s": 1.5e-3}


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
    """The re-check's own computation, from a trajectory CSV, of each limit's value as
    results.json gives it (keys of motion.limits.JOINT_LIMITS; a limit without one here is not
    re-checked): peak ratios, angle margin, torque rate by central differences, and the
    averages of Eqs. (8)-(9) by the trapezoidal rule, acceleration and jerk from the CSV's q̈."""
    qdeg = np.rad2deg(tr.q)
    qmin = np.array([float(j["q_min_deg"]) for j in joints])[:, None]
    qmax = np.array([float(j["q_max_deg"]) for j in joints])[:, None]
    alpha = np.array([float(j["alpha"]) for j in joints])[:, None]
    w = np.abs(tr.qd)
    dt = np.diff(tr.t)

    def integral(f):
        return np.sum(0.5 * (f[:, 1:] + f[:, :-1]) * dt, axis=1)

    S1 = integral(w)
    with np.errstate(divide="ignore", invalid="ignore"):
        teq = np.where(S1 > 0, (integral(w * np.abs(tr.tau) ** alpha) / S1) ** (1 / alpha[:, 0]),
                       0.0)
    return {
        "torque": np.max(np.abs(tr.tau), axis=1) / np.array([float(j["tau_max_Nm"]) for j in joints]),
        "speed": np.max(np.abs(tr.qd * RPM_PER_RAD_S), axis=1)
        / np.array([float(j["qd_max_rpm"]) for j in joints]),
        "angle": np.min(np.minimum(qdeg - qmin, qmax - qdeg), axis=1),
        "rate": np.max(np.abs(np.gradient(tr.tau, tr.t, axis=1)), axis=1),
        "acceleration": np.max(np.abs(tr.qdd), axis=1),
        # the cubic's jerk is constant per knot span: a central difference inside a span is it
        "jerk": np.max(np.abs(np.gradient(tr.qdd, tr.t, axis=1)), axis=1),
        "avg_torque": teq,
        "avg_speed": S1 / (tr.t[-1] - tr.t[0]) * RPM_PER_RAD_S,
    }


# How the difference from results.json is measured and allowed, per re-checked limit:
# (kind, tolerance, column unit); "abs" in the value's own unit (ratios in percentage points),
# "rel" relative to results.json's value.
_DIFF = {"torque": ("abs", 0.005, "pp"), "speed": ("abs", 0.005, "pp"),
         "rate": ("rel", 0.05, "%"), "acceleration": ("rel", 0.01, "%"),
         "jerk": ("rel", 0.01, "%"), "avg_torque": ("rel", 0.01, "%"),
         "avg_speed": ("rel", 0.01, "%"), "angle": ("abs", 0.1, "deg")}


def recheck_columns() -> list[dict]:
    """The re-check table's limit columns: every limit of the list the re-check computes."""
    return [{"key": lim.key, "header": f"Δ {lim.name} [{_DIFF[lim.key][2]}]"}
            for lim in JOINT_LIMITS if lim.key in _DIFF and lim.shown]


def _diff(key: str, mine: float, reported: float) -> tuple[str, bool]:
    kind, tol, unit = _DIFF[key]
    if kind == "rel":
        d = abs(mine / reported - 1.0) if reported else abs(mine)
        return fmt_pct(d, 2), d <= tol
    d = abs(mine - reported)
    return fmt_fixed(100 * d if unit == "pp" else d, 3), d <= tol


def recheck_case(case: dict, opt: Trajectory, init: Trajectory | None,
                 joints: list[dict]) -> dict:
    """Recompute AF (Eq. 10) and every limit's value from the CSVs, compare with results.json."""
    tol = RECHECK_TOL
    af = acceleration_factors(opt, joints)
    af0 = acceleration_factors(init, joints) if init is not None else None
    pk = limit_peaks(opt, joints)
    cols = recheck_columns()
    by_key = {lim.key: lim for lim in JOINT_LIMITS}
    rows, all_ok = [], True
    for j, jt in enumerate(joints):
        d_af = abs(af[j] / case["af_optimal"][j] - 1.0)
        d_af0 = abs(af0[j] / case["af_initial"][j] - 1.0) if af0 is not None else None
        ok = d_af <= tol["af_rel"] and (d_af0 is None or d_af0 <= tol["af_rel"])
        diffs = []
        for col in cols:
            reported = case.get(by_key[col["key"]].value_key)
            if reported is None:
                diffs.append(DASH)
                continue
            text, fine = _diff(col["key"], float(pk[col["key"]][j]), float(reported[j]))
            diffs.append(text)
            ok &= fine
        all_ok &= ok
        rows.append({"joint": wrap_name(jt["name"]), "af_reported": fmt_sci(case["af_optimal"][j]),
                     "af_csv": fmt_sci(af[j]), "d_af": fmt_pct(d_af, 3),
                     "d_af0": fmt_pct(d_af0, 3) if d_af0 is not None else DASH,
                     "diffs": diffs, "ok": ok})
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
            "columns": cols,
            "tolerances": f"AF {fmt_pct(tol['af_rel'], 0)} relative; " + ", ".join(
                f"{lim.name} {_tol_text(lim.key)}" for lim in JOINT_LIMITS
                if lim.key in _DIFF and lim.shown)}


def _tol_text(key: str) -> str:
    kind, tol, unit = _DIFF[key]
    if kind == "rel":
        return fmt_pct(tol, 0)
    return f"{100 * tol:g} percentage points" if unit == "pp" else f"{tol:g} {unit}"
