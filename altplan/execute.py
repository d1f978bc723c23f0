"""Worker processes of a run, and stopping them all when the run is stopped.

Two engines with one interface (``submit``, ``wait_any``, ``stop``, ``slots``): :class:`Workers`, a
local process pool (the default), and :class:`DaskWorkers`, Dask's distributed scheduler -- an
existing cluster given by ``--scheduler tcp://HOST:PORT``, or ``--scheduler local`` for an
embedded ``LocalCluster`` of ``--jobs`` processes. Each task carries everything it needs
(:mod:`altplan.bundle`), so the result does not depend on where or in which order it runs
(same numbers and CSVs, byte for byte, on both engines: tests/test_dask.py).

Why the pool stays the local default: on this 2-core machine the same solves run 32 % slower in
Dask's worker processes (paper robot, shortest at t_f = 2 and 3 s, --jobs 2: 9.9 and 10.1 s per
case against 7.5 and 7.3 s; 35.5 s against 27.2 s for the run) -- the solver is a Python loop
of small numpy calls, and it shares the GIL with the worker's event loop there.

SIGINT and SIGTERM in the driver raise :class:`Stopped`; :meth:`Workers.stop` then kills every
worker process the run started (none is left computing), and the caller leaves OUTDIR as it was
and says how to resume (:mod:`altplan.resume`). Workers ignore SIGINT: a Ctrl-C reaches the whole
process group, and the driver, not each worker, decides what happens.
"""

from __future__ import annotations

import shutil
import signal
import tempfile
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import contextmanager

from . import bundle


class Stopped(Exception):
    """The run received SIGINT or SIGTERM."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _worker_init(bundles: str) -> None:
    bundle.place_under(bundles)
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
        # the workers' study files, removed by the run however it ends (a killed worker
        # cannot remove its own)
        self.bundles = tempfile.mkdtemp(prefix="altplan-run-")
        self.pool = ProcessPoolExecutor(max_workers=jobs, initializer=_worker_init,
                                        initargs=(self.bundles,))
        self.slots = jobs  # tasks that run at once

    def __enter__(self) -> "Workers":
        return self

    def submit(self, fn, *args):
        return self.pool.submit(fn, *args)

    @staticmethod
    def wait_any(futures) -> set:
        """The futures of ``futures`` that are done, after waiting for at least one."""
        return wait(list(futures), return_when=FIRST_COMPLETED).done

    def stop(self) -> None:
        """Kill every worker process now and drop the queued work."""
        procs = list((getattr(self.pool, "_processes", None) or {}).values())
        for p in procs:
            p.kill()
        self.pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            p.join(timeout=5)
        shutil.rmtree(self.bundles, ignore_errors=True)

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.pool.shutdown(wait=True)
            shutil.rmtree(self.bundles, ignore_errors=True)
        else:
            self.stop()


class DaskWorkers:
    """Tasks on Dask: an embedded LocalCluster (``scheduler=None``) or an existing scheduler.

    Stopping cancels every task of the run; an embedded cluster is closed, which ends its
    worker processes. The workers of an existing cluster are not the run's: they stay up.
    """

    def __init__(self, jobs: int, scheduler: str | None = None):
        import logging

        from distributed import Client, LocalCluster

        self.cluster = None
        if scheduler is None:
            self.cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                        dashboard_address=None, silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(scheduler, timeout=10)
            except OSError as exc:
                from .errors import RunError
                raise RunError(f"--scheduler: cannot reach {scheduler}: {exc}") from None
        # tasks that run at once: the cluster's worker threads (at least one)
        self.slots = max(1, sum(self.client.nthreads().values())) if self.cluster is None \
            else jobs
        self.futures = []

    def __enter__(self) -> "DaskWorkers":
        return self

    def submit(self, fn, *args):
        f = self.client.submit(fn, *args, pure=False)
        self.futures.append(f)
        return f

    @staticmethod
    def wait_any(futures) -> set:
        from distributed import wait as dask_wait
        return set(dask_wait(list(futures), return_when="FIRST_COMPLETED").done)

    def stop(self) -> None:
        try:
            self.client.cancel(self.futures, force=True)
        finally:
            self._close()

    def _close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self._close()
        else:
            self.stop()


def workers(jobs: int, scheduler: str | None):
    """The engine for ``--scheduler``: None -> process pool, 'local' -> embedded LocalCluster,
    an address -> that Dask cluster."""
    if scheduler is None:
        return Workers(jobs)
    return DaskWorkers(jobs, None if scheduler == "local" else scheduler)
