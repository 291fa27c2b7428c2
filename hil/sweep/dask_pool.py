"""Runs on a Dask distributed cluster: an existing one, or a ``LocalCluster`` started here.

Each run is one task (``pure=False``: two runs with the same parameters are still two
runs). Dask's workers are daemonic processes, so a task must not start a multiprocessing
child; the board is started with ``subprocess`` as in any run, and it dies with its
worker (PR_SET_PDEATHSIG). A worker that dies under a task makes the scheduler run the
task again elsewhere; the local cluster allows that once (``allowed-failures = 1``), an
external scheduler as its own configuration says, and a task it gives up on is recorded
as lost.
"""
from __future__ import annotations

from typing import Iterable, Iterator

from hil.sweep.executor import MAX_ATTEMPTS, Executor, lost_record

LOCAL = "local-dask"

#: A local cluster's periodic work, for a cluster with no dashboard whose workers share
#: the machine's cores with nothing but each other: Dask's statistical profiler (it
#: samples the task's thread every 10 ms) off, the event loop's health check every 1 s
#: (20 ms), the memory monitor every 2 s (100 ms: a run needs some 100 MB of the
#: worker's share) and the system monitor every 5 s (500 ms). Side by side, a 64-run
#: sweep took 7.4 against 8.0 s (medians of 6 paired rounds; docs/sweeps.md).
QUIET_LOCAL = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.memory.monitor-interval": "2s",
    "distributed.admin.system-monitor.interval": "5s",
}


class DaskExecutor(Executor):
    """Submit runs to the scheduler at ``address`` (``tcp://host:8786``) or to a new
    ``LocalCluster`` of ``workers`` single-threaded worker processes (``local-dask``)."""

    name = "dask"

    def __init__(self, address: str, workers: int | None = None):
        try:
            import dask
            from distributed import Client, LocalCluster
        except ImportError:
            raise RuntimeError("--scheduler needs Dask: pip install 'uav-hil-bench[dask]'") from None
        self.address = address
        self._cluster = None
        if address == LOCAL:
            dask.config.set({"distributed.scheduler.allowed-failures": MAX_ATTEMPTS - 1, **QUIET_LOCAL})
            # No dashboard; the scheduler's HTTP server (health routes) on a free loopback
            # port rather than 8787, which another cluster may hold ("Port 8787 is already in use").
            self._cluster = LocalCluster(n_workers=max(1, workers or 1), threads_per_worker=1,
                                         processes=True, host="127.0.0.1", dashboard_address=None,
                                         scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"})
            self.client = Client(self._cluster)
        else:
            try:
                self.client = Client(address, timeout=10)
            except OSError as exc:
                raise RuntimeError(f"--scheduler {address}: cannot connect: {exc}") from None
        self._futures: list = []

    def run(self, tasks: Iterable[dict]) -> Iterator[dict]:
        from distributed import as_completed
        from hil.sweep.task import run_task
        by_key = {}
        for task in tasks:
            fut = self.client.submit(run_task, dict(task, attempt=1), pure=False,
                                     key=f"hil-run-{task['index']}-{task['run_id']}")
            by_key[fut.key] = task
            self._futures.append(fut)
        for fut in as_completed(self._futures):
            task = by_key[fut.key]
            try:
                yield fut.result()
            except Exception as exc:  # KilledWorker, a worker that lost the task, ...
                yield lost_record(task, f"{type(exc).__name__}: {exc}")
            fut.release()
        self._futures = []

    def close(self) -> None:
        if self._futures:
            self.client.cancel(self._futures, force=True)
            self._futures = []
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()
