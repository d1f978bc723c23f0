"""Imported first by the benchmark scripts, before numpy: the repository on ``sys.path`` and
altplan loaded, so that its process settings hold there as in the tool's own runs (one BLAS
thread, numpy and OpenBLAS held to one level: altplan/__init__.py, altplan/kernels.py)."""

import importlib
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

importlib.import_module("altplan")
