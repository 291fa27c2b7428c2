"""Where a sweep's runs execute: one small interface, one backend per file.

An executor takes tasks (plain dicts for :func:`hil.sweep.task.run_task`) and yields their
records as they finish, in any order. Backends: :mod:`hil.sweep.local_pool` (warm worker
processes on this machine, the default) and :mod:`hil.sweep.dask_pool` (a Dask
distributed cluster, or a ``LocalCluster`` it starts); :func:`hil.sweep.backends.make_executor`
picks one by name, as pyserial's ``serial_for_url`` picks a backend by URL. The backends
import this module, never the other way round.
"""
from __future__ import annotations

from typing import Iterable, Iterator

#: Attempts of a run whose worker died: the first and one retry.
MAX_ATTEMPTS = 2


class Executor:
    """Runs tasks; subclasses implement :meth:`run` and :meth:`close`."""

    #: Shown in sweep.json: which backend ran the runs.
    name = "executor"

    def run(self, tasks: Iterable[dict]) -> Iterator[dict]:
        """Yield one record per task as each finishes.

        A task whose worker died is retried once; after that its record is a lost run:
        ``exit_code`` 3 and ``lost`` True, with the reason in ``error``.
        """
        raise NotImplementedError

    def close(self) -> None:
        """Stop the workers (and with them every board process they started)."""

    def __enter__(self) -> "Executor":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def lost_record(task: dict, reason: str) -> dict:
    """The record of a run that could not be completed by any worker."""
    return {"index": task["index"], "run_id": task["run_id"], "exit_code": 3, "lost": True,
            "error": f"run lost: {reason}", "summary": {}, "track": [], "wall_s": None,
            "run_dir": None, "warnings": ""}

