"""A sweep worker's spare board: the next run's board process started while this run flies.

Without renewal (``reuse=False``) every run gets a board process of its own, freshly
started (so its bytes are those of ``hil run``); only the start moves off the critical
path. The spare is
started right after a run takes its board, with the same build; the next run with that
build takes it, sets its io log and its stderr file (renamed into the run directory,
the process keeps writing to it) and waits for its hello as any run would. A run with
another build, or a spare that died, gets a board started there and then.

A sweep goes one step further: a run that ended cleanly gives its board back, and the
process is renewed (io ``N``: it becomes the board it was when it started, tested byte
for byte against fresh boards) for the next run with the same build, so that no process
is started per run at all.
"""
from __future__ import annotations

import itertools
import os
from pathlib import Path

from hil.boards import BoardFailure, EmulatedBoard
from hil.link import LinkError
from hil.compose import firmware_build_json


class SpareBoards:
    """``boards(cfg, run_dir, io_log)`` for :func:`hil.runner.run_bench`.

    Parameters
    ----------
    scratch_dir : Path
        Where a spare's stderr file waits for its run (on the run directories' file
        system, so that it can be renamed into one).
    reuse : bool
        A run that ended cleanly gives its board back (:meth:`release`), which is
        renewed (``N``: the process becomes the board it was when it started) for the
        next run instead of starting a process. A board that wrote anything to its
        stderr is not renewed: each run's board-stderr.log holds what its board said.
        False: every run gets a process of its own, started during the run before.
    """

    def __init__(self, scratch_dir: Path, reuse: bool = False):
        self.scratch_dir = Path(scratch_dir)
        self.reuse = reuse
        self._spare: EmulatedBoard | None = None
        self._names = (f".spare-{os.getpid()}-{i}.log" for i in itertools.count())

    def __call__(self, cfg, run_dir: Path, io_log):
        from hil.runner import start_board
        if cfg.board.kind != "emulated":
            return start_board(cfg, run_dir, io_log)
        build = firmware_build_json(cfg)
        board, self._spare = self._spare, None
        if board is not None and (board.build_json != build or board.exit_status() is not None):
            self._discard(board)
            board = None
        if board is None:
            board = start_board(cfg, run_dir, io_log)
        else:
            stderr = run_dir / "board-stderr.log"
            try:
                if board.stderr_path is not None:
                    os.replace(board.stderr_path, stderr)
            except OSError:         # its scratch file is gone: this spare is not to be trusted
                self._discard(board)
                board = start_board(cfg, run_dir, io_log)
            else:
                board.stderr_path, board.io_log, board.timeout_s = stderr, io_log, cfg.board.board_timeout_s
                board.become_ready()
        if not self.reuse:
            self._spare = self._start(build)    # the next run's, booting while this one flies
        return board

    def release(self, board) -> bool:
        """A clean run's board, given back: True if it is kept (renewed) for the next run."""
        if not self.reuse or self._spare is not None or not isinstance(board, EmulatedBoard) \
                or board.exit_status() is not None:
            return False
        scratch = self.scratch_dir / next(self._names)
        try:
            if board.stderr_path is not None:
                if os.path.getsize(board.stderr_path):
                    return False            # it said something: the next run gets a fresh one
                # The process's stderr file leaves with it, to wait for its next run as a
                # spare's does; this run keeps an empty one, as its board said nothing.
                os.replace(board.stderr_path, scratch)
                open(board.stderr_path, "wb").close()
            board.stderr_path = scratch
            board.renew()
        except (OSError, LinkError, BoardFailure):
            return False            # the run closes it as it would have
        self._spare = board
        return True

    def _start(self, build: str) -> EmulatedBoard | None:
        self.scratch_dir.mkdir(parents=True, exist_ok=True)
        try:
            return EmulatedBoard(build, stderr_path=self.scratch_dir / next(self._names), wait=False)
        except OSError:
            return None         # no spare this time: the next run starts its own

    @staticmethod
    def _discard(board: EmulatedBoard) -> None:
        path = board.stderr_path
        board.close(kill=True)
        if path is not None:
            Path(path).unlink(missing_ok=True)

    def close(self) -> None:
        """Stop the spare (a worker's last run is over)."""
        if self._spare is not None:
            self._discard(self._spare)
            self._spare = None
