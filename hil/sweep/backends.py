"""Which executor flies a sweep's runs: one chosen by name (``--scheduler``).

Apart from :mod:`hil.sweep.executor`, which every backend imports, so that the interface
and its backends import each other in one direction only.
"""
from __future__ import annotations

from hil.sweep.executor import Executor


def make_executor(scheduler: str | None, workers: int) -> Executor:
    """The local pool (``scheduler`` None), a ``LocalCluster`` (``"local-dask"``) or the
    Dask cluster whose scheduler listens at ``scheduler`` (``tcp://host:8786``)."""
    if scheduler is None:
        from hil.sweep.local_pool import LocalPool
        return LocalPool(workers)
    from hil.sweep.dask_pool import DaskExecutor
    return DaskExecutor(scheduler, workers)
