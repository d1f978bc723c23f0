"""Report part: the work cell and the clearance of each case (issue 10)."""

from __future__ import annotations

from .fmt import DASH, NBSP, fmt_fixed, fmt_g


def _mm(x) -> str:
    return DASH if x is None else fmt_fixed(1000 * float(x), 1) + NBSP + "mm"


def workcell_rows(inp: dict) -> list[tuple[str, str]]:
    """Key-value rows: what the clearance check covers, or plainly that there is none."""
    w = inp.get("workcell")
    if not w:
        return [("Clearance check", "not recorded in results.json (run with altplan ≥ 0.9)")]
    if not w.get("checked"):
        return [("Clearance check", "NOT CHECKED: " + str(w.get("why") or ""))]
    shape = w.get("payload_shape")
    rows = [
        ("Clearance required (every checked pair, every 1 ms sample)", _mm(w["clearance_m"])),
        ("Floor (mounting plane) in the base frame", f"z = {fmt_g(w['floor_z_m'])}{NBSP}m"),
        ("Payload collision shape", DASH if not shape else
         ("box " + " × ".join(fmt_g(v) for v in shape["box_m"]) + NBSP + "m" if "box_m" in shape
          else f"sphere r = {fmt_g(shape['sphere_m'])}{NBSP}m")),
        ("Keep-out boxes", "; ".join(
            f"{b['name']}: centre ({', '.join(fmt_g(v) for v in b['center_m'])}) m, size "
            f"{' × '.join(fmt_g(v) for v in b['size_m'])} m, rpy "
            f"({', '.join(fmt_g(v) for v in b['rpy_deg'])}) deg" for b in w["boxes"]) or "none"),
        ("Pairs checked", f"{w['pairs_checked']} (robot links, payload, floor, boxes; links on "
                          "adjacent joints and on the same body are not checked)"),
        ("Pairs skipped", f"{len(w['ignored'])} named by "
         + (f"the SRDF {w['srdf']}" if w.get("srdf") else "no SRDF")
         + (" and workcell.ignore_pairs" if any("study" in i["why"] for i in w["ignored"])
            else "")),
        ("Collision geometry", "the URDF's <collision> elements, meshes as their convex hulls "
                               "(enclosing the mesh), signed distances by Coal"),
    ]
    return rows


def clearance_row(c: dict) -> dict | None:
    """The smallest clearance of a case's motion at 1 ms, or None where none was checked."""
    need = c.get("clearance_required_m")
    if need is None:
        return None
    got = float(c["min_clearance_m"])
    state = "viol" if got < need - 1e-6 else "active" if got < need + 1e-3 else ""
    text = (f"{_mm(got)} between {c['clearance_pair']} at t = {fmt_g(c['clearance_t_s'])}{NBSP}s "
            f"(required {_mm(need)}, {c.get('clearance_pairs_checked', DASH)} pairs checked)")
    by_class = c.get("clearance_by_class")
    if by_class:  # the smallest of each class of pair: robot-floor alone is often the base
        text += "; smallest per class: " + "; ".join(
            f"{k['class'].replace('-', '–')} {_mm(k['min_m'])} ({k['pair']}, t = "
            f"{fmt_g(k['t_s'])}{NBSP}s)" for k in by_class)
    return {"text": text, "state": state,
            "status": {"viol": "VIOLATED: clearance", "active": "active: clearance"}.get(state, "OK")}
