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

import click

from hil.boards import BoardFailure, EmulatedBoard, InProcessBoard, SerialBoard
from hil.compose import firmware_build_json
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
    """Start the emulated board, open the real one or build the design board, per ``[board]``.

    ``wait=False``: an emulated board's process is started and left to boot; its
    ``become_ready()`` waits for the hello (the other kinds are ready at once).
    """
    b = cfg.board
    if b.kind == "model":
        from hil.model.board import ModelBoard
        return ModelBoard(cfg, timeout_s=b.board_timeout_s, io_log=io_log)
    stderr_path = run_dir / "board-stderr.log"
    if b.kind == "emulated":
        if b.link == "memory":
            return InProcessBoard(firmware_build_json(cfg), timeout_s=b.board_timeout_s, io_log=io_log,
                                  stderr_path=stderr_path)
        return EmulatedBoard(firmware_build_json(cfg), timeout_s=b.board_timeout_s, io_log=io_log,
                             stderr_path=stderr_path, wait=wait)
    if b.kind == "native":
        from hil.firmware_build import build_firmware
        from hil.report.native import COVERAGE_DIR, NATIVE_STATS
        built = build_firmware(b)       # FirmwareBuildError: a bad input (exit 2)
        native = {"directory": built.directory, "stats": str(run_dir / NATIVE_STATS),
                  "coverage": str(run_dir / COVERAGE_DIR) if b.coverage else None}
        if b.link == "memory" and not b.coverage:     # gcov counts per process: a coverage build gets its own
            return InProcessBoard(timeout_s=b.board_timeout_s, io_log=io_log, stderr_path=stderr_path,
                                  native=native)
        return EmulatedBoard("{}", timeout_s=b.board_timeout_s, io_log=io_log,
                             stderr_path=stderr_path, wait=wait, native=native)
    return SerialBoard(b.uart0, b.io or None, baud=b.baud, timeout_s=b.board_timeout_s, io_log=io_log,
                       io_baud=b.io_baud)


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
    RunResult; a board or link failure is reported in ``error`` (exit code 3), with every
    file written up to the last epoch intact.
    """
    from hil.config import config_warnings, firmware_differs_from_listing
    from hil.report.writer import RunWriter

    capture_notes: list = []
    if cfg.gps.capture:
        from hil.sensors.capture import capture_setup
        cfg, _, capture_notes = capture_setup(cfg)     # raises CaptureError (a ConfigError) for a bad log
    # The slow parts of the start first, so that they overlap the board's start-up: the
    # plot worker (matplotlib), the board process, then the bench's own imports and the
    # compiled kernel while the board boots.
    plotter = _start_plotter() if cfg.output.plots else None
    writer = board = bar = None
    error_seen = True   # until the run ends normally: a failed board is killed, not asked
    try:
        run_dir = Path(run_dir)
        writer = RunWriter(run_dir, logs=cfg.output.logs)
        for warning in config_warnings(cfg) + capture_notes:
            click.echo(f"hil: warning: {warning}", err=True)
        if cfg.board.kind == "emulated":
            for change in firmware_differs_from_listing(cfg):
                click.echo(f"hil: emulated firmware built with {change}", err=True)
        t0 = time.monotonic()
        try:
            if boards is not None:
                board = boards(cfg, run_dir, writer.io_line)
            else:
                board = start_board(cfg, run_dir, writer.io_line, wait=False)
            from hil.bench import Bench, flight_steps
            from hil.dynamics import jit
            from hil.faults import FaultPlan
            jit.preload(flight_steps(cfg.scenario)[1])
            if isinstance(board, EmulatedBoard) and boards is None:
                board.become_ready()
        except (BoardFailure, LinkError) as exc:
            from hil.report.html import write_run_report
            summary = {"scenario": cfg.scenario.name, "complete": False, "passed": False,
                       "error": f"the board did not start: {exc}"}
            writer.write_summary(summary)
            if cfg.output.logs:
                write_run_report(run_dir, cfg)   # report.html (docs/ci.md)
            return RunResult(summary, run_dir, summary["error"], [], time.monotonic() - t0)
        startup = time.monotonic() - t0
        bench = Bench(cfg, board, writer, faults=FaultPlan.from_config(cfg), startup_seconds=startup)
        if hasattr(board, "attach_world"):
            board.attach_world(bench.world)     # the design board's "truth" measurements
        from hil.report.progress import RunProgress
        bar = shown = RunProgress(progress, bench.n_epochs)

        def report(done, total):
            shown.update(done)
            if on_epoch is not None:
                on_epoch(bench, done)
        bench.progress = report
        writer.write_summary(bench.interim_summary())
        error = None
        try:
            flight = bench.run()
        except (BoardFailure, LinkError):
            error = bench.error
            flight = bench.result(complete=False)
        from hil.report.html import write_run_report
        from hil.report.summary import build_summary
        summary = build_summary(flight, cfg.criteria)     # as the loop wrote it last
        error_seen = error is not None
        # Until the plots, the KML and the report are written the run directory is not
        # complete: an interrupt in between leaves a summary that says what is missing.
        end_reports = cfg.output.logs and (reports is None or reports(summary))
        pending = [*(["track.kml"] if end_reports else []), *(["plots"] if cfg.output.plots else [])]
        writer.write_summary({**summary, "complete": False, "passed": False, "outputs_pending": pending})
        if bar is not None:
            bar.close()
            bar = None
        writer.close()
        if plotter is not None:
            plotter.draw(run_dir)       # drawn while the board shuts down and the KML is written
        release = getattr(boards, "release", None)
        if not error_seen and release is not None and release(board):
            board = None        # kept by the provider for its next run (hil/sweep/spare.py)
        elif not error_seen and isinstance(board, EmulatedBoard) and board.io is not None:
            try:
                board.io.write(iop.QUIT_LINE)       # it exits while the KML is written
            except LinkError:
                pass                                # gone already: close() says how
        if end_reports:
            from hil.groundstation.kml import write_run_kml   # track.kml: docs/ground-station.md
            write_run_kml(run_dir, bench.recorder.downlink.positions)   # the loop's decoding of the telemetry
        if board is not None:
            board.close(kill=error_seen)
            board = None
        plots = _plots(plotter, run_dir) if cfg.output.plots else []
        if cfg.board.kind == "native":
            from hil.report.native import native_summary
            summary.update(native_summary(run_dir, cfg.board))   # the build, timing proxy, coverage
        writer.write_summary(summary)    # complete: the plots and the KML are there
        if end_reports:
            write_run_report(run_dir, cfg)   # report.html (docs/ci.md), with the plots
    finally:
        if bar is not None:
            bar.close()
        if board is not None:
            board.close(kill=error_seen)
        if writer is not None:
            writer.close()
        if plotter is not None:
            plotter.stop()
    return RunResult(summary, run_dir, error, plots, startup, flight)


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
