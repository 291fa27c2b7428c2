"""The default executor: warm worker processes on this machine, one task at a time each.

Each worker imports the bench once and flies many runs, their boards in its own process
(``board.link = "memory"``) or, on ptys, on one board process renewed between runs
(hil/sweep/spare.py). The pool's parent loads the compiled kernel once and
forks warm workers from it (see :meth:`LocalPool.run`). The pool is written here rather
than taken from ``concurrent.futures`` because a dead worker must cost only its own run
(retried once), not break the pool.
"""
from __future__ import annotations

import multiprocessing
import multiprocessing.connection
import os
import signal
import threading
from collections import deque
from multiprocessing.context import ForkContext, SpawnContext
from typing import TYPE_CHECKING, Iterable, Iterator

from hil.sweep.executor import MAX_ATTEMPTS, Executor, lost_record

if TYPE_CHECKING:
    import socket
    # what connection.wait() takes and returns, as typeshed spells it (its base class)
    from multiprocessing.connection import _ConnectionBase


#: How long an idle worker may take to stop (s): it may still be drawing the plots of a
#: kept failed run whose record it has sent.
STOP_TIMEOUT_S = 120.0


def warm_up() -> None:
    """Load what every run needs once: the bench's modules and the compiled kernel."""
    import hil.runner  # noqa: F401
    from hil.dynamics import jit
    from hil.sweep.task import preload
    preload()
    jit.kernel_for(None)


def _kernel_loads_fast() -> bool:
    """Whether the compiled kernel is the built C library (about 1 ms to open), not numba (0.5 s or more)."""
    from hil.dynamics import native
    return native.entry_path() is not None


def _worker(conn: multiprocessing.connection.Connection, warm: bool, parent_pid: int,
            inherited: list) -> None:
    # A worker dies with the sweep, and its board with it (PR_SET_PDEATHSIG, as for a
    # board), even when the sweep is SIGKILLed and can stop nobody (docs/robustness.md).
    from hil.boards import _die_with_parent
    _die_with_parent()
    if os.getppid() != parent_pid:
        os._exit(1)                 # the sweep died before the line above: nobody to serve
    # A forked worker holds copies of the parent's ends of its siblings' pipes: closed
    # here, so that each pipe's only other end is the parent's and its death shows as EOF.
    for other in inherited:
        other.close()
    # A kept failed run's plots are drawn here: matplotlib's directory must outlive us.
    from hil.plotenv import matplotlib_env
    os.environ.update(matplotlib_env())
    # The sweep's parent owns Ctrl-C: it stops the workers itself.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    from hil.sweep.task import run_task
    while True:
        try:
            task = conn.recv()
        except EOFError:
            return
        if task is None:
            return
        # The record goes as soon as it is known, before a kept failed run's plots are
        # drawn: an interrupt while they are drawn no longer costs the run.
        delivered: list[dict] = []

        def deliver(record: dict) -> None:
            conn.send(record)
            delivered.append(record)
        record = run_task(task, warm=warm, deliver=deliver)
        if not delivered:
            conn.send(record)


class _Slot:
    """One worker process, its pipe, and the task it is on.

    ``warm``: the worker loads the compiled kernel for its runs (a forked worker whose
    parent has it already loaded gets it for free); a cold one flies with the Python
    kernel, bit for bit the same, and loads nothing.
    """

    def __init__(self, ctx: ForkContext | SpawnContext, warm: bool = True, siblings: list | None = None):
        self.conn, child = ctx.Pipe()
        self.warm = warm
        # Only a forked child inherits the siblings' pipes (a spawned one gets its own).
        inherited = [s.conn for s in siblings or ()] if ctx.get_start_method() == "fork" else []
        self.proc = ctx.Process(target=_worker, args=(child, warm, os.getpid(), inherited), daemon=True)
        self.proc.start()
        child.close()
        self.task: dict | None = None

    def stop(self, kill: bool = False) -> None:
        if self.proc.is_alive():
            if kill:
                self.proc.kill()
            else:
                try:
                    self.conn.send(None)
                except OSError:
                    pass
        self.proc.join(timeout=None if kill else STOP_TIMEOUT_S)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join()
        self.conn.close()


def _receive(conn: multiprocessing.connection.Connection) -> dict | None:
    """The record a worker sent, or None when its pipe broke (the worker died)."""
    try:
        return conn.recv()
    except (EOFError, OSError):
        return None


class _Loader:
    """The pool's parent loading what a run needs in a thread (``load(done)``, which
    sends on ``done`` when it is finished); :attr:`ready` is readable then."""

    def __init__(self, load):
        self.ready, done = multiprocessing.Pipe(duplex=False)
        self.thread = threading.Thread(target=load, args=(done,), daemon=True)

    def finish(self) -> None:
        self.thread.join()
        self.ready.close()


class LocalPool(Executor):
    """``workers`` processes (default: one per core) flying runs in parallel."""

    name = "local"

    def __init__(self, workers: int | None = None):
        self.workers = max(1, workers or os.cpu_count() or 1)
        self._ctx: ForkContext | SpawnContext = (
            multiprocessing.get_context("fork") if "fork" in multiprocessing.get_all_start_methods()
            else multiprocessing.get_context("spawn"))
        self._slots: list[_Slot] = []
        self._parent_warm = False   # this process has loaded what a run needs

    @property
    def in_flight(self) -> list[str]:
        """The ``run_id`` of each task a worker has now (given and not yet returned)."""
        return [s.task["run_id"] for s in self._slots if s.task is not None]

    def run(self, tasks: Iterable[dict]) -> Iterator[dict]:
        pending = deque(dict(t, attempt=1) for t in tasks)
        n_slots = min(self.workers, len(pending))
        loader = self._start(n_slots, len(pending))
        busy = 0
        while pending or busy:
            busy += self._dispatch(pending)
            # the pipes and the process sentinels, as wait() hands them back
            watch: dict[_ConnectionBase | socket.socket | int, _Slot | _Loader] = {
                s.conn: s for s in self._slots if s.task is not None}
            watch.update({s.proc.sentinel: s for s in self._slots if s.task is not None})
            if loader is not None:
                watch[loader.ready] = loader
            for ready in multiprocessing.connection.wait(list(watch)):
                watched = watch[ready]
                if isinstance(watched, _Loader):    # the parent is warm: fork the other workers
                    watched.finish()
                    loader = None
                    self._fill(n_slots)
                    continue
                slot = watched
                if slot.task is None:
                    continue            # its pipe and its sentinel both fired
                task, slot.task = slot.task, None
                busy -= 1
                record = _receive(slot.conn) if ready is slot.conn else None
                if record is None:
                    lost = self._replace_dead(slot, task, pending, loader)
                    if lost is not None:
                        yield lost
                    continue
                if not slot.warm and loader is None and pending:
                    # its first run is done and a warm worker can be had: swap
                    slot.stop()
                    self._slots[self._slots.index(slot)] = _Slot(self._ctx, siblings=self._slots)
                # The worker flies its next run while the caller writes this one's rows
                # (results.csv and tracks.jsonl are synced to disk, some ms).
                busy += self._dispatch(pending)
                yield record
        if loader is not None:
            loader.ready.close()    # all flown before the parent was warm

    def _start(self, n_slots: int, n_tasks: int) -> _Loader | None:
        """Start the workers for ``n_tasks`` tasks; returns the loader while the parent
        is still loading the compiled kernel (None when it is loaded or not needed).

        Forked workers inherit what the parent has loaded. So the parent loads the
        compiled kernel once: native code at once, numba in a thread while one cold
        worker flies the first run with the Python kernel; the other workers are forked
        warm when it is loaded (:meth:`run`), and the cold one is replaced by a warm one
        after its run. (Spawned workers inherit nothing: each warms itself.)
        """
        warming = self._ctx.get_start_method() == "fork" and n_tasks > 1 and not self._parent_warm
        if warming and _kernel_loads_fast():
            warm_up()
            self._parent_warm, warming = True, False
        if not warming:
            self._fill(n_slots)
            return None
        loader = _Loader(self._warm_parent)
        # Forked before the loader's thread starts: no fork while it may hold an import lock.
        self._slots.append(_Slot(self._ctx, warm=False, siblings=self._slots))
        loader.thread.start()
        return loader

    def _fill(self, n_slots: int) -> None:
        """Fork warm workers until there are ``n_slots``."""
        while len(self._slots) < n_slots:
            self._slots.append(_Slot(self._ctx, siblings=self._slots))

    def _dispatch(self, pending: deque) -> int:
        """Give every idle worker its next task; returns how many were given."""
        given = 0
        for slot in self._slots:
            if slot.task is None and pending:
                slot.task = pending.popleft()
                slot.conn.send(slot.task)
                given += 1
        return given

    def _replace_dead(self, slot: _Slot, task: dict, pending: deque, loader: _Loader | None) -> dict | None:
        """The worker of ``slot`` died under ``task``: replace it and put the task back
        first in line, or, on its last attempt, return its lost record."""
        slot.proc.join()
        code = slot.proc.exitcode
        how = f"killed by signal {-code}" if code is not None and code < 0 else f"exit status {code}"
        if loader is not None:
            # No fork while the loader thread may hold an import lock.
            loader.thread.join()
        self._slots[self._slots.index(slot)] = _Slot(self._ctx, siblings=self._slots)
        slot.conn.close()
        if task["attempt"] < MAX_ATTEMPTS:
            pending.appendleft(dict(task, attempt=task["attempt"] + 1))
            return None
        return lost_record(task, f"its worker died twice (last: {how})")

    def _warm_parent(self, done) -> None:
        try:
            warm_up()
        finally:
            self._parent_warm = True
            try:
                done.send(True)
            except OSError:
                pass            # the sweep ended first: nobody waits for it
            done.close()

    def close(self) -> None:
        slots, self._slots = self._slots, []
        busy = any(s.task is not None for s in slots)
        for slot in slots:
            slot.stop(kill=busy)
