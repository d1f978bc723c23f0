"""Report part: the figures (matplotlib, fixed layouts, SVG with ids unique in the page)."""

from __future__ import annotations

import io
import math
import re
from typing import Any

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from .fmt import RPM_PER_RAD_S, _bad  # noqa: E402
from .load import ReportError, Trajectory  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from .status import equal_life  # noqa: E402


_SAFE_LABEL = re.compile(r"^[A-Za-z0-9 _.\-]{1,30}$")
_RC = {
    "font.family": "DejaVu Sans", "font.size": 8, "axes.titlesize": 8, "axes.labelsize": 8,
    "xtick.labelsize": 7, "ytick.labelsize": 7, "legend.fontsize": 7, "axes.grid": True,
    "grid.color": "#d9d9d9", "grid.linewidth": 0.5, "lines.linewidth": 1.1,
    "axes.edgecolor": "#555555", "axes.linewidth": 0.6, "svg.fonttype": "none",
    "axes.formatter.use_mathtext": False, "axes.titleweight": "bold",
}
C_OPT, C_INIT, C_LIM, C_MARGIN = "#1f4e9a", "#7f7f7f", "#c0392b", "#e08a00"
OBJ_STYLE = [("#1f4e9a", "o"), ("#2a8c5a", "s"), ("#7b3fa0", "^"), ("#8c6d1f", "v")]
# joint colours: no red, which marks violations in this report
JOINT_COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#17becf", "#7f7f7f"]
FIG_W = 6.7  # inches; A4 text width is 178 mm


def _safe_label(s: Any, fallback: str) -> str:
    """Only plain short labels from the study reach matplotlib (no mathtext, no markup)."""
    s = str(s)
    return s if _SAFE_LABEL.match(s) else fallback


def _svg(fig: Figure, key: str) -> str:
    """Figure -> standalone <svg> string with ids prefixed by ``key`` (unique in the page)."""
    buf = io.StringIO()
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": key}):
        fig.savefig(buf, format="svg", metadata={"Date": None})
    s = buf.getvalue()
    s = s[s.index("<svg"):]
    ids = set(re.findall(r'\bid="([^"]+)"', s))

    def pref(m: re.Match) -> str:
        return m.group(1) + (f"{key}-{m.group(2)}" if m.group(2) in ids else m.group(2))

    s = re.sub(r'(\bid="|href="#|url\(#)([^")]+)', pref, s)
    if "<script" in s.lower() or "<foreignobject" in s.lower():  # pragma: no cover
        raise ReportError("refusing to embed an SVG figure with active content")
    return s


def _new_fig(h: float, ncols: int = 1, nrows: int = 1, *, margins=(0.7, 0.12, 0.3, 0.5),
             wspace: float = 0.35, hspace: float = 0.5) -> tuple[Figure, Any]:
    """Fixed layout (margins left, right, top, bottom in inches): a layout engine would cost
    ~0.3 s per figure, and these figures have a fixed, known structure."""
    left, right, top, bottom = margins
    with matplotlib.rc_context(_RC):
        fig = Figure(figsize=(FIG_W, h))
        fig.subplots_adjust(left=left / FIG_W, right=1 - right / FIG_W, top=1 - top / h,
                            bottom=bottom / h, wspace=wspace, hspace=hspace)
        axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes


def _status_of(c: dict) -> str:
    if not c["feasible"]:
        return "infeasible"
    if equal_life(c) != "found":
        return "notconverged"
    return "ok"


def fig_tradeoff(cases: list[dict], rec_index: int | None) -> str:
    with matplotlib.rc_context(_RC):
        fig, axes = _new_fig(2.8, ncols=2, margins=(0.75, 0.12, 0.25, 0.8), wspace=0.3)
        ax_af, ax_h = axes[0]
        objectives = list(dict.fromkeys(c["objective"] for c in cases))
        hmax = max((float(c["test_hours"]) for c in cases if not _bad(c["test_hours"])),
                   default=1.0)
        scale, unit = (1e6, "10$^6$ h") if hmax >= 1e6 else (1e3, "10$^3$ h") if hmax >= 1e4 \
            else (1.0, "h")
        handles = []
        for (obj, m, start), color, marker, label in _series(cases, objectives):
            cs = sorted((c for c in cases if (c["objective"], c.get("control_points"),
                                              c.get("start", 0)) == (obj, m, start)),
                        key=lambda c: c["t_f_s"])
            tf = np.array([float(c["t_f_s"]) for c in cs])
            af = np.array([float(c["af_mean"]) for c in cs])
            hrs = np.array([float(c["test_hours"]) for c in cs]) / scale
            ok = np.array([_status_of(c) == "ok" for c in cs])
            for ax, y in ((ax_af, af), (ax_h, hrs)):
                ax.plot(tf, y, "-", color=color, lw=1.0, alpha=0.8)
                ax.plot(tf[ok], y[ok], marker, color=color, ms=5, ls="none")
            handles.append(Line2D([], [], color=color, marker=marker, ms=5, label=label))
        for c in cases:
            st = _status_of(c)
            if st == "ok":
                continue
            for ax, y in ((ax_af, float(c["af_mean"])), (ax_h, float(c["test_hours"]) / scale)):
                if st == "infeasible":
                    ax.plot(c["t_f_s"], y, "x", color=C_LIM, ms=8, mew=2, zorder=5)
                else:
                    ax.plot(c["t_f_s"], y, "D", mfc="white", mec=C_LIM, mew=1.5, ms=6, zorder=5)
        if rec_index is not None:
            c = cases[rec_index]
            for ax, y in ((ax_af, float(c["af_mean"])), (ax_h, float(c["test_hours"]) / scale)):
                ax.plot(c["t_f_s"], y, "*", mfc="none", mec="black", ms=15, mew=1.2, zorder=6)
        handles += [
            Line2D([], [], color=C_LIM, marker="x", ls="none", ms=7, mew=2, label="infeasible"),
            Line2D([], [], color=C_LIM, marker="D", mfc="white", ls="none", ms=5,
                   label="not equal-life"),
            Line2D([], [], color="black", marker="*", mfc="none", ls="none", ms=11,
                   label="recommended")]
        ax_af.set_yscale("log")
        good = [float(c["test_hours"]) for c in cases if not _bad(c["test_hours"])
                and float(c["test_hours"]) > 0]
        if good and max(good) > 20 * min(good):  # equalize's long tests hide shortest's
            ax_h.set_yscale("log")
        ax_af.set_xlabel("Cycle time $t_f$ [s]")
        ax_af.set_ylabel("Common acceleration factor $\\mu$ [–]")
        ax_af.set_title("(a) Mean AF of the optimal motion")
        ax_h.set_xlabel("Cycle time $t_f$ [s]")
        ax_h.set_ylabel(f"Total test time [{unit}]")
        ax_h.set_title("(b) Accelerated test time")
        ticks = sorted({float(c["t_f_s"]) for c in cases})
        # a search's unevenly spaced cycle times (2, 2.5, 3, 3.5, 4, 6 s): the default ticks
        even = len(ticks) < 2 or min(np.diff(ticks)) >= (ticks[-1] - ticks[0]) / 12
        for ax in (ax_af, ax_h):
            if len(ticks) <= 12 and even:
                ax.set_xticks(ticks)
        fig.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 0.0),
                   ncols=min(len(handles), 5), frameon=False)
        return _svg(fig, "fig-tradeoff")


def _series(cases: list[dict], objectives: list[str]):
    """One line per objective, control-point count m and start: colour by m when several,
    marker by objective; labels name only what varies."""
    keys = sorted({(c["objective"], c.get("control_points"), c.get("start", 0)) for c in cases},
                  key=lambda k: (objectives.index(k[0]), k[1] or 0, k[2]))
    ms = sorted({k[1] or 0 for k in keys})
    starts = sorted({k[2] for k in keys})
    several = len(ms) > 1 or len(starts) > 1
    for k, (obj, m, start) in enumerate(keys):
        oi = objectives.index(obj)
        if several:
            variant = (ms.index(m or 0) * len(starts) + starts.index(start))
            color = OBJ_STYLE[variant % len(OBJ_STYLE)][0]
            marker = OBJ_STYLE[oi % len(OBJ_STYLE)][1]
        else:
            color, marker = OBJ_STYLE[oi % len(OBJ_STYLE)]
        label = _safe_label(obj, f"objective {oi + 1}") + (
            f", m = {m}" if len(ms) > 1 else "") + (f", start {start}" if len(starts) > 1 else "")
        yield (obj, m, start), color, marker, label


def fig_convergence(case: dict) -> str | None:
    hist = case.get("history") or {}
    try:
        obj = np.asarray(hist.get("objective") or [], dtype=float)
        af = np.asarray(hist.get("af") or [], dtype=float)
    except (TypeError, ValueError) as e:
        raise ReportError(f"results.json: history of the recommended case is malformed "
                          f"(objective: list of floats, af: list of per-joint lists): {e}") from None
    if obj.size == 0 and af.size == 0:
        return None
    with matplotlib.rc_context(_RC):
        fig, axes = _new_fig(2.7, ncols=2, margins=(0.75, 0.12, 0.25, 0.45), wspace=0.35)
        a1, a2 = axes[0]
        if obj.size:
            a1.plot(np.arange(1, obj.size + 1), obj, "-o", color=C_OPT, ms=2.5)
            if np.all(obj > 0) and obj.max() / obj.min() > 100:
                a1.set_yscale("log")
        ylabel = ("Objective log $J$ = log(AM/GM of AF) [–]" if case["objective"] == "equalize"
                  else "Objective value [–]")
        a1.set_ylabel(ylabel)
        a1.set_xlabel("Iteration [–]")
        a1.set_title("(a) Objective function")
        if af.ndim == 2 and af.size:
            for j in range(af.shape[1]):
                a2.plot(np.arange(1, af.shape[0] + 1), af[:, j], "-", lw=1.0,
                        color=JOINT_COLORS[j % len(JOINT_COLORS)], label=f"Joint {j + 1}")
            a2.set_yscale("log")
            a2.legend(ncols=2, loc="lower right", frameon=True, framealpha=0.9)
        a2.set_xlabel("Iteration [–]")
        a2.set_ylabel("Acceleration factor AF [–]")
        a2.set_title("(b) Acceleration factor per joint")
        return _svg(fig, "fig-convergence")


def _decimate(t: np.ndarray, y: np.ndarray, max_points: int = 900):
    """Min/max-preserving decimation for plotting (keeps every peak of the 1 ms signal)."""
    n = t.size
    if n <= max_points:
        return t, y
    nb = max_points // 2
    edges = np.linspace(0, n, nb + 1).astype(int)
    idx = []
    for a, b in zip(edges[:-1], edges[1:]):
        seg = y[a:b]
        idx.extend(sorted({a + int(np.argmin(seg)), a + int(np.argmax(seg))}))
    idx = np.unique(np.concatenate([[0], idx, [n - 1]]))
    return t[idx], y[idx]


_QUANTITIES = {
    "angle": ("Joint angle", "q [deg]", lambda tr: np.rad2deg(tr.q)),
    "speed": ("Joint speed", "ω [rpm]", lambda tr: tr.qd * RPM_PER_RAD_S),
    "torque": ("Joint torque", "τ [N·m]", lambda tr: tr.tau),
}


def fig_motion(quantity: str, opt: Trajectory, init: Trajectory | None,
               joints: list[dict]) -> str:
    _, ylabel, get = _QUANTITIES[quantity]
    dof = len(joints)
    ncols = 3 if dof > 4 else dof
    nrows = math.ceil(dof / ncols)
    with matplotlib.rc_context(_RC):
        fig, axes = _new_fig(1.7 * nrows + 0.55, ncols=ncols, nrows=nrows,
                             margins=(0.62, 0.1, 0.5, 0.38), wspace=0.42, hspace=0.62)
        y_opt = get(opt)
        y_init = get(init) if init is not None else None
        any_margin = False
        for j, jt in enumerate(joints):
            ax = axes[j // ncols][j % ncols]
            if y_init is not None:
                ax.plot(*_decimate(init.t, y_init[j]), "--", color=C_INIT, lw=1.0)
            ax.plot(*_decimate(opt.t, y_opt[j]), "-", color=C_OPT, lw=1.2)
            if quantity == "angle":
                lims = [float(jt["q_min_deg"]), float(jt["q_max_deg"])]
            elif quantity == "speed":
                lims = [-float(jt["qd_max_rpm"]), float(jt["qd_max_rpm"])]
            else:
                tmax = float(jt["tau_max_Nm"])
                lims = [-tmax, tmax]
                m = float(jt.get("torque_margin") or 1.0)
                if m < 1.0:
                    any_margin = True
                    for v in (-m * tmax, m * tmax):
                        ax.axhline(v, color=C_MARGIN, ls=":", lw=1.1)
            for v in lims:
                ax.axhline(v, color=C_LIM, ls="-.", lw=0.9)
            ax.set_title(f"Joint {j + 1}", pad=3)
            ax.set_ylabel(ylabel)
            ax.set_xlabel("t [s]", labelpad=1)
            ax.set_xlim(opt.t[0], opt.t[-1])
            ax.margins(y=0.08)
        for k in range(dof, nrows * ncols):
            axes[k // ncols][k % ncols].set_visible(False)
        lim_label = {"angle": "limits $q_{min}$, $q_{max}$", "speed": "limits ±ω$_{max}$",
                     "torque": "limits ±$\\tau_{max}$"}[quantity]
        handles = [Line2D([], [], color=C_OPT, ls="-", lw=1.2, label="optimal (solid)")]
        if init is not None:
            handles.insert(0, Line2D([], [], color=C_INIT, ls="--", label="initial (dashed)"))
        handles.append(Line2D([], [], color=C_LIM, ls="-.", lw=0.9, label=lim_label))
        if any_margin:
            handles.append(Line2D([], [], color=C_MARGIN, ls=":", lw=1.1,
                                  label="±$\\tau_{max}$ × torque margin"))
        fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 1.0),
                   ncols=len(handles), frameon=False)
        return _svg(fig, f"fig-motion-{quantity}")


# ------------------------------------------------------------------------------ view model
