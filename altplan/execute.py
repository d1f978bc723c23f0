"""Worker processes of a run, and stopping them all when the run is stopped.

SIGINT and SIGTERM in the driver raise :class:`Stopped`; :meth:`Workers.stop` then kills every
worker process the run started (none is left computing), and the caller leaves OUTDIR as it was
and says how to resume (:mod:`altplan.resume`). Workers ignore SIGINT: a Ctrl-C reaches the whole
process group, and the driver, not each worker, decides what happens.
"""

from __future__ import annotations

import signal
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager


class Stopped(Exception):
    """The run received SIGINT or SIGTERM."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _worker_init() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


@contextmanager
def stop_signals():
    """SIGINT and SIGTERM raise :class:`Stopped` in the driver for the block's duration."""
    def raise_stopped(signum, frame):
        raise Stopped(signum)
    old = {s: signal.signal(s, raise_stopped) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


class Workers:
    """A process pool whose processes die with the run (``with Workers(n) as w: ...``)."""

    def __init__(self, jobs: int):
        self.pool = ProcessPoolExecutor(max_workers=jobs, initializer=_worker_init)

    def __enter__(self) -> "Workers":
        return self

    def submit(self, fn, *args):
        return self.pool.submit(fn, *args)

    @staticmethod
    def as_completed(futures):
        return as_completed(futures)

    def stop(self) -> None:
        """Kill every worker process now and drop the queued work."""
        procs = list((getattr(self.pool, "_processes", None) or {}).values())
        for p in procs:
            p.kill()
        self.pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            p.join(timeout=5)

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.pool.shutdown(wait=True)
        else:
            self.stop()
