"""The same run on a real Dask cluster (a `dask scheduler` and two `dask worker` processes
started here) gives the numbers and CSVs of a local run exactly; the test stops what it
started. The workers run in a folder without the study's files: each task carries them."""

import json
import os
import socket
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pytest

from altplan import kernels

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextmanager
def _cluster(tmp_path, env_extra=None, drop=()):
    """A scheduler and two workers; ``env_extra`` / ``drop``: the workers' environment changed."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    scratch = tmp_path / "workers-tmp"  # the workers' temp: what they leave is seen below
    scratch.mkdir()
    env = {**os.environ, "PYTHONWARNINGS": "ignore", "TMPDIR": str(scratch)}
    worker_env = {k: v for k, v in env.items() if k not in drop} | (env_extra or {})
    logs = open(tmp_path / "dask.log", "w")
    procs = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port",
                               str(port), "--no-dashboard"], stdout=logs, stderr=logs, env=env)]
    time.sleep(2)
    elsewhere = tmp_path / "worker-cwd"
    elsewhere.mkdir()
    for _ in range(2):
        procs.append(subprocess.Popen([str(BIN / "dask"), "worker", address, "--nworkers", "1",
                                       "--nthreads", "1", "--no-dashboard"], cwd=elsewhere,
                                      stdout=logs, stderr=logs, env=worker_env))
    from distributed import Client
    with Client(address, timeout=30) as c:
        c.wait_for_workers(2, timeout=60)
    try:
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()
        logs.close()
        assert all(p.poll() is not None for p in procs)
        # a worker its nanny ends runs no finaliser: its bundle copies must go with its folder
        assert not list(scratch.rglob("altplan-bundle-*")), sorted(scratch.rglob("*"))


@pytest.fixture
def cluster(tmp_path):
    with _cluster(tmp_path) as address:
        yield address


def _run(study, out, *extra):
    r = subprocess.run([sys.executable, "-m", "altplan.cli", "run", str(ROOT / "studies" / study),
                        "-o", str(out), "--objective", "equalize", "--no-pdf", *extra],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return json.loads((out / "results.json").read_text())


@pytest.mark.slow  # a real scheduler and two workers
@pytest.mark.parametrize("study, times", [("yoo2020.yaml", "2,3"), ("ur5_payload.yaml", "2")])
def test_a_dask_cluster_gives_the_local_numbers(study, times, cluster, tmp_path):
    local = _run(study, tmp_path / "local", "--cycle-times", times, "--jobs", "1")
    remote = _run(study, tmp_path / "dask", "--cycle-times", times, "--scheduler", cluster)
    for a, b in zip(local["cases"], remote["cases"]):
        for key in ("af_optimal", "iterations", "test_hours", "equal_life", "min_clearance_m"):
            assert a[key] == b[key], key
    for f in sorted((tmp_path / "local" / "trajectories").iterdir()):
        assert f.read_bytes() == (tmp_path / "dask" / "trajectories" / f.name).read_bytes()


@pytest.mark.slow  # a real scheduler and two workers
@pytest.mark.skipif(not kernels.V3_FLAGS <= kernels.cpu_flags(), reason="nothing held here")
def test_workers_computing_with_other_kernels_refuse_the_run_in_one_line(tmp_path):
    """Workers started without the held kernels (here: numpy below X86_V3) would give other
    numbers: the run stops at their first task, names the variables to set, writes nothing."""
    with _cluster(tmp_path, {"NPY_DISABLE_CPU_FEATURES": "X86_V3"}, kernels.CHOICES) as address:
        r = subprocess.run([sys.executable, "-m", "altplan.cli", "run",
                            str(ROOT / "studies" / "yoo2020.yaml"), "-o", str(tmp_path / "o"),
                            "--objective", "equalize", "--cycle-times", "2", "--no-pdf",
                            "--scheduler", address], cwd=ROOT, capture_output=True, text=True,
                           timeout=300)
    assert r.returncode != 0 and r.stderr.count("\n") == 1, r.stderr
    assert "NPY_ENABLE_CPU_FEATURES=X86_V3" in r.stderr and "nothing was written" in r.stderr
    assert not (tmp_path / "o").exists()


@pytest.mark.slow  # waits out the client's 10 s connect timeout: 12 s of the fast suite's 3 min
def test_an_unreachable_scheduler_is_one_line(tmp_path):
    r = subprocess.run([sys.executable, "-m", "altplan.cli", "run",
                        str(ROOT / "studies" / "yoo2020.yaml"), "-o", str(tmp_path / "o"),
                        "--objective", "equalize", "--cycle-times", "2", "--no-pdf",
                        "--scheduler", f"tcp://127.0.0.1:{_free_port()}"],
                       cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 3 and r.stderr.count("\n") == 1 and "--scheduler" in r.stderr, r.stderr
    assert not (tmp_path / "o").exists() and not list(tmp_path.glob(".o*"))


def test_scheduler_local_gives_the_local_numbers_on_the_two_link_arm(tmp_path):
    """The fast suite's Dask case: ``--scheduler local`` (an embedded LocalCluster) on the
    two-link arm gives the numbers and CSVs of the process pool, byte for byte."""
    study = ROOT / "tests" / "studies" / "planar2.yaml"

    def run(out, *extra):
        r = subprocess.run([sys.executable, "-m", "altplan.cli", "run", str(study), "-o",
                            str(out), "--no-pdf", "--jobs", "2", *extra], cwd=ROOT,
                           capture_output=True, text=True, env={**os.environ,
                                                                "PYTHONWARNINGS": "ignore"})
        assert r.returncode == 0, r.stderr
        return json.loads((out / "results.json").read_text())

    local, dask = run(tmp_path / "local"), run(tmp_path / "dask", "--scheduler", "local")
    for a, b in zip(local["cases"], dask["cases"]):
        assert a["af_optimal"] == b["af_optimal"] and a["equal_life"] == b["equal_life"]
    for f in sorted((tmp_path / "local" / "trajectories").iterdir()):
        assert f.read_bytes() == (tmp_path / "dask" / "trajectories" / f.name).read_bytes()
