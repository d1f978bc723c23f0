"""The same numbers on every x86-64 machine: numpy's SIMD loops and OpenBLAS's kernels held to
one level (x86-64-v3: AVX2 and FMA) before numpy loads. Imports nothing that loads numpy.

Why: the solves are non-convex, so the last bits of their arithmetic decide which local optimum
they end in. numpy picks its loops (exp, log, sin, ...) and OpenBLAS its kernels by the CPU it
finds. Measured (2026-12-24): the paper study on an AMD EPYC with AVX-512 gave the 2 s shortest
mode at common AF 0.404 (116 042.3 h), and on an AMD EPYC without it (X86_V3, 2026-12-18) AF
0.3719 (126 118.2 h) at the same code and versions; on the AVX-512 machine with numpy held to
X86_V3 it gave 0.3719 after the same 1282 iterations and 126 118.2 h, every case the same as
there. OpenBLAS had chosen its Haswell kernels on both. The robustness benchmark's verdicts
flipped between the two machines in the same way (seed 29 case02 and case03).

Held only where the machine has every x86-64-v3 feature (numpy refuses a level the CPU lacks,
and an OpenBLAS kernel it lacks would be an illegal instruction), only if numpy is not loaded
yet, and never over a choice already made in the environment (``NPY_ENABLE_CPU_FEATURES`` or
``NPY_DISABLE_CPU_FEATURES``; ``OPENBLAS_CORETYPE``). Cost here: the AF and gradient
evaluations with numpy's AVX2 loops instead of its AVX-512 ones, about 10 % slower
(``load.evaluate`` with gradients, 300 calls on a UR5 at m = 17: 0.99-1.02 s against
0.85-0.94 s); the SLSQP core and the dynamics do not use them.
"""

from __future__ import annotations

import os
import platform
import sys

NUMPY_LEVEL = "X86_V3"
OPENBLAS_CORE = "Haswell"
# Linux's /proc/cpuinfo names of what numpy checks for X86_V3 (and X86_V2 below it); LZCNT is
# "abm" there on both Intel and AMD
V3_FLAGS = frozenset({"avx", "avx2", "bmi1", "bmi2", "f16c", "fma", "abm", "movbe", "popcnt",
                      "sse4_1", "sse4_2", "ssse3", "cx16", "lahf_lm"})
NUMPY_CHOICES = ("NPY_ENABLE_CPU_FEATURES", "NPY_DISABLE_CPU_FEATURES")
CHOICES = NUMPY_CHOICES + ("OPENBLAS_CORETYPE",)


def cpu_flags(path: str = "/proc/cpuinfo") -> frozenset:
    """The CPU's feature flags (empty where the file is not there: not Linux)."""
    try:
        with open(path) as f:
            for line in f:
                if line.startswith("flags"):
                    return frozenset(line.split(":", 1)[1].split())
    except OSError:
        pass
    return frozenset()


def hold(environ=os.environ, flags: frozenset | None = None,
         loaded: bool | None = None) -> list[str]:
    """Hold numpy to :data:`NUMPY_LEVEL` and OpenBLAS to :data:`OPENBLAS_CORE` in ``environ``
    where that can take effect, each unless the environment already chose (this machine's sets
    ``OPENBLAS_CORETYPE=Haswell`` itself); returns the variables it set. ``flags``: the CPU's
    (default :func:`cpu_flags`); ``loaded``: whether numpy is loaded (default: in this process)."""
    loaded = "numpy" in sys.modules if loaded is None else loaded
    if platform.machine().lower() not in ("x86_64", "amd64") or loaded:
        return []
    if not V3_FLAGS <= (cpu_flags() if flags is None else flags):
        return []
    out = []
    if not any(k in environ for k in NUMPY_CHOICES):
        environ["NPY_ENABLE_CPU_FEATURES"] = NUMPY_LEVEL
        out.append("NPY_ENABLE_CPU_FEATURES")
    if "OPENBLAS_CORETYPE" not in environ:
        environ["OPENBLAS_CORETYPE"] = OPENBLAS_CORE
        out.append("OPENBLAS_CORETYPE")
    return out


def level() -> str:
    """numpy's SIMD level in this process: the highest dispatch target it uses."""
    try:
        from numpy._core import _multiarray_umath as um
    except ImportError:  # numpy < 2
        from numpy.core import _multiarray_umath as um
    try:
        found = [f for f in um.__cpu_dispatch__ if um.__cpu_features__.get(f)]
    except AttributeError:
        found = []
    return found[-1] if found else "baseline"


def describe() -> str:
    """numpy's SIMD level and OpenBLAS's kernels in this process, and whether they are the held
    ones (then the numbers are those of any other machine so held)."""
    simd, core = level(), os.environ.get("OPENBLAS_CORETYPE", "chosen by the CPU")
    held = simd == NUMPY_LEVEL and core == OPENBLAS_CORE
    return f"numpy {simd}, OpenBLAS {core}" + (" (held)" if held else " (not held)")


def check(run: str) -> None:
    """Raise :class:`KernelsDiffer` if this process (a worker) does not compute with the
    kernels of the run (``run``: the driver's :func:`describe`; empty: not known)."""
    mine = describe()
    if run and mine != run:
        raise KernelsDiffer(
            f"this worker computes with {mine}, the run with {run}: its numbers would not be "
            f"the run's; start the worker with NPY_ENABLE_CPU_FEATURES={NUMPY_LEVEL} "
            f"OPENBLAS_CORETYPE={OPENBLAS_CORE} in its environment (on an x86-64-v3 machine)")


class KernelsDiffer(RuntimeError):
    """A worker whose numpy or OpenBLAS kernels are not the run's."""
