"""One run per OUTDIR (altplan.lock): a second run into an OUTDIR being written is refused with
one line; the lock of a run that died, even by kill -9, is not in the way."""

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from altplan.lock import OutdirLock
from altplan.studyfile import StudyError

ROOT = Path(__file__).resolve().parents[1]
HOLD = """
import sys, time
from altplan.lock import OutdirLock
with OutdirLock(sys.argv[1]):
    print("held", flush=True)
    time.sleep(60)
"""


def _holder(outdir):
    proc = subprocess.Popen([sys.executable, "-c", HOLD, str(outdir)], cwd=ROOT,
                            stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "held"
    return proc


def test_a_second_run_is_refused_and_a_dead_holder_is_not_in_the_way(tmp_path):
    out = tmp_path / "out"
    proc = _holder(out)
    try:
        with pytest.raises(StudyError, match=r"-o/--outdir: .*out' is being written by altplan "
                                             rf"run \(pid {proc.pid} "):
            with OutdirLock(out):
                pass
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert (tmp_path / ".out.lock").exists()  # kill -9 left the file, not the lock
    with OutdirLock(out):
        pass
    assert not (tmp_path / ".out.lock").exists()  # a clean exit removes it


def test_altplan_run_into_a_busy_outdir_exits_2_with_one_line(tmp_path):
    out = tmp_path / "out"
    proc = _holder(out)
    try:
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "altplan.cli", "run",
                            str(ROOT / "tests" / "studies" / "planar2.yaml"), "-o", str(out),
                            "--no-pdf"], cwd=ROOT, capture_output=True, text=True)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "is being written by altplan run" in lines[0]
    assert not out.exists() and time.perf_counter() - t0 < 30
