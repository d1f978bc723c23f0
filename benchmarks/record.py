"""How a benchmark's figures reach docs/benchmarks.md (``make bench``): each run's output is
appended under a heading stamped with the commit (``+changes`` if the tree differed from it),
the date and the machine's core count, so that every figure there says where it came from.

    with recorded(args.out, "Solvers on the shipped robots"):
        ...  # everything printed here is also appended to args.out
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from datetime import date
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def stamp() -> str:
    def git(*args):
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True,
                              text=True).stdout.strip()
    dirty = "+changes" if git("status", "--porcelain", "--untracked-files=no") else ""
    return f"commit {git('rev-parse', '--short', 'HEAD')}{dirty}, {date.today()}, " \
           f"{os.cpu_count()} cores"


def append(out: str | Path, title: str, lines: list[str]) -> None:
    with open(out, "a") as f:
        f.write(f"\n### {title} ({stamp()})\n\n" + "\n".join(lines) + "\n")


class _Tee(io.TextIOBase):
    def __init__(self, *streams):
        self.streams = streams

    def write(self, s):
        for st in self.streams:
            st.write(s)
        return len(s)

    def flush(self):
        for st in self.streams:
            st.flush()


@contextlib.contextmanager
def recorded(out: str | Path | None, title: str):
    """Print as usual; with ``out``, also append what was printed to ``out`` as a block."""
    if not out:
        yield
        return
    buf, old = io.StringIO(), sys.stdout
    sys.stdout = _Tee(old, buf)
    try:
        yield
    finally:
        sys.stdout = old
    append(out, title, ["```text", buf.getvalue().rstrip(), "```"])
