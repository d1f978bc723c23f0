"""SLSQP's own time: SciPy's Fortran routine timed around each call (benchmarks only).

``with fortran_seconds() as t: ...`` patches ``scipy.optimize._slsqp_py.slsqp`` for the block;
``t[0]`` is then the seconds spent inside it.
"""

from __future__ import annotations

import importlib

importlib.import_module("_first")  # first, before numpy: altplan's process settings

import contextlib
import time

import scipy.optimize._slsqp_py as slsqp_py


@contextlib.contextmanager
def fortran_seconds():
    spent = [0.0]
    inner = slsqp_py.slsqp

    def timed(*args, **kw):
        t0 = time.perf_counter()
        try:
            return inner(*args, **kw)
        finally:
            spent[0] += time.perf_counter() - t0

    slsqp_py.slsqp = timed
    try:
        yield spent
    finally:
        slsqp_py.slsqp = inner
