"""Solvers on issue 15's failing vendor studies (issue 17): why SLSQP stops, and what does not.

Each of ``tests/studies/{ur5_4kg,ur10_10kg,panda_1p5kg,ur5_bare}_auto.yaml`` at its own t_f,
at m = 10, 17, 31 (the auto-m ladder), built as ``altplan.tasks._case`` builds it. Each
problem -- equalize from the uniform motion, shortest from the uniform motion and from that
method's equalize optimum (the tool's start) -- goes through the tool's own pipeline
(``Problem.optimize``: 10 ms grid, 1 ms correction rounds) with ``motion.slsqp.solve``
swapped for the method under test:

* ``slsqp``: as shipped;
* ``slsqp_scaled``: every constraint row divided by its Jacobian row norm at the start, the
  objective by its gradient norm (constant scales: the same problem, equilibrated);
* ``trust_constr``: SciPy's interior point with the exact Jacobians (BFGS Hessians);
* ``ipopt`` / ``snopt``: Drake's, same exact Jacobians (``motion.drake_solvers``);
* ``casadi``: IPOPT with exact Hessians, the problem written in CasADi
  (``benchmarks/casadi_nlp.py``; needs ``pip install casadi``);
* ``sqp``: an SQP with a sparse elastic QP subproblem (``benchmarks/sqp_piqp.py``; needs
  ``pip install piqp``).

found = feasible at 1 ms and T_accel CV <= ``CV_TARGET`` (``motion.solver``). Every case has a
wall budget (``--budget-s``, shared by its correction rounds). One JSON line per run:

    PYTHONPATH=. python benchmarks/bench_failing_solvers.py --out runs.jsonl [--m 10,17]
    PYTHONPATH=. python benchmarks/bench_failing_solvers.py --table runs.jsonl
    PYTHONPATH=. python benchmarks/bench_failing_solvers.py --diagnose ur5_4kg_auto --m 10
"""

from __future__ import annotations

import importlib

importlib.import_module("_first")  # first, before numpy: altplan's process settings

import argparse
import json
import logging
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from scipy.optimize import BFGS, minimize

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import motion.solver as ms  # noqa: E402
from altplan.tasks import _case  # noqa: E402
from altplan.study import load_study  # noqa: E402
from motion.clearance_grid import ClearanceGrid  # noqa: E402
from motion.drake_solvers import solve_drake  # noqa: E402
from motion.objective import Equalize, Shortest  # noqa: E402
from motion.slsqp import SolveResult  # noqa: E402
from motion.solver import CV_TARGET  # noqa: E402

STUDIES = ["ur5_4kg_auto", "ur10_10kg_auto", "panda_1p5kg_auto", "ur5_bare_auto"]
# the default set; ``casadi`` and ``sqp`` (CasADi and PIQP are no dependencies of the tool)
# only when asked for
METHODS = ("slsqp", "slsqp_scaled", "trust_constr", "ipopt", "snopt")
SLSQP = ms.solve  # the shipped driver, kept before any swap
MARGIN_M = ClearanceGrid.ACTIVE_MARGIN_M
MISS_FIX_M = 0.01  # "+fix": a larger 1 ms clearance deficit is not added to every pair


class Budget:
    """Wall-clock budget of one case, shared by every solve of its correction rounds."""

    deadline_s = float("inf")

    @classmethod
    def start(cls, seconds: float) -> None:
        cls.deadline_s = time.perf_counter() + seconds

    @classmethod
    def left_s(cls) -> float:
        return cls.deadline_s - time.perf_counter()


class _Stop(Exception):
    pass


def _out_of_time(objective, z0, t0, n, message="time budget spent") -> SolveResult:
    return SolveResult(np.asarray(objective.x_of(z0)), False, message, n, n, n,
                       time.perf_counter() - t0)


class Scaled:
    """``objective`` with each constraint row and the objective divided by constant norms
    taken at the start ``x0``; same minimisers, same bounds and variables."""

    def __init__(self, objective, x0):
        self.o, self.load = objective, objective.load
        self.ftol, self.equal_life = objective.ftol, objective.equal_life
        z0 = objective.initial(x0)
        self.f_scale = 1.0 / max(np.linalg.norm(objective.jac(z0)), 1e-8)
        self.cons = [self._scaled(c, z0) for c in objective.constraints()]

    @staticmethod
    def _scaled(c, z0):
        row = np.linalg.norm(np.atleast_2d(c["jac"](z0)), axis=1)
        d = 1.0 / np.maximum(row, 1e-6 * max(row.max(), 1e-12))
        return {"type": c["type"], "fun": lambda z, f=c["fun"]: d * f(z),
                "jac": lambda z, j=c["jac"]: d[:, None] * j(z)}

    def fun(self, z):
        return self.f_scale * self.o.fun(z)

    def jac(self, z):
        return self.f_scale * self.o.jac(z)

    def constraints(self):
        return self.cons

    def __getattr__(self, name):  # bounds, initial, x_of, done, ...
        return getattr(self.o, name)


def _slsqp(objective, x0, *, maxiter=500, ftol=None, scaled=False):
    """The shipped SLSQP driver, stopped when the case's budget is spent."""
    if Budget.left_s() <= 0:
        return _out_of_time(objective, objective.initial(x0), time.perf_counter(), 0)
    target = Scaled(objective, x0) if scaled else objective
    done = getattr(objective, "done", None)

    def timed(z):
        return Budget.left_s() <= 0 or (done is not None and done(z))

    target.done, target.done_message = timed, "time budget spent (or objective done)"
    r = SLSQP(target, x0, maxiter=maxiter, ftol=ftol)
    if r.message.startswith("time budget") and done is not None and done(objective.initial(r.x)):
        r.converged, r.message = True, objective.done_message
    elif r.message.startswith("time budget"):
        r.converged = False
    return r


def _trust_constr(objective, x0, *, maxiter=500, ftol=None):
    z0 = objective.initial(x0)
    t0, last = time.perf_counter(), [z0]
    if Budget.left_s() <= 0:
        return _out_of_time(objective, z0, t0, 0)
    b = np.array(objective.bounds(), float)
    from scipy.optimize import Bounds

    def stop(xk, state):
        last[0] = xk
        return Budget.left_s() <= 0

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(objective.fun, z0, jac=objective.jac, hess=BFGS(), method="trust-constr",
                       bounds=Bounds(b[:, 0], b[:, 1]), constraints=objective.constraints(),
                       callback=stop, options={"maxiter": 4 * maxiter, "gtol": 1e-8,
                                               "xtol": 1e-10, "verbose": 0})
    ok = res.status in (1, 2) and res.constr_violation < 1e-7
    msg = "time budget spent" if Budget.left_s() <= 0 else str(res.message)
    return SolveResult(np.asarray(objective.x_of(res.x)), bool(ok), msg, int(res.nit),
                       int(res.nfev), int(res.njev), time.perf_counter() - t0)


def _drake(name):
    def run(objective, x0, *, maxiter=500, ftol=None):
        left = Budget.left_s()
        if left <= 0:
            return _out_of_time(objective, objective.initial(x0), time.perf_counter(), 0)
        opts = ({"max_wall_time": float(left)} if name == "ipopt" else {"Time limit": float(left)})
        return solve_drake(objective, x0, name, maxiter=maxiter, options=opts)
    return run


def _optional(method: str, package: str, module: str, function: str, ftol_too: bool = False):
    """A method whose solver needs a package the tool does not depend on."""
    def run(objective, x0, *, maxiter=500, ftol=None):
        import importlib
        import importlib.util
        if importlib.util.find_spec(package) is None:
            print(f"--methods {method}: needs {package} (pip install {package})", file=sys.stderr)
            raise SystemExit(2)
        left = Budget.left_s()
        if left <= 0:
            return _out_of_time(objective, objective.initial(x0), time.perf_counter(), 0)
        kw = dict(ftol=ftol) if ftol_too else {}
        return getattr(importlib.import_module(module), function)(
            objective, x0, maxiter=maxiter, wall_s=left, **kw)
    return run


# IPOPT with exact Hessians (benchmarks/casadi_nlp.py; clearance rows uncurved); Sl1QP with
# PIQP subproblems (benchmarks/sqp_piqp.py)
_casadi = _optional("casadi", "casadi", "casadi_nlp", "solve_casadi")
_sqp = _optional("sqp", "piqp", "sqp_piqp", "solve_sqp", ftol_too=True)


SOLVE = {"casadi": _casadi, "sqp": _sqp, "slsqp": _slsqp, "slsqp_scaled": lambda o, x, **k: _slsqp(o, x, scaled=True, **k),
         "trust_constr": _trust_constr, "ipopt": _drake("ipopt"), "snopt": _drake("snopt")}


ROUNDS: list[str] = []  # each solve of the current case: message, iterations, wall
CAPTURED: list = []  # (objective, x0, result) of each solve, for the diagnosis


def _logged(solve):
    def run(objective, x0, **kw):
        r = solve(objective, x0, **kw)
        ROUNDS.append(f"{r.message[:40]} ({r.iterations} it, {r.wall_s:.1f} s)")
        CAPTURED.append((objective, np.asarray(x0, float), r))
        return r
    return run


def run_case(p, motion, cls, x0, method: str, budget_s: float, maxiter: int):
    """One problem through ``Problem.optimize`` with the method's solve swapped in; a
    ``+all`` method constrains every checked collision pair, not only those within
    ``ClearanceGrid.ACTIVE_MARGIN_M`` of the clearance at the start; a ``+fix`` method adds a 1 ms
    clearance deficit to every pair's clearance only up to ``MISS_FIX_M``."""
    base, _, pairs = method.partition("+")
    ROUNDS.clear()
    CAPTURED.clear()
    ms.solve = _logged(SOLVE[base])
    ClearanceGrid.ACTIVE_MARGIN_M = np.inf if pairs == "all" else MARGIN_M
    ms.CLEARANCE_MISS_MAX_M = MISS_FIX_M if pairs == "fix" else np.inf
    Budget.start(budget_s)
    t0 = time.perf_counter()
    try:
        c = p.optimize(motion, [cls], x0=x0, verify_drake=False, maxiter=maxiter)
    finally:
        ms.solve, ClearanceGrid.ACTIVE_MARGIN_M = SLSQP, MARGIN_M
        ms.CLEARANCE_MISS_MAX_M = np.inf
    return c, time.perf_counter() - t0


def row_of(study, m, problem, start, method, c, wall_s) -> dict:
    v = c.verification
    af = np.asarray(v.af)
    return dict(study=study, m=m, problem=problem, start=start, method=method,
                found=bool(c.feasible and c.t_accel_cv <= CV_TARGET), feasible=bool(c.feasible),
                cv_pct=100 * c.t_accel_cv, af_mean=float(af.mean()),
                level_per_h=float(np.min(af / c.T_n_h)), converged=bool(c.solve.converged),
                message=c.solve.message[:70], iterations=int(c.solve.iterations),
                nfev=int(c.solve.nfev), rounds=int(c.rounds), wall_s=round(wall_s, 2),
                violations=v.violations[:2], solves=list(ROUNDS), x=np.asarray(c.x).tolist())


def bench(a) -> None:
    logging.getLogger("drake").setLevel(logging.ERROR)
    done = _done_keys(a.out)
    for m in map(int, a.m.split(",")):  # m outermost: a cut run has every study at low m
        for name in a.studies.split(","):
            path = ROOT / "tests" / "studies" / f"{name}.yaml"
            t_f = load_study(path).motion.cycle_times_s[0]
            _, p, mo = _case(str(path), t_f, m)
            for method in a.methods.split(","):
                _one_method(a, name, m, p, mo, method, done)


def _one_method(a, name, m, p, mo, method, done) -> None:
    x_uniform = mo.initial_x()
    eq = None
    plan = [("equalize", Equalize, "uniform"), ("shortest", Shortest, "uniform"),
            ("shortest", Shortest, "equalize optimum")]
    for problem, cls, start in plan:
        key = (name, m, problem, start, method)
        if key in done:
            eq = done[key] if problem == "equalize" else eq
            continue
        x0 = x_uniform if start == "uniform" else (None if eq is None else np.asarray(eq["x"]))
        if x0 is None or (start != "uniform" and not eq["found"]):
            continue  # the tool's start: only from a found equalize mode
        c, wall = run_case(p, mo, cls, x0, method, a.budget_s, a.maxiter)
        row = row_of(name, m, problem, start, method, c, wall)
        eq = row if problem == "equalize" else eq
        _append(a.out, row)
        print(_line(row), flush=True)


def _done_keys(path) -> dict:
    out = {}
    if path and Path(path).exists():
        for s in Path(path).read_text().splitlines():
            r = json.loads(s)
            out.setdefault((r["study"], r["m"], r["problem"], r["start"], r["method"]), r)
    return out


def _append(path, row) -> None:
    if path:
        with open(path, "a") as f:
            f.write(json.dumps(row) + "\n")


def _line(r) -> str:
    return (f"| {r['study']} | {r['m']} | {r['problem']} from {r['start']} | {r['method']} | "
            f"{'**found**' if r['found'] else 'no'} | {'y' if r['feasible'] else 'N'} | "
            f"{r['cv_pct']:.3g} | {r['af_mean']:.4g} | {r['iterations']}/{r['nfev']} | "
            f"{r['rounds']} | {r['wall_s']:.1f} | {r['message'][:48]} |")


def _cell(r) -> str:
    state = "**found**" if r["found"] else ("feas." if r["feasible"] else "no")
    af = f" AF {r['af_mean']:.3g}," if r["found"] else ""
    return f"{state}{af} CV {r['cv_pct']:.2g} %, {r['wall_s']:.0f} s"


def table(path) -> None:
    """Per problem, one column per method: found (AF), T_accel CV at 1 ms, wall; then totals
    and how each method's last solve ended."""
    rows = list(_done_keys(path).values())  # one per run (a resumed file may repeat one)
    methods = list(dict.fromkeys(r["method"] for r in rows))
    keys = list(dict.fromkeys((r["study"], r["m"], r["problem"], r["start"]) for r in rows))
    print("| study | m | problem | " + " | ".join(methods) + " |")
    print("|---|---:|---|" + "---|" * len(methods))
    by = {(r["study"], r["m"], r["problem"], r["start"], r["method"]): r for r in rows}
    for k in keys:
        cells = [_cell(by[k + (m,)]) if k + (m,) in by else "-" for m in methods]
        print(f"| {k[0].replace('_auto', '')} | {k[1]} | {k[2]} from {k[3]} | "
              + " | ".join(cells) + " |")
    print("\n| method | found | runs | wall s, all runs | last solve's stop (count) |")
    print("|---|---:|---:|---:|---|")
    for meth in methods:
        rs = [r for r in rows if r["method"] == meth]
        stops = {}
        for r in rs:
            msg = (r["solves"][-1] if r.get("solves") else r["message"]).split(" (")[0][:34]
            stops[msg] = stops.get(msg, 0) + 1
        print(f"| {meth} | {sum(r['found'] for r in rs)} | {len(rs)} | "
              f"{sum(r['wall_s'] for r in rs):.0f} | "
              + "; ".join(f"{k} ({v})" for k, v in sorted(stops.items(), key=lambda kv: -kv[1]))
              + " |")


# ---- diagnosis: why SLSQP stops ------------------------------------------------------------

def _groups(objective):
    names = ["level (log a_i - s)", "speed (linear)", "torque rate", "averages", "clearance",
             "torque peaks (Shortest)"]
    cons = objective.constraints()
    has = [True, True, objective.rate_limit is not None,
           objective.avg_torque_limit is not None or objective.avg_speed_limit is not None,
           objective.clearance is not None, isinstance(objective, Shortest)]
    kept = [n for n, h in zip(names, has) if h]
    if objective.avg_torque_limit is not None and objective.avg_speed_limit is not None:
        kept.insert(kept.index("averages") + 1, "averages (speed)")
    return list(zip(kept, cons))


def describe(objective, z, label: str) -> None:
    """AF magnitudes, per-group Jacobian row norms, active set and its conditioning at z."""
    e = objective.load.evaluate(objective.x_of(z), grad=True)
    print(f"\n{label}: AF per joint {np.array2string(e.af, precision=3)}; "
          f"spread max/min {e.af.max() / e.af.min():.3g}; objective {objective.fun(z):.4g}, "
          f"|grad f| {np.linalg.norm(objective.jac(z)):.3g}")
    active = []
    for name, c in _groups(objective):
        f, J = np.atleast_1d(c["fun"](z)), np.atleast_2d(c["jac"](z))
        rn = np.linalg.norm(J, axis=1)
        act = np.ones(f.size, bool) if c["type"] == "eq" else f < 1e-6 * max(1, np.abs(f).max())
        viol = -f.min() if c["type"] == "ineq" else np.abs(f).max()
        bad = f < -1e-9 if c["type"] == "ineq" else np.abs(f) > 1e-9
        stuck = int(np.sum(bad & (rn < 1e-12)))  # violated with a zero gradient: no step helps
        print(f"  {name:<24} rows {f.size:4d}  |row| {rn.min():9.3g} .. {rn.max():9.3g}  "
              f"active {act.sum():3d}  violated {bad.sum():3d} (zero-gradient {stuck})  "
              f"worst violation {max(viol, 0):.3g}")
        active.append(J[act])
    A = np.vstack(active)
    A = A[np.linalg.norm(A, axis=1) > 1e-12]
    s = np.linalg.svd(A, compute_uv=False)
    rows = np.linalg.norm(A, axis=1)
    s_eq = np.linalg.svd(A / rows[:, None], compute_uv=False)
    print(f"  active rows {A.shape[0]} of {A.shape[1]} variables; cond {s[0] / s[-1]:.3g}, "
          f"after row equilibration {s_eq[0] / s_eq[-1]:.3g}; |row| {rows.min():.3g} .. "
          f"{rows.max():.3g}")


def diagnose(a) -> None:
    """Each solve of the tool's pipeline (correction rounds) at its start and where it stopped."""
    name = a.diagnose
    path = ROOT / "tests" / "studies" / f"{name}.yaml"
    t_f = load_study(path).motion.cycle_times_s[0]
    for m in map(int, a.m.split(",")):
        _, p, mo = _case(str(path), t_f, m)
        print(f"\n==== {name}, t_f = {t_f} s, m = {m}; T_n {np.array2string(p.T_n_h, precision=4)}")
        for cls in (Equalize, Shortest):
            c, wall = run_case(p, mo, cls, mo.initial_x(), a.methods.split(",")[0], a.budget_s,
                               a.maxiter)
            print(f"\n--- {cls.name}: {'found' if c.feasible and c.t_accel_cv <= CV_TARGET else 'not found'}"
                  f", {wall:.1f} s; 1 ms violations {c.verification.violations[:2]}")
            for k, (o, x0, r) in enumerate(list(CAPTURED)):
                grid = o.clearance
                need = "-" if grid is None else f"{1000 * grid.required_m:.1f} mm"
                describe(o, o.initial(x0), f"solve {k + 1} start (clearance asked {need})")
                npairs = "-" if grid is None or grid.active is None else grid.active.size
                print(f"  -> {r.message} after {r.iterations} it, {r.wall_s:.1f} s; "
                      f"pairs constrained {npairs}")
                describe(o, o.initial(r.x), f"solve {k + 1} stop")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--studies", default=",".join(STUDIES))
    ap.add_argument("--m", default="10,17,31")
    ap.add_argument("--methods", default=",".join(METHODS))
    ap.add_argument("--budget-s", type=float, default=120.0)
    ap.add_argument("--maxiter", type=int, default=500)
    ap.add_argument("--out", help="JSON lines, one per run (resumed: runs in it are skipped)")
    ap.add_argument("--table", help="print the Markdown table of a JSON-lines file")
    ap.add_argument("--diagnose", help="a study: SLSQP's stop point, scaled and conditioned")
    a = ap.parse_args()
    if a.table:
        table(a.table)
    elif a.diagnose:
        diagnose(a)
    else:
        bench(a)


if __name__ == "__main__":
    main()
