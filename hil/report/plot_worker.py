"""The run's plots drawn by a process of their own, started with the run.

Importing matplotlib costs about as much as flying the default scenario, and drawing the
two figures as much again. A run with plots starts this worker first: it imports
matplotlib while the run flies, then, told the run directory once every file is closed,
draws the two figures at once (the ground track in a forked child, fig. 7.4 itself) and
answers with the paths. The figures are those of :func:`hil.report.plots.plot_run`,
which ``hil plot`` still calls in-process.

The protocol on the worker's stdin/stdout is one line each way: the run directory (an
empty line or end of file: nothing to draw), then a JSON object, ``{"plots": [...]}`` or
``{"error": "..."}``. The worker then leaves at once, without the interpreter's
teardown.
"""
from __future__ import annotations

import gc
import json
import os
import signal
import sys
from pathlib import Path
from typing import Callable, NoReturn

#: One BLAS thread: the bench's arrays are a few points wide, and an idle BLAS pool only
#: spins on a core the board needs (the host, hil/cli.py), or forks badly (this worker
#: forks to draw the two figures at once).
ONE_BLAS_THREAD = {name: "1" for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}


class PlotFailed(Exception):
    """The worker could not draw (the message says why, as :class:`PlotError` would)."""


def _worker_signals(die_with_parent) -> None:
    """In the child, before exec: die with the host, and ignore Ctrl-C (it reaches the
    whole process group; the host owns it and stops the worker itself, so no
    KeyboardInterrupt traceback of the worker lands on the run's stderr). An ignored
    SIGINT stays ignored across exec: Python installs no handler of its own then."""
    die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class PlotWorkerGone(PlotFailed):
    """The worker ended without an answer: the plots may still be drawn in-process."""


class PlotWorker:
    """The host's handle on a plot worker process: ``python -m module`` (this one, a
    run's plots; :mod:`hil.sweep.plot_worker`, a sweep's), asked one line, answering one.

    Raises
    ------
    OSError
        The process could not be started (the caller then draws in-process).
    """

    def __init__(self, module: str = "hil.report.plot_worker"):
        import functools
        import subprocess

        from hil.boards import _die_with_parent    # imported here: the child may take no lock
        from hil.plotenv import matplotlib_env    # no matplotlib-* left in /tmp per run
        env = dict(os.environ, **ONE_BLAS_THREAD, **matplotlib_env())
        self.proc = subprocess.Popen([sys.executable, "-m", module],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env,
                                     preexec_fn=functools.partial(_worker_signals, _die_with_parent),
                                     close_fds=True)

    def draw(self, run_dir: Path) -> None:
        """Ask for the plots of ``run_dir`` (every file of it complete); returns at once."""
        self.ask(f"{Path(run_dir).resolve()}\n".encode())

    def ask(self, line: bytes) -> None:
        """Send the worker its one request line (ending in a newline); returns at once."""
        assert self.proc.stdin is not None
        try:
            self.proc.stdin.write(line)
            self.proc.stdin.close()
        except OSError:
            pass    # the worker died: result() says so

    def result(self) -> list[Path]:
        """Wait for the plots asked for; the paths written.

        Raises
        ------
        PlotFailed
            The run directory has nothing to plot (the worker's message), or the worker
            died without an answer.
        """
        assert self.proc.stdout is not None
        out = self.proc.stdout.read()
        self.proc.wait()
        try:
            answer = json.loads(out.decode())
        except ValueError:
            raise PlotWorkerGone(f"the plot worker ended without an answer (status {self.proc.returncode})") from None
        if "error" in answer:
            raise PlotFailed(answer["error"])
        return [Path(p) for p in answer["plots"]]

    def stop(self) -> None:
        """End the worker if it is still there (a run that ends without its plots: there
        is nothing it could still do that is wanted)."""
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        for fh in (self.proc.stdin, self.proc.stdout):
            if fh is not None and not fh.closed:
                fh.close()


def in_two(first: Callable[[], object], second: Callable[[], object]) -> None:
    """``first()`` in a forked child while ``second()`` runs here: two figures drawn at
    once on two cores. Where the child fails, ``first()`` runs once more here, to raise
    what went wrong (without fork, the two one after the other)."""
    child = os.fork() if hasattr(os, "fork") else -1
    if child == 0:
        # The child: its figure, then out without any cleanup of the parent's.
        try:
            first()
            code = 0
        except BaseException:
            code = 1
        os._exit(code)
    if child < 0:
        first()
    second()
    if child > 0:
        _, status = os.waitpid(child, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            first()


def _draw(line: bytes) -> list[str]:
    from hil.report import plots
    run = plots.load_run(Path(line.decode()), max_rows=plots.PLOT_MAX_ROWS)
    in_two(lambda: plots.save_ground_track(run), lambda: plots.save_fig7_4(run))
    return [str(run.run_dir / plots.GROUND_TRACK_PNG), str(run.run_dir / plots.FIG7_4_PNG)]


def serve(draw: Callable[[bytes], list[str]], refusal: type[Exception]) -> int:
    """A worker's life once its imports are done: read the request line, ``draw(line)``
    (the paths it wrote), answer; an empty line or end of file: nothing to draw.
    ``refusal``: the error whose message is the answer as it is (others are named)."""
    line = sys.stdin.buffer.readline().strip()
    if not line:
        return 0
    answer: dict[str, object]
    try:
        answer = {"plots": draw(line)}
    except refusal as exc:
        answer = {"error": str(exc)}
    except Exception as exc:  # anything else is reported, not a traceback on the run's stderr
        answer = {"error": f"{type(exc).__name__}: {exc}"}
    sys.stdout.write(json.dumps(answer) + "\n")
    sys.stdout.flush()
    return 0


def leave(status: int) -> NoReturn:
    """Out at once: the answer is out and the PNGs are closed and in place; the
    interpreter's teardown (matplotlib's modules and objects freed one by one, some
    70 ms) would only delay the end of file the host waits for."""
    sys.stdout.flush()
    os._exit(status)


def main() -> int:
    # (The parent set this process to die with it before it started.)
    # Nothing is freed before the worker's exit: the cyclic collector would only walk
    # matplotlib's objects again and again while they are made (some 40 ms of the import).
    gc.disable()
    from hil.report import plots   # the costly import, while the run flies
    return serve(_draw, plots.PlotError)


if __name__ == "__main__":
    leave(main())
