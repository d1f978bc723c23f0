"""The objectives of :mod:`motion.objective` solved with Drake's SNOPT or IPOPT.

Same problem as the SLSQP driver of :mod:`motion.solver` -- bounds, constraints, exact
gradients -- written as a ``pydrake.solvers.MathematicalProgram``: each cost and constraint is a
Python function that Drake calls with floats or with AutoDiffXd; for the latter the value and
our exact Jacobian are returned through the chain rule, so no derivative is approximated.
Used by ``benchmarks/bench_solvers.py`` to compare solvers on the shipped robots.
"""

from __future__ import annotations

import time

import numpy as np
from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue, InitializeAutoDiff
from pydrake.solvers import IpoptSolver, MathematicalProgram, SnoptSolver, SolverOptions

from .slsqp import SolveResult


def _cost(fun, jac):
    def f(z):
        if z.dtype != object:
            return fun(z)
        zv, dz = ExtractValue(z).ravel(), ExtractGradient(z)
        return AutoDiffXd(fun(zv), np.asarray(jac(zv)) @ dz)
    return f


def _constraint(fun, jac):
    def f(z):
        if z.dtype != object:
            return np.asarray(fun(z), dtype=float)
        zv, dz = ExtractValue(z).ravel(), ExtractGradient(z)
        return InitializeAutoDiff(np.asarray(fun(zv), float), np.asarray(jac(zv)) @ dz).ravel()
    return f


def _message(solver: str, result) -> str:
    """Drake's result code and the solver's own (SNOPT's INFO, IPOPT's status)."""
    d = result.get_solver_details()
    code = getattr(d, "info", None) if solver == "snopt" else getattr(d, "status", None)
    return f"{solver}: {result.get_solution_result().name} ({code})"


def solve_drake(objective, x0, solver: str = "snopt", *, maxiter: int = 500,
                tol: float = 1e-7, options: dict | None = None) -> SolveResult:
    """Minimise ``objective`` from ``x0`` with SNOPT or IPOPT; never raises on failure.
    ``options``: more solver options by name (e.g. IPOPT's ``max_wall_time``)."""
    z0 = objective.initial(x0)
    prog = MathematicalProgram()
    z = prog.NewContinuousVariables(z0.size, "z")
    b = np.array(objective.bounds(), dtype=float)
    prog.AddBoundingBoxConstraint(b[:, 0], b[:, 1], z)
    calls = [0]

    def counted(fun):
        def f(zz):
            calls[0] += 1
            return fun(zz)
        return f

    prog.AddCost(_cost(counted(objective.fun), objective.jac), z)
    for c in objective.constraints():
        m = np.asarray(c["fun"](z0)).size
        ub = np.zeros(m) if c["type"] == "eq" else np.full(m, np.inf)
        prog.AddConstraint(_constraint(c["fun"], c["jac"]), np.zeros(m), ub, z)
    opts = SolverOptions()
    if solver == "snopt":
        s = SnoptSolver()
        opts.SetOption(s.solver_id(), "Major iterations limit", maxiter)
        opts.SetOption(s.solver_id(), "Major optimality tolerance", tol)
        opts.SetOption(s.solver_id(), "Major feasibility tolerance", 1e-9)
    elif solver == "ipopt":
        s = IpoptSolver()
        opts.SetOption(s.solver_id(), "max_iter", maxiter)
        opts.SetOption(s.solver_id(), "tol", tol)
        opts.SetOption(s.solver_id(), "print_level", 0)
    else:
        raise ValueError(f"solver: {solver!r} is not 'snopt' or 'ipopt'")
    for key, value in (options or {}).items():
        opts.SetOption(s.solver_id(), key, value)
    t0 = time.perf_counter()
    result = s.Solve(prog, z0, opts)
    wall = time.perf_counter() - t0
    zs = result.GetSolution(z)
    return SolveResult(np.asarray(objective.x_of(zs)), bool(result.is_success()),
                       _message(solver, result), calls[0], calls[0], 0,
                       wall)
