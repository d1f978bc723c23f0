"""One BLAS thread per altplan process (altplan/__init__.py): cases run one process per core, and
OpenBLAS's own threads per core in each made two side-by-side solves 2.1x slower."""

import json
import os
import subprocess
import sys

# What a process that imports altplan first reports: the threads of every OpenBLAS it loaded
# (numpy's and SciPy's own copies), asked through their own get_num_threads.
PROBE = """
import ctypes
import json
import altplan  # noqa: F401
import numpy as np
import scipy.linalg  # noqa: F401  (SciPy's own OpenBLAS)
np.ones((64, 64)) @ np.ones((64, 64))
paths = sorted({l.split()[-1] for l in open('/proc/self/maps')
                if 'openblas' in l and l.rstrip().endswith('.so')})
out = []
for path in paths:
    lib = ctypes.CDLL(path)
    for n in ('scipy_openblas_get_num_threads64_', 'scipy_openblas_get_num_threads',
              'openblas_get_num_threads64_', 'openblas_get_num_threads'):
        if hasattr(lib, n):
            out.append(getattr(lib, n)())
            break
print(json.dumps(out))
"""


def _threads(env: dict) -> list[int]:
    proc = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                          env=env, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_one_blas_thread_per_process():
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    threads = _threads(env)
    assert threads and all(t == 1 for t in threads), threads


def test_a_thread_count_the_user_set_is_kept():
    threads = _threads(dict(os.environ, OPENBLAS_NUM_THREADS="2"))
    assert threads and all(t == 2 for t in threads), threads
