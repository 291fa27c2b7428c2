"""A sweep worker's board: one process flies the worker's runs, renewed between them.

A run that ended cleanly gives its board back (:meth:`SpareBoards.release`) and the
process is renewed (io ``N``: it becomes the board it was when it started, tested byte
for byte against fresh boards); the next run with the same build takes it, sets its io
log and its stderr file (renamed into the run directory, the process keeps writing to
it) and waits for its hello as it would for a freshly started board. A run with another
build, or after a board that failed, died or wrote to its stderr, gets a board started
there and then, so that each run's board-stderr.log holds only what its board said.
"""
from __future__ import annotations

import itertools
import os
from pathlib import Path

from hil.boards import BoardFailure, EmulatedBoard
from hil.link import LinkError
from hil.compose import kept_board


class SpareBoards:
    """``boards(cfg, run_dir, io_log)`` for :func:`hil.runner.run_bench`, with the
    ``release(board)`` that gives a run's board back.

    Parameters
    ----------
    scratch_dir : Path
        Where a renewed board's stderr file waits for its next run (on the run
        directories' file system, so that it can be renamed into one).
    """

    def __init__(self, scratch_dir: Path):
        self.scratch_dir = Path(scratch_dir)
        self._spare: EmulatedBoard | None = None
        self._names = (f".spare-{os.getpid()}-{i}.log" for i in itertools.count())

    def __call__(self, cfg, run_dir: Path, io_log):
        from hil.runner import start_board
        build, timeout_s = kept_board(cfg)
        if build is None:                       # not an emulated board on ptys: nothing to keep
            return start_board(cfg, run_dir, io_log)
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
            except OSError:         # its scratch file is gone: this board is not to be trusted
                self._discard(board)
                board = start_board(cfg, run_dir, io_log)
            else:
                board.stderr_path, board.io_log, board.timeout_s = stderr, io_log, timeout_s
                board.become_ready()
        return board

    def release(self, board) -> bool:
        """A clean run's board, given back: True if it is kept (renewed) for the next run."""
        if (self._spare is not None or not isinstance(board, EmulatedBoard) or board.native is not None
                or board.exit_status() is not None):
            return False            # a native board writes its run's figures as it exits
        scratch = self.scratch_dir / next(self._names)
        try:
            if board.stderr_path is not None:
                if os.path.getsize(board.stderr_path):
                    return False            # it said something: the next run gets a fresh one
                # The process's stderr file leaves with it, to wait for its next run;
                # this run keeps an empty one, as its board said nothing.
                os.replace(board.stderr_path, scratch)
                open(board.stderr_path, "wb").close()
            board.stderr_path = scratch
            board.renew()
        except (OSError, LinkError, BoardFailure):
            return False            # the run closes it as it would have
        self._spare = board
        return True

    @staticmethod
    def _discard(board: EmulatedBoard) -> None:
        path = board.stderr_path
        board.close(kill=True)
        if path is not None:
            Path(path).unlink(missing_ok=True)

    def close(self) -> None:
        """Stop the board kept for the next run (a worker's last run is over)."""
        if self._spare is not None:
            self._discard(self._spare)
            self._spare = None
