"""Report part: the inputs of the run (Sections 2.1-2.3) as tables of strings."""

from __future__ import annotations

import numpy as np
from markupsafe import Markup

from .clearance import workcell_rows
from .fmt import DASH, NBSP, fmt_g, fmt_pct, fmt_tf, wrap_name


def _vec(v, digits: int = 4) -> str:
    return "(" + ", ".join(fmt_g(x, digits) for x in v) + ")"


def _payload_rows(p: dict | None) -> list[tuple[str, str]]:
    """The payload the model contains: parent, placement, mass, CoM, inertia about the CoM."""
    if not p:
        return [("Payload", "none")]
    I = np.asarray(p["inertia_kgm2"], float)
    R = np.asarray(p["R"], float)
    rot = "identity" if np.allclose(R, np.eye(3)) else "R = " + ", ".join(_vec(r, 3) for r in R)
    return [("Payload mass", fmt_g(p["mass_kg"]) + NBSP + "kg"),
            ("Payload parent link", str(p["parent_link"])),
            ("Payload frame in the parent link", f"p = {_vec(p['p_m'])} m, {rot}"),
            ("Payload CoM (payload frame)", _vec(p["com_m"]) + NBSP + "m"),
            ("Payload inertia about its CoM", "Ixx, Iyy, Izz = " + _vec(np.diag(I))
             + ", Ixy, Ixz, Iyz = " + _vec((I[0, 1], I[0, 2], I[1, 2])) + NBSP + "kg·m²")]


def inputs_view(res: dict) -> dict:
    """Sections 2.1-2.3: robot and payload, the joints' table, reliability and motion."""
    inp = res["inputs"]
    joints = inp["joints"]

    def row(label, unit, key, f=fmt_g):
        return {"label": label, "unit": unit, "values": [f(jt.get(key)) for jt in joints]}

    M = Markup  # row labels are fixed text written here, never study input

    def limit(label, unit, key, source_key=None):
        """A limit with where it came from: the study, the robot file or the URDF."""
        src = source_key or key
        return {"label": label, "unit": unit, "values": [
            fmt_g(jt.get(key, jt.get(src))) + (f" ({jt['limit_sources'][src]})"
                                               if (jt.get("limit_sources") or {}).get(src) else "")
            for jt in joints]}

    def opt(v):
        return "none" if v is None else fmt_g(v)

    rows = [
        {"label": "Gearbox type", "unit": "", "values": [str(jt.get("gearbox") or DASH)
                                                         for jt in joints]},
        row(M("Rated torque τ<sub>rate</sub>"), "N·m", "tau_rate_Nm"),
        row(M("Rated speed ω<sub>rate</sub>"), "rpm", "speed_rate_rpm"),
        row(M("Bearing exponent α"), "–", "alpha"),
        row(M("Rated life B<sub>100p</sub>"), "h", "life_h"),
        row(M("Failure probability p"), "–", "life_p"),
        row(M("Weibull shape β"), "–", "weibull_beta"),
        *([row(M("Weibull shape range β<sub>lo</sub>–β<sub>hi</sub>"), "–", "weibull_beta_range",
               lambda v: "none" if not v else f"{fmt_g(v[0])}–{fmt_g(v[1])}")]
          if any(jt.get("weibull_beta_range") for jt in joints) else []),
        row("Gearbox start/stop (repeated peak) torque", "N·m", "peak_torque_Nm", opt),
        row("Gearbox momentary maximum (never in a cycle)", "N·m", "momentary_torque_Nm", opt),
        row("Gearbox limit for average torque", "N·m", "avg_torque_max_Nm", opt),
        row("Gearbox limit for average output speed", "rpm", "avg_speed_max_rpm", opt),
        {"label": "Source of the gearbox figures", "unit": "",
         "values": [str(jt.get("gearbox_source") or DASH) for jt in joints]},
        limit("Robot max. torque", "N·m", "tau_max_robot_Nm", "tau_max_Nm"),
        row(M("Torque cap τ<sub>max</sub> (min of robot and gearbox peak)"), "N·m", "tau_max_Nm"),
        row(M("Torque margin (allowed |τ|/τ<sub>max</sub>)"), "–", "torque_margin"),
        row(M("Max. torque rate |dτ/dt|"), "N·m/s", "torque_rate_max_Nm_s", opt),
        limit(M("Max. speed q̇<sub>max</sub>"), "rpm", "qd_max_rpm"),
        *([row(M("Speed margin (allowed |q̇|/q̇<sub>max</sub>)"), "–", "speed_margin")]
          if any(jt.get("speed_margin", 1.0) != 1.0 for jt in joints) else []),
        *([row(M("Robot's max. acceleration |q̈|"), "rad/s²", "qdd_max_rad_s2", opt),
           row(M("Robot's max. jerk |q⃛|"), "rad/s³", "qddd_max_rad_s3", opt)]
          if any(jt.get("qdd_max_rad_s2") or jt.get("qddd_max_rad_s3") for jt in joints)
          else []),
        *([{"label": "Source of the robot's own limits", "unit": "",
            "values": [str(jt.get("limits_source") or DASH) for jt in joints]}]
          if any(jt.get("limits_source") for jt in joints) else []),
        limit(M("Lower angle limit q<sub>min</sub>"), "deg", "q_min_deg"),
        limit(M("Upper angle limit q<sub>max</sub>"), "deg", "q_max_deg"),
        row(M("Start pose q(0)"), "deg", "start_deg"),
        row(M("End pose q(t<sub>f</sub>)"), "deg", "end_deg"),
    ]
    for r in rows:
        # a text row the same for every joint (a catalogue's or datasheet's name) is one cell
        # across the joints: six copies of a long source, one word per line, said nothing more
        r["same"] = (not r["unit"] and len(joints) > 1 and len(set(r["values"])) == 1
                     and r["values"][0] != DASH)
    robot = inp["robot"]
    rel = inp["reliability"]
    mot = inp.get("motion") or {}
    return {
        "robot": [
            ("Robot", str(robot.get("name") or DASH)),
            ("Model source", str(robot.get("source") or DASH)
             + (f": {robot['urdf']}" if robot.get("urdf") else "")),
            ("Robot file", str(robot.get("robot_file") or "inline in the study")),
            ("Degrees of freedom", fmt_g(robot.get("dof", len(joints)))),
            *_payload_rows(robot.get("payload")),
            ("Rated payload (maker)", DASH if robot.get("rated_payload_kg") is None else
             fmt_g(robot["rated_payload_kg"]) + NBSP + "kg" + (
                 f" ({robot['rated_payload_source']})" if robot.get("rated_payload_source")
                 else "")),
            ("Locked joints", ", ".join(f"{k} = {fmt_g(v)}" for k, v in
                                        (robot.get("locked_joints") or {}).items()) or "none"),
            ("Total moving mass (payload included)", DASH if robot.get("total_mass_kg") is None
             else fmt_g(robot["total_mass_kg"]) + NBSP + "kg"),
        ],
        "joint_names": [wrap_name(jt["name"]) for jt in joints],
        "joint_rows": rows,
        "reliability": [
            (Markup("Confidence level C<sub>L</sub>"), fmt_pct(rel["confidence"], 0)),
            ("Samples n (robots tested)", fmt_g(rel["samples"])),
            ("Failures allowed r (per joint, of n)", fmt_g(rel.get("failures_allowed", 0))),
            ("Weibull shape β the plan is sized at", _beta_text(joints, rel)),
            ("Hours already run without failure", ", ".join(
                f"{u['units']} × {fmt_g(u['hours'])}{NBSP}h" for u in rel.get("prior_units") or [])
             or "none"),
            ("Inspection interval", DASH if rel.get("inspection_every_h") is None
             else fmt_g(rel["inspection_every_h"]) + NBSP + "test hours"),
            ("Test start date", rel.get("start_date") or DASH),
            ("Test duty", fmt_g(rel["duty_h_per_day"]) + NBSP + "h/day"),
        ],
        "motion": [
            ("B-spline control points per joint m", _m_text(mot.get("control_points"),
                                                             res["cases"])),
            ("B-spline order k", fmt_g(mot.get("spline_order"))),
            ("Optimizer sampling step Δt", DASH if mot.get("dt_s") is None
             else fmt_g(1000 * float(mot["dt_s"])) + NBSP + "ms"),
            ("Verification sampling step", "1" + NBSP + "ms"),
            (Markup("Cycle times t<sub>f</sub>"), _cycle_times_text(mot)),
            ("Starts per case", fmt_g(mot.get("starts", 1))),
            ("Objectives", ", ".join(str(o) for o in mot.get("objectives") or [])),
        ],
        "workcell": workcell_rows(inp),
        "assumptions": [{"item": str(a.get("item", "")), "value": str(a.get("value", "")),
                         "source": str(a.get("source", ""))}
                        for a in inp.get("assumptions") or []]
        + [{"item": "Robot model", "value": note,
            "source": "the URDF as parsed by Drake; what the model leaves out"}
           for note in robot.get("model_notes") or []],
    }


def _beta_text(joints: list[dict], rel: dict) -> str:
    """"nominal (Table 2.1)", or the conservative end of each range as sized."""
    if not any(j.get("weibull_beta_range") for j in joints):
        return "nominal (Table 2.1)"
    sized = {fmt_g(j.get("beta_sized", j["weibull_beta"])) for j in joints}
    how = str(rel.get("size_at") or "conservative")
    return f"{how}: " + ", ".join(sorted(sized)) + " (ranges in Section 8)"


def _m_text(m, cases: list[dict]) -> str:
    """The study's m; ``0`` is ``auto`` (altplan.schema.AUTO): then the m the cases used."""
    if m not in ([0], 0):
        return _list_g(m)
    used = sorted({int(c["control_points"]) for c in cases if c.get("control_points")})
    return "auto (chosen per case" + (": m = " + ", ".join(map(str, used)) if used else "") + ")"


def _list_g(v) -> str:
    return ", ".join(fmt_g(x) for x in v) if isinstance(v, list) else fmt_g(v)


def _cycle_times_text(mot: dict) -> str:
    listed = ", ".join(fmt_tf(x) for x in mot.get("cycle_times_s") or []) + NBSP + "s"
    srch = mot.get("cycle_time_search")
    if not srch:
        return listed
    return (f"searched in {fmt_tf(srch['min_s'])}–{fmt_tf(srch['max_s'])}{NBSP}s to "
            f"{fmt_g(srch['resolution_s'])}{NBSP}s ({srch['method']}); evaluated: {listed}")
