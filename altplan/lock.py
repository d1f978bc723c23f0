"""One run per OUTDIR at a time (issue 16).

Two runs into one OUTDIR would both exit 0 and the last would replace the other's output, and a
``--resume`` could mix their solves. A run therefore holds an exclusive ``flock`` on
``.OUTDIR.lock`` beside OUTDIR from before it keeps its first solve until it has published (or
given up). The kernel drops the lock when the process ends in any way -- a ``kill -9``
included -- so a lock left by a dead run is never in the way: the file may stay, the lock does
not. (``flock`` is per host: two machines writing one OUTDIR over NFS are not covered.)
"""

from __future__ import annotations

import fcntl
import os
import socket
import time
from pathlib import Path

from .studyfile import StudyError


class OutdirLock:
    """``with OutdirLock(outdir):`` -- or a one-line :class:`StudyError` naming the holder."""

    def __init__(self, outdir: Path):
        outdir = Path(outdir)
        self.path = outdir.parent / f".{outdir.name}.lock"
        self.outdir = outdir
        self._fd: int | None = None

    def __enter__(self) -> "OutdirLock":
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 200, 0).decode(errors="replace").strip() or "another run"
                os.close(fd)
                raise StudyError(f"-o/--outdir: {str(self.outdir)!r} is being written by "
                                 f"{holder}; wait for it to finish or stop it, or give another "
                                 "-o") from None
            try:  # the holder before us may have removed the file as we opened it: retry
                if os.stat(self.path).st_ino == os.fstat(fd).st_ino:
                    break
            except FileNotFoundError:
                pass
            os.close(fd)
        os.ftruncate(fd, 0)
        os.pwrite(fd, (f"altplan run (pid {os.getpid()} on {socket.gethostname()}, since "
                       f"{time.strftime('%Y-%m-%d %H:%M:%S')})").encode(), 0)
        self._fd = fd
        return self

    def __exit__(self, *exc) -> None:
        if self._fd is None:
            return
        try:
            self.path.unlink(missing_ok=True)  # still ours: nobody else can hold it now
        finally:
            os.close(self._fd)  # releases the lock
            self._fd = None
