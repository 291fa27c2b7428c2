"""``hil telemetry``: decode a uart0 TX capture, or listen to the radio modem live."""
from __future__ import annotations

import csv
import datetime
import json
import math
import shutil
import os
import sys
from pathlib import Path

import click
import serial

from hil.groundstation.address import DEFAULT_MAVLINK_ADDRESS, check_mavlink_option, check_sysid_option
from hil.groundstation.clock import SystemClock
from hil.telemetry import (CALIBRATION_COLUMNS, FRAMINGS, RECORD_COLUMNS, Calibration,
                           PlausibilityChecker, Record, TelemetryDecoder)

CHUNK_BYTES = 65536
COLUMNS = ("kind",) + RECORD_COLUMNS + CALIBRATION_COLUMNS + ("flags",)
"""CSV header: one row per item; calibration rows leave the record columns empty."""

EXIT_BAD_INPUT = 2
EXIT_NO_RECORDS = 1
EXIT_INTERRUPTED = 130  # 128 + SIGINT, the shell convention

CLOCK = SystemClock()
"""Wall clock of the MAVLink replay and link upkeep (tests put a simulated one here)."""

PROGRESS_S = 5.0
"""A long decode or replay says how far it is on stderr at most this often (s of wall clock)."""


class _Progress:
    """``capture.bin: 34 % read (34.0 of 100.0 MB), 12345 records`` on stderr, at most once
    per :data:`PROGRESS_S`: a large capture or a paced replay is seen to go on."""

    def __init__(self, name: str, total_bytes: int | None, dec: TelemetryDecoder):
        self.name, self.total, self.dec = name, total_bytes, dec
        self._last = CLOCK.monotonic()

    def tick(self, replayed: int | None = None) -> None:
        now = CLOCK.monotonic()
        if now - self._last < PROGRESS_S:
            return
        self._last = now
        read_mb = self.dec.stream_offset / 1e6
        where = (f"{100.0 * self.dec.stream_offset / self.total:.0f} % read ({read_mb:.1f} of "
                 f"{self.total / 1e6:.1f} MB)" if self.total else f"{read_mb:.1f} MB read")
        sent = "" if replayed is None else f", {replayed} of them sent over MAVLink"
        click.echo(f"{self.name}: {where}, {self.dec.counters.records} records{sent}", err=True)

_framing_option = click.option(
    "--framing", type=click.Choice(("auto",) + FRAMINGS), default="auto", show_default=True,
    help="Record framing: the listing's NUL bytes, the thesis Table 7.1 sentence, or either.")
_hemisphere_options = [
    click.option("--lat-hemisphere", type=click.Choice(("N", "S")), default="N", show_default=True,
                 help="Hemisphere assumed for the unsigned latitude the board sends."),
    click.option("--lon-hemisphere", type=click.Choice(("W", "E")), default="W", show_default=True,
                 help="Hemisphere assumed for the unsigned longitude (W comes out negative)."),
]


def _with_hemispheres(fn):
    for opt in reversed(_hemisphere_options):
        fn = opt(fn)
    return fn


# Ground station (docs/ground-station.md): MAVLink out, its tlog, the IR assumption.
_mavlink_options = [
    click.option("--mavlink", "mavlink_address", is_flag=False, flag_value=DEFAULT_MAVLINK_ADDRESS,
                 default=None, metavar="[ADDRESS]", callback=check_mavlink_option,
                 help=f"Send the records as MAVLink to ADDRESS (pymavlink form; alone: {DEFAULT_MAVLINK_ADDRESS})."),
    click.option("--tlog", "tlog_path", type=click.Path(dir_okay=False), default=None,
                 help="tlog of everything sent over MAVLink (default: decode, CAPTURE's name with .tlog in "
                 "the current directory; listen, beside the raw capture)."),
    click.option("--mavlink-sysid", "mavlink_sysid", default=None, metavar="N", callback=check_sysid_option,
                 help="MAVLink system id of the telemetry vehicle (default 1)."),
    click.option("--ir-voffset-v", type=float, default=1.6, show_default=True,
                 help="IR pairs' neutral output assumed for the MAVLink attitude (V; eq. 4.1)."),
]


def _with_mavlink(fn):
    for opt in reversed(_mavlink_options):
        fn = opt(fn)
    return fn


def _open_ground_station(address, tlog_path, voffset_v, context, sysids):
    """The MAVLink bridge and its feed (pymavlink is imported here), or exit 2 saying why.
    The tlog is stamped with the wall clock when each packet goes out."""
    from hil.groundstation import GroundStationError
    from hil.groundstation.attitude import IrCalibration
    from hil.groundstation.session import TelemetryFeed, open_bridge, telemetry_params
    cal = IrCalibration(roll_voffset_v=voffset_v, pitch_voffset_v=voffset_v)
    try:
        bridge = open_bridge(address, Path(tlog_path), clock=CLOCK, stamp_us=lambda: round(CLOCK.time() * 1e6),
                             calibration=cal, params=telemetry_params(cal),
                             mission=context.mission() if context else [],
                             home_alt_msl_m=context.ground_alt_msl_m if context else None, sysids=sysids)
    except GroundStationError as exc:
        _fail(str(exc))
    return bridge, TelemetryFeed(bridge, context)


def _capture_date(date_text, context, capture):
    """The UTC date of a capture's GPS times: --date, the run's start, the file's time."""
    if date_text:
        try:
            return datetime.date.fromisoformat(date_text)
        except ValueError:
            _fail(f"--date {date_text!r}: expected YYYY-MM-DD")
    if context is not None and context.start_utc is not None:
        return context.start_utc.date()
    try:
        mtime = os.stat(capture).st_mtime if capture != "-" else CLOCK.time()
    except OSError:
        mtime = CLOCK.time()
    return datetime.datetime.fromtimestamp(mtime, datetime.timezone.utc).date()


def _item_dict(item: Record | Calibration, flags: tuple[str, ...]) -> dict:
    cols = RECORD_COLUMNS if item.kind == "record" else ("offset",) + CALIBRATION_COLUMNS
    d: dict[str, object] = {"kind": item.kind}
    d.update((name, getattr(item, name)) for name in cols)
    if item.kind == "record":
        d["flags"] = list(flags)
    return d


def _csv_cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return ";".join(value)
    return str(value)  # floats: shortest repr that round-trips; NaN -> "nan"


def _json_value(value):
    # JSON has no NaN; the command fields are never missing, so null there means NaN.
    return None if isinstance(value, float) and math.isnan(value) else value


class _Sink:
    """Checks records for plausibility and writes decoded items as CSV or JSON lines,
    flushing after each item; ``on_item(item, flags)`` sees each one too."""

    def __init__(self, stream, fmt: str, on_item=None):
        self.stream, self.fmt, self.on_item = stream, fmt, on_item
        self.checker = PlausibilityChecker()
        self.flagged = 0
        if fmt == "csv":
            self._writer = csv.DictWriter(stream, COLUMNS, lineterminator="\n", restval="")
            self._writer.writeheader()
            stream.flush()

    def write(self, item, flags):
        d = _item_dict(item, flags)
        if self.fmt == "csv":
            self._writer.writerow({k: _csv_cell(v) for k, v in d.items()})
        else:
            self.stream.write(json.dumps({k: _json_value(v) for k, v in d.items()},
                                         allow_nan=False) + "\n")
        self.stream.flush()

    def emit(self, items) -> None:
        for item in items:
            flags = self.checker.check(item) if item.kind == "record" else ()
            self.flagged += bool(flags)
            self.write(item, flags)
            if self.on_item is not None:
                self.on_item(item, flags)


def _summary(dec: TelemetryDecoder, flagged: int) -> str:
    c = dec.counters
    return (f"{c.records} records, {c.calibrations} calibration packets, "
            f"{c.rejected_spans} rejected spans ({c.rejected_bytes} bytes), {c.resyncs} resyncs, "
            f"{flagged} records flagged implausible, {dec.stream_offset} bytes read")


@click.group("telemetry")
def telemetry():
    """Decode the flight computer's radio-modem telemetry (uart0 TX)."""


class _Replay:
    """The decoded items sent on over MAVLink at the capture's pace (``--speed``), each
    at its record's GPS time; counts the records sent."""

    def __init__(self, gs, feed, speed: float):
        from hil.groundstation.clock import Pacer
        from hil.groundstation.session import ReplayTime
        self.gs, self.feed = gs, feed
        self.time, self.pacer = ReplayTime(), Pacer(speed, CLOCK, idle=gs.service)
        self.sent = 0

    def send(self, item, flags) -> int:
        """Wait for the item's time, send it; returns the records sent so far."""
        t_s = self.time.of(item)
        self.pacer.wait_until(t_s)
        self.feed.item(item, t_s, flags)
        self.sent += item.kind == "record"
        return self.sent


def _check_kml_target(kml_path: str) -> None:
    """Exit 2 unless the KML's directory is writable. Checked before the decoding prints
    anything: a KML that cannot be written is a usage error, not a failure after the
    whole CSV. (Nothing is created here.)"""
    parent = Path(kml_path).parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        _fail(f"cannot write {kml_path}: {parent} is not a writable directory")


def _open_capture(capture: str, name: str):
    """The capture as a binary stream (stdin for '-'), or exit 2 saying why not."""
    try:
        return sys.stdin.buffer if capture == "-" else open(capture, "rb")
    except OSError as exc:
        _fail(f"cannot read capture {name}: {exc.strerror or exc}")


def _capture_size(stream, capture: str) -> int | None:
    """The capture's size in bytes when it is a file that has one (for the progress)."""
    try:
        return (os.fstat(stream.fileno()).st_size if capture != "-" else None) or None
    except (OSError, ValueError):
        return None


def _decode_to_stdout(stream, name: str, dec: TelemetryDecoder, fmt: str, on_item, progress: _Progress,
                      replay: _Replay | None) -> _Sink:
    """Decode the capture a chunk at a time onto stdout, the progress said as it goes;
    a reader of stdout that goes away (``| head``) ends the process quietly, a stdout
    that cannot be written ends it with exit 2."""
    try:
        sink = _Sink(sys.stdout, fmt, on_item=on_item)
        while True:
            try:
                chunk = stream.read(CHUNK_BYTES)
            except OSError as exc:
                _fail(f"cannot read capture {name} at byte {dec.stream_offset}: {exc.strerror or exc}")
            if not chunk:
                break
            sink.emit(dec.feed(chunk))
            progress.tick(replay.sent if replay is not None else None)
        sink.emit(dec.flush())
    except BrokenPipeError:
        # The reader of our output went away (`| head`): not an error of the capture.
        sys.stderr.close()
        os._exit(0)
    except OSError as exc:
        click.echo(f"error: cannot write the decoded records to stdout: {exc.strerror or exc}", err=True)
        os._exit(EXIT_BAD_INPUT)   # stdout cannot take even the interpreter's last flush
    return sink


def _write_kml(kml_path: str, records: list[Record], date_text, context, capture: str, name: str) -> None:
    """The telemetry track as KML, with the run's waypoints and truth when the capture
    is in a run directory; exit 2 when it cannot be written."""
    from hil.groundstation.kml import write_flight_kml
    try:
        write_flight_kml(kml_path, records, _capture_date(date_text, context, capture), context,
                         Path(capture).parent if context else None,
                         name=context.name if context and context.name else Path(name).name)
    except OSError as exc:
        _fail(f"cannot write {kml_path}: {exc.strerror or exc}")
    click.echo(f"{name}: wrote {kml_path}", err=True)


@telemetry.command()
@click.argument("capture", type=click.Path(dir_okay=False, allow_dash=True))
@click.option("--format", "fmt", type=click.Choice(("csv", "jsonl")), default="csv",
              show_default=True, help="Output format, written to stdout.")
@_framing_option
@_with_hemispheres
@_with_mavlink
@click.option("--speed", type=click.FloatRange(min=0), default=1.0, show_default=True,
              help="MAVLink replay at N times the capture's pace (a record a second); 0: at once.")
@click.option("--kml", "kml_path", type=click.Path(dir_okay=False), default=None,
              help="Also write a KML (gx:Track) of the telemetry track to this file.")
@click.option("--date", "date_text", default=None, metavar="YYYY-MM-DD",
              help="UTC date of the GPS times, for the KML (default: the run's, else the file's).")
def decode(capture, fmt, framing, lat_hemisphere, lon_hemisphere, mavlink_address, tlog_path, mavlink_sysid,
           ir_voffset_v, speed, kml_path, date_text):
    """Decode CAPTURE (raw uart0 TX bytes; '-' for stdin) to CSV or JSON lines.

    A summary goes to stderr. Exit status: 0 with records, 1 if no record was found,
    2 if the capture is empty or unreadable. A capture in a run directory also gives the
    MAVLink mission and the KML the run's waypoints, truth and date.
    """
    dec = TelemetryDecoder(framing, lat_hemisphere, lon_hemisphere)
    name = "stdin" if capture == "-" else capture
    if kml_path is not None:
        _check_kml_target(kml_path)
    stream = _open_capture(capture, name)
    with stream:   # closed on every exit, a failed MAVLink start included
        context = None    # the run directory the capture sits in, if any
        if capture != "-" and (mavlink_address is not None or kml_path is not None):
            from hil.groundstation.context import RunContext
            context = RunContext.from_run_dir(Path(capture).parent)
        records: list[Record] = []
        replay = None
        if mavlink_address is not None:
            if tlog_path is None:
                # In the current directory: a capture's own directory (a run's) is left as it was.
                tlog_path = "stdin.tlog" if capture == "-" else Path(capture).with_suffix(".tlog").name
            gs, feed = _open_ground_station(mavlink_address, tlog_path, ir_voffset_v, context, mavlink_sysid)
            replay = _Replay(gs, feed, speed)
        progress = _Progress(name, _capture_size(stream, capture), dec)

        def on_item(item, flags):
            if kml_path is not None and item.kind == "record":
                records.append(item)
            if replay is not None:
                progress.tick(replay.send(item, flags))
        sink = _decode_to_stdout(stream, name, dec, fmt, on_item, progress, replay)
    if replay is not None:
        replay.gs.close(f"end of capture: {dec.counters.records} records")
        click.echo(f"{name}: MAVLink to {mavlink_address}; wrote {tlog_path}", err=True)
    if dec.stream_offset == 0:
        _fail(f"capture {name} is empty (0 bytes)")
    if kml_path is not None:
        _write_kml(kml_path, records, date_text, context, capture, name)
    click.echo(f"{name}: {_summary(dec, sink.flagged)}", err=True)
    if dec.counters.records == 0:
        click.echo(f"error: no telemetry records found in {name} (framing {framing}): is it a "
                   f"uart0 TX capture at the right baud rate?", err=True)
        sys.exit(EXIT_NO_RECORDS)


def _fail(message: str):
    click.echo(f"error: {message}", err=True)
    sys.exit(EXIT_BAD_INPUT)


def _view_line(dec: TelemetryDecoder, item, flags) -> str:
    c = dec.counters
    head = f"rec {c.records} cal {c.calibrations} rej {c.rejected_spans} | "
    if item.kind == "calibration":
        body = f"calibration vmax {item.vmax_code} = {item.vmax_v:.3f} V"
    else:
        def num(v, spec):
            return "-" if v is None else format(v, spec)
        body = (f"{item.gps_time or '------'} {num(item.lat_deg, '.5f')} {num(item.lon_deg, '.5f')} "
                f"{num(item.alt_msl_m, '.1f')} m crs {num(item.course_deg, '.0f')} "
                f"gs {num(item.ground_speed_kmh, '.1f')} km/h "
                f"cmd p {item.pitch_cmd_deg:.2f} r {item.roll_cmd_deg:.2f}")
        if flags:
            body += " [" + ",".join(flags) + "]"
    width = shutil.get_terminal_size((100, 24)).columns - 1
    return (head + body)[:width].ljust(width)


def _capture_files(out: Path, link):
    """The raw capture and its CSV in ``out``, named by the UTC time now, opened:
    (raw path, CSV path, raw file, CSV file); exit 2, the port closed, when they cannot be."""
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    raw_path, csv_path = out / f"uart0-{stamp}.bin", out / f"uart0-{stamp}.csv"
    try:
        out.mkdir(parents=True, exist_ok=True)
        raw, csv_file = open(raw_path, "wb"), open(csv_path, "w", newline="")
    except OSError as exc:
        link.close()
        _fail(f"--out {out}: cannot write the capture there: {exc.strerror or exc}")
    return raw_path, csv_path, raw, csv_file


def _read_port(link, port: str, count: int | None, dec: TelemetryDecoder, raw, sink: _Sink,
               gs, t0: float) -> tuple[bool, bool]:
    """Read the port until ``count`` records, Ctrl-C or a port error, each chunk written
    raw and decoded as it comes; the decoder and the MAVLink bridge ``gs`` (if any, its
    times from ``t0``) closed at the end. Returns (interrupted, port error)."""
    interrupted, port_error = False, False
    try:
        while count is None or dec.counters.records < count:
            chunk = link.read(max(1, link.in_waiting))
            if gs is not None:
                gs.service(CLOCK.monotonic() - t0)
            if chunk:
                raw.write(chunk)
                raw.flush()
                sink.emit(dec.feed(chunk))
    except KeyboardInterrupt:
        interrupted = True
    except serial.SerialException as exc:
        click.echo(f"\nerror: reading {port} at byte {dec.stream_offset}: {exc}", err=True)
        port_error = True
    finally:
        sink.emit(dec.flush())
        if gs is not None:
            gs.close(f"telemetry listener stopped: {dec.counters.records} records")
    return interrupted, port_error


@telemetry.command()
@click.option("--port", required=True, help="Serial port or pyserial URL (pty path, loop://, ...).")
@click.option("--baud", type=int, default=9600, show_default=True, help="Baud rate (thesis 7.2: 9600).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=".", show_default=True,
              help="Directory for the raw capture (.bin) and the decoded CSV.")
@click.option("--count", type=click.IntRange(min=1), default=None,
              help="Stop after this many records (default: until Ctrl-C).")
@_framing_option
@_with_hemispheres
@_with_mavlink
def listen(port, baud, out_dir, count, framing, lat_hemisphere, lon_hemisphere, mavlink_address, tlog_path,
           mavlink_sysid, ir_voffset_v):
    """Listen to the radio modem on PORT, writing the raw bytes and decoded CSV as they come.

    On a terminal a one-line view is updated per record. Ctrl-C stops cleanly (files
    flushed and closed, exit status 130).
    """
    try:
        link = serial.serial_for_url(port, baudrate=baud, timeout=0.2)
    except (serial.SerialException, ValueError) as exc:
        _fail(f"cannot open port {port}: {exc}")
    raw_path, csv_path, raw, csv_file = _capture_files(Path(out_dir), link)
    dec = TelemetryDecoder(framing, lat_hemisphere, lon_hemisphere)
    view = sys.stdout
    gs, t0 = None, 0.0
    if mavlink_address is not None:
        tlog_path = tlog_path or str(raw_path.with_suffix(".tlog"))
        gs, feed = _open_ground_station(mavlink_address, tlog_path, ir_voffset_v, None, mavlink_sysid)
        t0 = CLOCK.monotonic()

    def show(item, flags):
        if gs is not None:
            feed.item(item, CLOCK.monotonic() - t0, flags)
        if view.isatty():
            view.write("\r" + _view_line(dec, item, flags))
            view.flush()
    with link, raw, csv_file:
        sink = _Sink(csv_file, "csv", on_item=show if view.isatty() or gs is not None else None)
        interrupted, port_error = _read_port(link, port, count, dec, raw, sink, gs, t0)
    if view.isatty():
        view.write("\n")
    click.echo(f"{port}: {_summary(dec, sink.flagged)}; wrote {raw_path} and {csv_path}"
               + (f"; MAVLink to {mavlink_address}, {tlog_path}" if gs is not None else ""), err=True)
    if interrupted:
        sys.exit(EXIT_INTERRUPTED)
    if port_error:
        sys.exit(EXIT_BAD_INPUT)
