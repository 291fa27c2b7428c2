"""One run of the bench from a configuration: start the board, fly, report.

Kept apart from the CLI so tests and other tools can run the bench in-process. The
run's start is arranged so that its slow parts overlap: the plot worker (matplotlib)
starts first, the board process boots while the bench's own modules and, for a long
flight, the compiled kernel load, and the board shuts down while the plots are
drawn.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import click

from hil.boards import BoardFailure, EmulatedBoard
from hil.compose import capture_setup, run_outputs
from hil.link import LinkError
from hil.link import io_protocol as iop

#: ``RunResult.exit_code`` values (the CLI's exit status).
EXIT_PASSED, EXIT_FAILED, EXIT_BOARD = 0, 1, 3


@dataclass
class RunResult:
    """What a run produced, for the CLI and for tools (sweeps, test plugins, compare).

    Attributes
    ----------
    summary : dict
        summary.json as written.
    run_dir : Path
    error : str or None
        The board or link failure that ended the run early.
    plots : list of Path
    startup_seconds : float
        Board start-up (process, hello).
    flight : hil.report.summary.FlightResult or None
        What the loop returned (None if the board never started).
    """
    summary: dict
    run_dir: Path
    error: str | None
    plots: list
    startup_seconds: float
    flight: object = field(default=None, repr=False)

    @property
    def criteria(self) -> list:
        """The pass/fail checks, as :class:`hil.report.summary.Criterion`."""
        from hil.report.summary import Criterion
        return [Criterion(**c) for c in self.summary.get("criteria", [])]

    @property
    def passed(self) -> bool:
        return self.error is None and bool(self.summary.get("passed"))

    @property
    def exit_code(self) -> int:
        """0 every criterion passed, 1 one failed, 3 the board or a link failed."""
        if self.error:
            return EXIT_BOARD
        return EXIT_PASSED if self.summary.get("passed") else EXIT_FAILED


def start_board(cfg, run_dir: Path, io_log, wait: bool = True):
    """Start the emulated board, open the real one or build the design board, per
    ``[board]`` (:func:`hil.compose.board`).

    ``wait=False``: an emulated board's process is started and left to boot; its
    ``become_ready()`` waits for the hello (the other kinds are ready at once).
    """
    from hil.compose import board
    return board(cfg, run_dir, io_log, wait)


def run_bench(cfg, run_dir: Path, progress: str = "none", on_epoch=None, boards=None,
              reports=None) -> RunResult:
    """Run one scenario and write its run directory.

    Parameters
    ----------
    cfg : hil.config.BenchConfig
    run_dir : Path
        Where every output goes (created).
    progress : {"none", "bar", "lines"}
        A progress bar on stderr, or ``epoch N/M`` lines, throttled (for logs and tools;
        :mod:`hil.report.progress`).
    on_epoch : callable or None
        Called as ``on_epoch(bench, epochs_done)`` after each epoch (tests use it to
        break things mid-run).
    boards : callable or None
        ``boards(cfg, run_dir, io_log)`` gives the run its board in place of
        :func:`start_board` (a sweep worker's renewed board, hil/sweep/spare.py). If it has a
        ``release(board)`` method, a run that ended cleanly hands its board back through
        it; True means the provider keeps it (to renew it for its next run).
    reports : callable or None
        ``reports(summary)`` after the flight: False skips the reports made from the
        logs at the end (track.kml, report.html), for a run directory that will not be
        kept (a sweep's passed runs with ``--keep failed``). None: always written.

    Returns
    -------
    RunResult; a board or link failure in ``error`` (exit code 3), every file written
    up to the last epoch intact.
    """
    from hil.report.writer import RunWriter
    cfg, _, capture_notes = capture_setup(cfg)     # raises CaptureError (a ConfigError) for a bad log
    out = run_outputs(cfg)
    # The slow parts first, to overlap the board's start-up: the plot worker (matplotlib),
    # the board process, then the bench's imports and the compiled kernel as it boots.
    plotter = _start_plotter() if out.plots else None
    writer = board = held = None
    failed = True   # until the run ends normally: a failed board is killed, not asked
    try:
        run_dir = Path(run_dir)
        writer = RunWriter(run_dir, logs=out.logs)
        _warn(cfg, out, capture_notes)
        t0 = time.monotonic()
        try:
            board = _open_board(cfg, run_dir, writer, boards)
        except (BoardFailure, LinkError) as exc:
            return _no_board(cfg, out, run_dir, writer, exc, time.monotonic() - t0)
        startup = time.monotonic() - t0
        flight, failure, error, positions = _fly(cfg, board, writer, startup, progress, on_epoch)
        failed = failure is not None
        held = _Board(board, boards, failed)
        summary, plots = _finish(cfg, out, run_dir, writer, plotter, (flight, positions), reports, held)
    finally:
        if board is not None and (held is None or not held.done):
            board.close(kill=failed)
        if writer is not None:
            writer.close()
        if plotter is not None:
            plotter.stop()
    return RunResult(summary, run_dir, error, plots, startup, flight)


def _warn(cfg, out, notes: list) -> None:
    """The configuration's warnings and, for the emulated board, how its build differs
    from the listing's, on stderr."""
    from hil.config import config_warnings, firmware_differs_from_listing
    for warning in config_warnings(cfg) + notes:
        click.echo(f"hil: warning: {warning}", err=True)
    if out.board_kind == "emulated":
        for change in firmware_differs_from_listing(cfg):
            click.echo(f"hil: emulated firmware built with {change}", err=True)


def _open_board(cfg, run_dir: Path, writer, boards):
    """The run's board, ready; the bench's modules and the compiled kernel load while
    an emulated board boots. Raises BoardFailure or LinkError."""
    board = boards(cfg, run_dir, writer.io_line) if boards is not None else \
        start_board(cfg, run_dir, writer.io_line, wait=False)
    try:
        from hil.compose import flight_steps
        from hil.dynamics import jit
        jit.preload(flight_steps(cfg)[1])
        if isinstance(board, EmulatedBoard) and boards is None:
            board.become_ready()
    except BaseException:
        board.close(kill=True)
        raise
    return board


def _no_board(cfg, out, run_dir: Path, writer, exc: Exception, startup_s: float) -> RunResult:
    """The result of a run whose board did not start (its summary and report say so)."""
    from hil.report.html import write_run_report
    summary = {"scenario": out.scenario_name, "complete": False, "passed": False,
               "error": f"the board did not start: {exc}"}
    writer.write_summary(summary)
    if out.logs:
        write_run_report(run_dir, cfg)   # report.html (docs/ci.md)
    return RunResult(summary, run_dir, summary["error"], [], startup_s)


def _fly(cfg, board, writer, startup_s: float, progress: str, on_epoch):
    """Fly the scenario on ``board``: (the flight, the BoardFailure or LinkError that
    ended it early or None, the run's error text or None, the decoded telemetry's
    positions for track.kml)."""
    from hil.bench import Bench
    from hil.compose import fault_plan
    from hil.report.progress import RunProgress
    bench = Bench(cfg, board, writer, faults=fault_plan(cfg), startup_seconds=startup_s)
    if hasattr(board, "attach_world"):
        board.attach_world(bench.world)     # the design board's "truth" measurements
    bar = RunProgress(progress, bench.n_epochs)

    def report(done, total):
        bar.update(done)
        if on_epoch is not None:
            on_epoch(bench, done)
    bench.progress = report
    writer.write_summary(bench.interim_summary())
    positions = bench.recorder.downlink.positions     # the loop's one decoding of the telemetry
    try:
        return bench.run(), None, None, positions
    except (BoardFailure, LinkError) as exc:
        return bench.result(complete=False), exc, bench.error, positions
    finally:
        bar.close()


@dataclass
class _Board:
    """The run's board at the end: closed, handed back to its provider, or told to quit."""
    board: Any
    boards: Any
    failed: bool
    done: bool = False      # closed, or kept by its provider

    def let_go(self) -> bool:
        """Hand a board that ended cleanly back to its provider (True: it keeps it), or
        tell an emulated one to quit while the KML is written."""
        release = getattr(self.boards, "release", None)
        if self.failed:
            return False
        if release is not None and release(self.board):
            self.done = True    # kept by the provider for its next run (hil/sweep/spare.py)
            return True
        io = getattr(self.board, "io", None)
        if isinstance(self.board, EmulatedBoard) and io is not None:
            try:
                io.write(iop.QUIT_LINE)       # it exits while the KML is written
            except LinkError:
                pass                          # gone already: close() says how
        return False


def _finish(cfg, out, run_dir: Path, writer, plotter, flown, reports, board: _Board) -> tuple[dict, list]:
    """The outputs after the flight (``flown``: the flight and its telemetry's positions):
    summary, plots, track.kml, report.html; the board is let go on the way. Returns
    (summary, plots)."""
    flight, positions = flown
    from hil.report.html import write_run_report
    from hil.report.summary import build_summary
    summary = build_summary(flight, cfg.criteria)     # as the loop wrote it last
    # Until the plots, the KML and the report are written the run directory is not
    # complete: an interrupt in between leaves a summary that says what is missing.
    end_reports = out.logs and (reports is None or reports(summary))
    pending = [*(["track.kml"] if end_reports else []), *(["plots"] if out.plots else [])]
    writer.write_summary({**summary, "complete": False, "passed": False, "outputs_pending": pending})
    writer.close()
    if plotter is not None:
        plotter.draw(run_dir)       # drawn while the board shuts down and the KML is written
    kept = board.let_go()
    if end_reports:
        from hil.groundstation.kml import write_run_kml   # track.kml: docs/ground-station.md
        write_run_kml(run_dir, positions)
    if not kept:
        board.board.close(kill=board.failed)
        board.done = True
    plots = _plots(plotter, run_dir) if out.plots else []
    if out.board_kind == "native":
        from hil.report.native import native_summary
        summary.update(native_summary(run_dir, cfg.board))   # the build, timing proxy, coverage
    writer.write_summary(summary)    # complete: the plots and the KML are there
    if end_reports:
        write_run_report(run_dir, cfg)   # report.html (docs/ci.md), with the plots
    return summary, plots


def _start_plotter():
    from hil.report.plot_worker import PlotWorker
    try:
        return PlotWorker()
    except OSError:
        return None     # drawn in-process at the end instead


def _plots(plotter, run_dir: Path) -> list:
    """The run's plots: the worker's, or drawn here (no worker, or it failed to answer)."""
    from hil.report.plot_worker import PlotFailed, PlotWorkerGone
    if plotter is not None:
        try:
            return plotter.result()
        except PlotWorkerGone:
            pass                # drawn here instead
        except PlotFailed as exc:
            click.echo(f"hil: no plots: {exc}", err=True)
            return []
    from hil.report.plots import PlotError, plot_run
    try:
        return plot_run(run_dir)
    except PlotError as exc:
        click.echo(f"hil: no plots: {exc}", err=True)
        return []
