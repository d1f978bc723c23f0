"""numpy's SIMD loops and OpenBLAS's kernels held to x86-64-v3 (altplan/kernels.py): the paper
study gave 0.404 on an AVX-512 machine and 0.3719 without AVX-512, and 0.3719 on the AVX-512
machine once numpy was held to X86_V3."""

import json
import os
import platform
import subprocess
import sys

import pytest

from altplan import kernels

PROBE = """
import json, os
import altplan  # noqa: F401
from altplan import document
print(json.dumps({"cpu": document.cpu(), "kernels": document.kernels(),
                  "env": {k: os.environ.get(k) for k in %r}}))
""" % (kernels.CHOICES,)

V3 = kernels.V3_FLAGS <= kernels.cpu_flags() and platform.machine().lower() in ("x86_64",
                                                                                 "amd64")


def _probe(**env) -> dict:
    clean = {k: v for k, v in os.environ.items() if k not in kernels.CHOICES}
    proc = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                          env=dict(clean, **env), check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(not V3, reason="not an x86-64-v3 machine: nothing is held")
def test_a_process_that_imports_altplan_first_computes_with_the_held_kernels():
    out = _probe()
    assert out["cpu"].split()[-1] == kernels.NUMPY_LEVEL
    assert out["env"]["OPENBLAS_CORETYPE"] == kernels.OPENBLAS_CORE
    assert out["kernels"] == "numpy X86_V3, OpenBLAS Haswell (held)"


@pytest.mark.skipif(not V3, reason="not an x86-64-v3 machine: nothing is held")
def test_a_choice_made_in_the_environment_is_kept():
    out = _probe(NPY_DISABLE_CPU_FEATURES="X86_V3", OPENBLAS_CORETYPE="Sandybridge")
    assert out["env"]["NPY_ENABLE_CPU_FEATURES"] is None
    assert out["cpu"].split()[-1] != kernels.NUMPY_LEVEL
    assert out["kernels"].endswith("OpenBLAS Sandybridge (not held)")


def test_nothing_is_held_without_every_v3_feature_or_once_numpy_is_loaded():
    env = {}
    assert kernels.hold(env, flags=kernels.V3_FLAGS - {"avx2"}, loaded=False) == []
    assert kernels.hold(env, flags=kernels.V3_FLAGS, loaded=True) == [] and env == {}
    if platform.machine().lower() in ("x86_64", "amd64"):
        assert kernels.hold(env, flags=kernels.V3_FLAGS, loaded=False) == [
            "NPY_ENABLE_CPU_FEATURES", "OPENBLAS_CORETYPE"]
        assert env == {"NPY_ENABLE_CPU_FEATURES": "X86_V3", "OPENBLAS_CORETYPE": "Haswell"}


def test_cpu_flags_of_a_machine_without_the_file_are_none(tmp_path):
    assert kernels.cpu_flags(str(tmp_path / "missing")) == frozenset()
    (tmp_path / "cpuinfo").write_text("processor\t: 0\nflags\t\t: fpu avx2 fma\n")
    assert kernels.cpu_flags(str(tmp_path / "cpuinfo")) == frozenset({"fpu", "avx2", "fma"})


def test_a_worker_computing_with_other_kernels_refuses_the_runs_task():
    kernels.check(kernels.describe())  # the run's own
    kernels.check("")  # not known (a bundle of before): nothing to compare
    other = "numpy AVX512_ICL, OpenBLAS SkylakeX (not held)"
    with pytest.raises(kernels.KernelsDiffer, match="NPY_ENABLE_CPU_FEATURES=X86_V3"):
        kernels.check(other)


def test_the_bundle_carries_the_drivers_kernels_and_its_worker_checks_them(tmp_path):
    from dataclasses import replace

    from altplan.bundle import bundle_of, materialise
    from altplan.study import load_study
    from conftest import ROOT

    path = ROOT / "studies" / "yoo2020.yaml"
    b = bundle_of(load_study(path), path)
    assert b.kernels == kernels.describe()
    assert materialise(b).is_file()
    with pytest.raises(kernels.KernelsDiffer):
        materialise(replace(b, kernels="numpy baseline, OpenBLAS Prescott (not held)"))
