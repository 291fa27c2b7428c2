"""How far a run is, on stderr: a bar on a terminal, or throttled lines for a log.

``hil run --progress bar`` draws click's bar with the simulated time and the time left
labelled; ``lines`` writes ``epoch N/M`` lines for logs and tools, at most one a wall
second and at least :data:`LINE_EPOCHS_MIN` epochs apart (or 1 % of the run when that
is more), besides the first and the last: a one-hour run writes about a hundred lines,
not 3,600.
"""
from __future__ import annotations

import math
import sys
import time
from typing import Callable, TextIO

from hil.report.format import number

LINE_INTERVAL_S = 1.0
"""At most one progress line per this much wall-clock time (s)."""

LINE_EPOCHS_MIN = 1
LINE_EPOCHS_MAX = 60
"""Epochs between two lines: 1 % of the run, within these bounds."""


def _clock_text(seconds: float) -> str:
    """``1:02:03`` / ``2:03`` / ``7 s``."""
    s = int(round(seconds))
    if s < 60:
        return f"{s} s"
    h, rest = divmod(s, 3600)
    m, sec = divmod(rest, 60)
    return f"{h}:{m:02d}:{sec:02d}" if h else f"{m}:{sec:02d}"


class RunProgress:
    """Progress of one run, fed once per epoch.

    Parameters
    ----------
    mode : {"bar", "lines", "none"}
    total : int
        Epochs of the run (one GPS epoch = one simulated second).
    stream : text file
        Where it goes (default stderr).
    clock : callable
        Wall clock, s (monotonic); the tests give their own.
    """

    def __init__(self, mode: str, total: int, stream: TextIO | None = None,
                 clock: Callable[[], float] = time.monotonic):
        self.mode, self.total = mode, max(int(total), 0)
        self.stream = stream if stream is not None else sys.stderr
        self.clock = clock
        self._t0 = clock()
        self._line_at: float | None = None
        self._line_done = 0
        self._step = max(LINE_EPOCHS_MIN, min(LINE_EPOCHS_MAX, math.ceil(self.total / 100)))
        self._bar = None
        self._done = 0          # before the bar: it asks for its text as it starts
        if mode == "bar":
            import click
            self._bar = click.progressbar(length=self.total, label="flying", file=self.stream, show_eta=False,
                                          item_show_func=self._bar_info)
            self._bar.__enter__()

    def _left_text(self, done: int) -> str:
        elapsed = self.clock() - self._t0
        if done <= 0 or elapsed <= 0 or done >= self.total:
            return ""
        return f", {_clock_text(elapsed / done * (self.total - done))} left"

    def _bar_info(self, _item) -> str:
        return f"simulated {number(float(self._done), 0)} of {self.total} s{self._left_text(self._done)}"

    def update(self, done: int) -> None:
        """``done`` epochs are flown."""
        self._done = done
        if self._bar is not None:
            self._bar.update(1, done)
        elif self.mode == "lines":
            now = self.clock()
            due = (self._line_at is None or done >= self.total
                   or (now - self._line_at >= LINE_INTERVAL_S and done - self._line_done >= self._step))
            if due:
                self._line_at, self._line_done = now, done
                pct = number(100.0 * done / self.total, 0) if self.total else "100"
                print(f"epoch {done}/{self.total} (simulated {done} s, {pct} %{self._left_text(done)})",
                      file=self.stream, flush=True)

    def close(self) -> None:
        """The bar's last state and its line ended (safe to call twice)."""
        if self._bar is not None:
            self._bar.__exit__(None, None, None)
            self._bar = None
