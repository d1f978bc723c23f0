"""Stopping a run and resuming it (issue 9): SIGTERM ends every worker, leaves no OUTDIR and
keeps the finished solves; --resume refuses changed options and completes with the numbers of
an uninterrupted run (with another worker count, too)."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from altplan import kernels

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "studies" / "yoo2020.yaml"
ARGS = ["--objective", "shortest", "--cycle-times", "2,3", "--no-pdf"]


def _altplan(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "altplan.cli", *args], cwd=ROOT,
                            stderr=subprocess.PIPE, text=True, **kw)


def _children(pid: int) -> list[int]:
    out = []
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                if int((p / "stat").read_text().rsplit(")", 1)[1].split()[1]) == pid:
                    out.append(int(p.name))
            except (OSError, IndexError, ValueError):
                pass
    return out


def _alive(pid: int) -> bool:
    try:
        state = (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _numbers(out: Path) -> list:
    doc = json.loads((out / "results.json").read_text())
    return [(c["t_f_s"], c["objective"], c["af_optimal"], c["iterations"], c["test_hours"],
             c["equal_life"]) for c in doc["cases"]]


@pytest.mark.slow  # the paper robot's shortest at two cycle times, run three times
def test_sigterm_stops_every_worker_and_resume_completes(tmp_path):
    out = tmp_path / "out"
    run = _altplan("run", str(STUDY), "-o", str(out), *ARGS, "--jobs", "1")
    lines = []
    for line in run.stderr:  # wait until one solve is finished (and kept)
        lines.append(line)
        if line.startswith("[1/"):
            break
    workers = _children(run.pid)
    assert workers, "the run should have started a worker process"
    run.send_signal(signal.SIGTERM)
    rest = run.stderr.read()
    assert run.wait(timeout=5) == 128 + signal.SIGTERM
    deadline = time.time() + 5
    while any(_alive(p) for p in workers) and time.time() < deadline:
        time.sleep(0.1)
    assert not any(_alive(p) for p in workers), "a worker outlived the run"
    assert not out.exists()
    assert "--resume" in rest and rest.count("\n") == 1, rest
    partial = tmp_path / ".out.partial"
    assert len(list(partial.glob("*.pkl"))) == 1

    changed = subprocess.run([sys.executable, "-m", "altplan.cli", "run", str(STUDY), "-o",
                              str(out), "--objective", "shortest", "--cycle-times", "2,4",
                              "--no-pdf", "--resume"], cwd=ROOT, capture_output=True, text=True)
    assert changed.returncode == 2 and "cycle times changed" in changed.stderr, changed.stderr
    assert not out.exists() and partial.exists()
    if kernels.V3_FLAGS <= kernels.cpu_flags():  # numpy below X86_V3: other numbers
        env = {k: v for k, v in os.environ.items() if k not in kernels.CHOICES}
        other = subprocess.run([sys.executable, "-m", "altplan.cli", "run", str(STUDY), "-o",
                                str(out), *ARGS, "--jobs", "1", "--resume"], cwd=ROOT,
                               capture_output=True, text=True,
                               env=dict(env, NPY_DISABLE_CPU_FEATURES="X86_V3"))
        assert other.returncode == 2 and "kernels changed" in other.stderr, other.stderr
        assert not out.exists() and partial.exists()

    resumed = subprocess.run([sys.executable, "-m", "altplan.cli", "run", str(STUDY), "-o",
                              str(out), *ARGS, "--jobs", "1", "--resume"], cwd=ROOT,
                             capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert "(kept)" in resumed.stderr and not partial.exists()
    assert json.loads((out / "results.json").read_text())["provenance"]["solves_reused"] == 1

    ref = tmp_path / "ref"
    assert subprocess.run([sys.executable, "-m", "altplan.cli", "run", str(STUDY), "-o", str(ref),
                           *ARGS, "--jobs", "2"], cwd=ROOT, capture_output=True).returncode == 0
    assert _numbers(out) == _numbers(ref)
    for f in sorted((ref / "trajectories").iterdir()):
        assert f.read_bytes() == (out / "trajectories" / f.name).read_bytes(), f.name


def test_the_resume_hint_is_the_command_as_typed_with_resume():
    """A stopped run prints the command that resumes it: the same program path (a user who
    typed .venv/bin/altplan gets .venv/bin/altplan), the same options, then --resume."""
    from altplan.runner import resume_command
    typed = [".venv/bin/altplan", "run", "my study.yaml", "-o", "out", "--jobs", "2"]
    assert resume_command(typed) == ".venv/bin/altplan run 'my study.yaml' -o out --jobs 2 --resume"
    assert resume_command(typed + ["--resume"]).count("--resume") == 1
