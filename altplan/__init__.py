"""altplan: accelerated life test plans for robot drive trains (after Yoo et al., 2020)."""

import os

# One BLAS thread per process. altplan runs its cases in processes, one per core (--jobs, the
# robustness benchmark's cases side by side, pytest-xdist), and OpenBLAS starts a thread per
# core in each of them, so two busy processes on two cores contend for them. Measured
# (2026-12-24, 2 cores; robustness seed 25 case10, UR5, one m = 31 Shortest solve with its AFs
# at 1 ms, 222-231 iterations): alone 18.9 s with OpenBLAS's threads, 19.3 s with one; two such
# solves side by side 40.2-40.8 s each with its threads, 19.1-19.8 s with one (the 1 ms AF
# gradient's products, 147 ms a call instead of 4). OpenBLAS reads this when numpy loads it, so
# it holds where altplan is imported before numpy (the CLI, its worker processes, the tests'
# conftest); a value already set is kept.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

# numpy's SIMD loops and OpenBLAS's kernels at one level on every x86-64 machine, as the thread
# count, before numpy loads: the same numbers anywhere (altplan/kernels.py says why)
from . import kernels as _kernels  # noqa: E402

_kernels.hold()

__version__ = "0.1.0"
