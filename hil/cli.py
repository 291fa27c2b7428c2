"""The ``hil`` command line: run the bench, trim the airframe, redraw plots, decode telemetry.

Exit codes of ``hil run``: 0 every criterion passed, 1 a criterion failed, 2 usage or
configuration error (an unusable output directory included), 3 the board or a link
failed, 4 a defect of the bench itself (one line; ``HIL_DEBUG=1`` shows the traceback),
130 interrupted (Ctrl-C / SIGTERM). Every command ends with one of these and a one-line
reason, never a traceback.
"""
from __future__ import annotations

import atexit
import datetime
import importlib
import json
import os
import shlex
import signal
import sys
from typing import NoReturn
from pathlib import Path

import click

from hil.groundstation.address import DEFAULT_MAVLINK_ADDRESS, check_mavlink_option, check_sysid_option
from hil.options import board_layers, finite, not_empty
from hil.outfiles import full_disk

EXIT_PASSED, EXIT_FAILED, EXIT_USAGE, EXIT_BOARD, EXIT_INTERNAL, EXIT_INTERRUPTED = 0, 1, 2, 3, 4, 130
#: An output did not fit (disk full, quota, file size limit): docs/robustness.md.
EXIT_OUTPUT = 5


#: Subcommands kept in modules of their own, imported only when they run (``hil run``
#: and ``hil --help`` import none of them): name -> (module, attribute, the first
#: paragraph of its help, for the command list; tests/test_cli.py holds them equal).
SUBCOMMANDS = {
    "compare": ("hil.compare_cli", "compare",
                "Compare two run directories fix by fix (firmware vs design, two builds, two configurations)."),
    "design": ("hil.model.cli", "design",
               "Reproduce a chapter 6 simulation figure (or all): a plot and a JSON of its figures of merit."),
    "sweep": ("hil.sweep.cli", "sweep", "Fly every run of SWEEP_FILE (docs/sweeps.md) and tabulate the results."),
    "telemetry": ("hil.telemetry_cli", "telemetry", "Decode the flight computer's radio-modem telemetry (uart0 TX)."),
}


class _LazyGroup(click.Group):
    """A command group whose :data:`SUBCOMMANDS` are imported when they are looked up."""

    def list_commands(self, ctx):
        return sorted(set(self.commands) | set(SUBCOMMANDS))

    def get_command(self, ctx, name):
        if name not in self.commands and name in SUBCOMMANDS:
            module, attribute, _ = SUBCOMMANDS[name]
            self.add_command(getattr(importlib.import_module(module), attribute), name)
        return self.commands.get(name)

    def format_commands(self, ctx, formatter):
        names = self.list_commands(ctx)
        # The whole first sentence, never cut: write_dl wraps a long one onto more lines.
        limit = 1000
        rows = []
        for name in names:
            cmd = self.commands.get(name)
            if cmd is None:
                # Shortened by click's own rule, as for the commands defined here.
                text = click.Command(name, help=SUBCOMMANDS[name][2]).get_short_help_str(limit)
            elif cmd.hidden:
                continue
            else:
                text = cmd.get_short_help_str(limit)
            rows.append((name, text))
        with formatter.section("Commands"):
            formatter.write_dl(rows)


@click.group(cls=_LazyGroup, epilog="Start with 'hil run' (bench.toml against the emulated board); "
             "'hil COMMAND --help' tells each command. README.md and docs/ tell the rest.")
@click.version_option(package_name="uav-hil-bench")
def main():
    """Hardware-in-the-loop bench for the MSP430F149 flight computer."""


def _fail(message: str, code: int) -> NoReturn:
    click.echo(f"hil: {message}", err=True)
    sys.exit(code)


def _run_dir(cfg, out: str | None) -> Path:
    if out:
        return Path(out)
    from hil.compose import run_outputs
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    base = Path(run_outputs(cfg).out_dir) / stamp
    path, n = base, 1
    while path.exists():
        n += 1
        path = base.with_name(f"{stamp}-{n}")
    return path


class _Interrupted(Exception):
    pass


def _on_sigterm(signum, frame):
    raise _Interrupted()


_RUN_EPILOG = """\b
Exit status:
  0    every criterion passed
  1    a criterion failed (the run is complete; the summary names it)
  2    usage or configuration error, or an unusable output directory
  3    the board or a link failed (outputs so far are kept)
  4    a defect of the bench (HIL_DEBUG=1 shows the traceback)
  5    an output did not fit (disk full, quota): the file is named
  130  interrupted (Ctrl-C, SIGTERM; outputs so far are kept)

\b
Examples:
  hil run                                       bench.toml, 130 s, the square
  hil run --set scenario.duration_s=300 --set wind.east_mps=5
  hil run --set 'faults.ir_bias=[{start_s = 30.0, end_s = 40.0, pair = "pitch", bias_v = 0.05}]'
  hil run --json --quiet > summary.json         (the JSON also says run_dir)
  hil run --board serial --uart0 /dev/ttyUSB0 --io /dev/ttyUSB1
  hil run --board native --firmware src/main.c --firmware src/uart.c   your own C firmware
An array of tables ([[faults.ir_bias]] in the file) is one --set of a TOML array of
inline tables, as above; docs/configuration.md lists every key."""


@main.command(epilog=_RUN_EPILOG)
@click.argument("config", type=click.Path(dir_okay=False), default="bench.toml")
@click.option("--set", "overrides", multiple=True, metavar="SECTION.KEY=VALUE",
              help="Override one configuration value (repeatable), e.g. gps.pos_noise_m=2; VALUE is TOML "
              "(see the examples below).")
@click.option("--out", type=click.Path(file_okay=False), callback=not_empty,
              help="Run directory (default: output.dir/<timestamp>).")
@click.option("--board", "board_kind", type=click.Choice(["emulated", "serial", "model", "native"]),
              help="Override board.kind.")
@click.option("--link", type=click.Choice(["pty", "memory"]), default=None,
              help="Emulated or native board: on ptys as a process of its own (default), or in this "
                   "process over memory links, same bytes (board.link).")
@click.option("--firmware", "firmware", multiple=True, metavar="SRC.c",
              help="native: a C file of your firmware (repeatable); sets board.firmware.")
@click.option("--uart0", help="uart0 port or pyserial URL of a real board.")
@click.option("--io", "io_port", help="io port of a real board's bridge (optional).")
@click.option("--baud", type=int, help="uart0 baud rate.")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON on stdout.")
@click.option("--quiet", is_flag=True, help="No progress, no summary table.")
@click.option("--progress", "progress_mode", type=click.Choice(["auto", "bar", "lines", "none"]),
              default="auto", show_default=True,
              help="auto: a bar on a terminal, else (CI, a pipe) lines; lines: 'epoch N/M' on stderr, at most "
              "one a second and about a hundred a run; none with --quiet or --json.")
@click.option("--mavlink", "mavlink_address", is_flag=False, flag_value=DEFAULT_MAVLINK_ADDRESS, default=None,
              metavar="[ADDRESS]", callback=check_mavlink_option,
              help=f"Send telemetry and truth as MAVLink to ADDRESS (pymavlink form; alone: "
              f"{DEFAULT_MAVLINK_ADDRESS}) and log it to mavlink.tlog; see docs/ground-station.md.")
@click.option("--mavlink-sysid", "mavlink_sysids", default=None, metavar="N[,M]", callback=check_sysid_option,
              help="MAVLink system ids of the telemetry and the truth vehicle (default 1,2; N alone: N and "
              "N+1), to keep clear of a real or SITL vehicle.")
@click.option("--pace", type=click.FloatRange(min=0, min_open=True), default=None, metavar="N", callback=finite,
              help="Hold an emulated run to N times real time for watching (1 = real time); same bytes.")
@click.option("--junit-xml", "junit_xml", type=click.Path(dir_okay=False),
              help="Also write the result as JUnit XML: a testcase for the board and one per criterion.")
def run(config, overrides, out, board_kind, link, firmware, uart0, io_port, baud, as_json, quiet, progress_mode,
        mavlink_address, mavlink_sysids, pace, junit_xml):
    """Run the bench described by CONFIG (default bench.toml)."""
    if junit_xml:
        _check_junit_path(junit_xml)    # a run whose report cannot be written is a usage error
    firmware_text = " ".join(shlex.quote(f) for f in firmware) if firmware else None
    layers = [*overrides, *board_layers((
        ("board.kind", "--board", board_kind), ("board.link", "--link", link),
        ("board.firmware", "--firmware", firmware_text), ("board.uart0", "--uart0", uart0),
        ("board.io", "--io", io_port), ("board.baud", "--baud", baud)))]
    cfg = _run_config(config, layers, junit_xml, as_json)
    from hil.config import ConfigError
    from hil.runner import run_bench
    signal.signal(signal.SIGTERM, _on_sigterm)
    if progress_mode == "auto":
        # A bar on a terminal; in a log (CI, a pipe) throttled lines, so that a long run
        # is seen to go on (hil/report/progress.py).
        progress_mode = ("none" if quiet or as_json else
                         "bar" if sys.stderr.isatty() and not os.environ.get("CI") else "lines")
    run_dir = _prepared_run_dir(cfg, out, quiet)
    ground_station = _ground_station(cfg, run_dir, mavlink_address, pace, mavlink_sysids)
    try:
        result = run_bench(cfg, run_dir, progress=progress_mode, on_epoch=ground_station)
    except ConfigError as exc:      # a recorded NMEA log that cannot be played
        _junit(junit_xml, {}, cfg, run_dir, str(exc), "configuration")
        _fail(str(exc), EXIT_USAGE)
    except (KeyboardInterrupt, _Interrupted):
        if ground_station is not None:
            ground_station.close("interrupted")
        from hil.rundir import write_interrupted_reports
        write_interrupted_reports(run_dir, cfg)     # the run's KML and report, of what flew
        click.echo(f"hil: interrupted; everything up to the last epoch is in {run_dir}", err=True)
        _junit(junit_xml, _summary_on_disk(run_dir), cfg, run_dir, "interrupted")
        sys.exit(EXIT_INTERRUPTED)
    if ground_station is not None:
        ground_station.close(result)
    _junit(junit_xml, result.summary, cfg, run_dir, result.error)
    _show_result(result, run_dir, as_json, quiet)
    global _outputs_closed
    _outputs_closed = True      # the run directory, the JUnit XML and the tlog are closed
    sys.exit(result.exit_code)


def _check_junit_path(junit_xml: str) -> None:
    """``--junit-xml``: its directory can be made and written, before anything flies."""
    parent = Path(junit_xml).parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        _fail(f"--junit-xml {junit_xml}: cannot create {parent}: {exc.strerror or exc}", EXIT_USAGE)
    if not os.access(parent, os.W_OK | os.X_OK):
        _fail(f"--junit-xml {junit_xml}: {parent} is not writable", EXIT_USAGE)


def _run_config(config: str, layers: list, junit_xml, as_json: bool):
    """The run's configuration; a bad one is a usage error (one line, and the JUnit and
    JSON reports say so)."""
    from hil.config import ConfigError, load_config
    try:
        return load_config(config, layers)
    except ConfigError as exc:
        error = str(exc)
    except OSError as exc:
        error = f"{config}: {exc.strerror}"
    _junit(junit_xml, {}, {"config": config}, None, error, "configuration")
    _json_refusal(as_json, error)
    _fail(error, EXIT_USAGE)


def _prepared_run_dir(cfg, out: str | None, quiet: bool) -> Path:
    """The run directory, with the last run's outputs cleared (said on stderr)."""
    from hil.rundir import RunDirError, prepare_run_dir
    run_dir = _run_dir(cfg, out)
    try:
        cleared = prepare_run_dir(run_dir)
    except RunDirError as exc:
        _fail(str(exc), EXIT_USAGE)
    if cleared and not quiet:
        click.echo(f"hil: {run_dir}: removed the last run's {len(cleared)} output files first", err=True)
    return run_dir


def _ground_station(cfg, run_dir: Path, mavlink_address, pace, sysids):
    """The on_epoch hook of --mavlink / --pace (hil/groundstation/session.py), or None."""
    if mavlink_address is None and pace is None:
        return None
    from hil.groundstation import GroundStationError
    from hil.groundstation.session import RunGroundStation
    try:
        return RunGroundStation(cfg, run_dir, mavlink_address, pace, sysids=sysids)
    except GroundStationError as exc:
        _fail(str(exc), EXIT_USAGE)


def _show_result(result, run_dir: Path, as_json: bool, quiet: bool) -> None:
    """The run's failure on stderr; the summary as JSON or as a table on stdout."""
    if result.error:
        click.echo(f"hil: board or link failure: {result.error}", err=True)
        click.echo(f"hil: outputs so far are in {run_dir}", err=True)
    if as_json:
        # Which directory it wrote, as the JUnit report says it (summary.json itself does not).
        click.echo(json.dumps({**result.summary, "run_dir": str(run_dir)}, indent=2))
    elif not quiet and "epochs" in result.summary:
        from hil.report.format import summary_text
        click.echo(summary_text(result.summary, run_dir, result.error))


def _json_refusal(as_json: bool, error: str) -> None:
    """``--json``: a refused configuration is JSON on stdout too (a script reads one
    object whatever happened), beside the one line on stderr."""
    if as_json:
        click.echo(json.dumps({"complete": False, "passed": False, "error": error, "exit_code": EXIT_USAGE}))


def _summary_on_disk(run_dir: Path) -> dict:
    try:
        return json.loads((Path(run_dir) / "summary.json").read_text())
    except (OSError, ValueError):
        return {}


def _junit(path, summary: dict, cfg_or_identity, run_dir, error, error_case: str = "board") -> None:
    """``--junit-xml``: the run's JUnit XML (hil/report/junit.py); nothing without the option."""
    if not path:
        return
    from hil.report.junit import write_run_junit
    from hil.compose import run_identity
    identity = cfg_or_identity if isinstance(cfg_or_identity, dict) else run_identity(cfg_or_identity)
    try:
        write_run_junit(path, summary, identity, run_dir, error, error_case)
    except OSError as exc:
        click.echo(f"hil: cannot write {path}: {exc.strerror or exc}", err=True)


@main.command()
@click.option("--airspeed", type=float, default=27.88, show_default=True, help="Airspeed (m/s).")
@click.option("--altitude", type=float, default=992.0, show_default=True,
              help="Altitude, m MSL (the bench's NED origin is at sea level). It only places the state: the air "
              "density is the airframe's constant.")
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def trim(airspeed, altitude, as_json):
    """Steady level wings-level trim of the Aerosonde."""
    from hil.dynamics.trim import trim as trim_aircraft
    try:
        result = trim_aircraft(airspeed, altitude_m=altitude)
    except ValueError as exc:
        _fail(str(exc), EXIT_USAGE)
    data = result.to_json_dict()
    if as_json:
        click.echo(json.dumps(data))
    else:
        for key, value in data.items():
            click.echo(f"{key:14s} {value:10.4f}")


@main.command()
@click.argument("run_dir", type=click.Path(exists=True, file_okay=False))
def plot(run_dir):
    """Redraw the plots and report.html of a run directory."""
    from hil.report.html import write_report
    from hil.report.plots import PlotError, plot_run
    try:
        paths = plot_run(Path(run_dir))
    except PlotError as exc:
        _fail(f"plot: {exc}", EXIT_USAGE)
    for path in paths:
        click.echo(str(path))
    click.echo(str(write_report(Path(run_dir))))


def entry() -> None:
    """The ``hil`` console script: :func:`main` with every ending turned into an exit code
    and one line (an interrupt at any moment included, even during start-up)."""
    prefer_one_blas_thread(os.environ)
    try:
        _entry()
    except SystemExit as exc:
        _leave(exc.code)
    _leave(0)


def prefer_one_blas_thread(environ) -> None:
    """One BLAS thread for this process and its children, unless the user chose another
    number: set before numpy is imported. The bench's products are 3 x 3 matrices by a
    few points, where a pool only costs: its start when numpy is imported (a few ms) and
    its threads' spinning after each product, on the core the board process needs."""
    from hil.report.plot_worker import ONE_BLAS_THREAD
    for name, value in ONE_BLAS_THREAD.items():
        environ.setdefault(name, value)


#: Set by a command that has closed every file it wrote (``hil run``), so that its process
#: may leave without the interpreter's teardown (:func:`_leave`).
_outputs_closed = False
#: The exit status :func:`_leave_after_exit_handlers` leaves with; None: the ordinary exit.
_quick_exit_code: int | None = None


def _leave(code) -> None:
    """``sys.exit(code)``; but a process that has loaded numba (a long run, a sweep), or
    whose command has closed its outputs, leaves once the exit handlers have run and the
    standard streams are flushed, without the interpreter's teardown (every module and
    object freed one by one; LLVM's objects too, with numba): some 0.13 s with numba and
    20-40 ms after a plain ``hil run``, a tenth of the whole command. Nothing it would do
    is wanted: the commands close what they write, and the exit handlers (temporary
    directories, logging) still run, through the ordinary ``sys.exit``."""
    global _quick_exit_code
    if "numba" in sys.modules or _outputs_closed:
        _quick_exit_code = 0 if code is None else 1 if isinstance(code, str) else code
    sys.exit(code)


def _leave_after_exit_handlers() -> None:
    """The last exit handler (registered before any other, so run after all of them):
    flush the standard streams and leave with :data:`_quick_exit_code`, if set."""
    if _quick_exit_code is None:
        return
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(_quick_exit_code)


# Registered as this module is imported, before the modules a command imports register
# theirs: exit handlers run last registered first.
atexit.register(_leave_after_exit_handlers)


def _entry() -> None:
    signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        main(standalone_mode=False)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except click.ClickException as exc:
        exc.show()
        sys.exit(exc.exit_code)
    except (KeyboardInterrupt, _Interrupted, click.Abort):
        click.echo("hil: interrupted", err=True)
        sys.exit(EXIT_INTERRUPTED)
    except BrokenPipeError:
        # The reader of our output went away (`| head`): nothing left to tell anyone.
        _quiet_exit(0)
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        if full_disk(exc):
            _quiet_exit(EXIT_OUTPUT, f"hil: {where}{exc.strerror or exc}: an output did not fit "
                        "(what was written before stays)")
        _quiet_exit(EXIT_USAGE, f"hil: {where}{exc.strerror or exc}")
    except Exception as exc:
        if os.environ.get("HIL_DEBUG"):
            raise
        _quiet_exit(EXIT_INTERNAL, f"hil: internal error: {type(exc).__name__}: {exc} "
                    "(a defect of the bench; HIL_DEBUG=1 shows the traceback)")


def _quiet_exit(code: int, message: str = "") -> None:
    """Exit even when stdout is gone (EPIPE, ENOSPC): flushing it again would raise."""
    if message:
        try:
            click.echo(message, err=True)
        except OSError:
            pass
    try:
        sys.stdout.flush()
    except OSError:
        pass
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    sys.exit(code)
