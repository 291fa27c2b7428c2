"""The run directory: every file written as the run goes and flushed each epoch.

A run that is killed or fails keeps everything up to its last epoch: CSV rows and raw
captures are flushed at every epoch, and ``summary.json`` is rewritten atomically
(write, then rename) with ``"complete": false`` until the end. Rows and io.log lines
are gathered in memory during an epoch and written in one go at its end: a few large
writes instead of thousands of small ones, and nothing kept once written.
"""
from __future__ import annotations

import csv
import itertools
import json
import math
import os
from pathlib import Path
from typing import NamedTuple

from hil.loop.rows import STATE_COLUMN_SPECS
from hil.outfiles import open_output
from hil.report.gpx import TRACK_GPX, GpxTrack, UtcClock


class EpochRow(NamedTuple):
    """One row of ``epochs.csv`` (one per GPS epoch, 1 Hz); the columns are the fields.

    Truth is taken at the fix instant, the board's answers during the epoch. None is an
    empty cell (no fix, no record, no io link); floats are written in their shortest
    exact form.
    """
    t_s: float
    fix_sent: int
    gps_lat_deg: float | None
    gps_lon_deg: float | None
    gps_alt_msl_m: float | None
    gps_course_deg: float | None
    gps_speed_kmh: float | None
    waypoint_index: int
    cross_track_m: float
    path_distance_m: float
    course_desired_deg: float
    alt_desired_m: float
    north_m: float
    east_m: float
    course_deg: float
    alt_msl_m: float
    phi_deg: float
    theta_deg: float
    pitch_cmd_dac_deg: float | None = None
    roll_cmd_dac_deg: float | None = None
    pitch_cmd_tlm_deg: float | None = None
    roll_cmd_tlm_deg: float | None = None
    dac_minus_tlm_pitch_deg: float | None = None
    dac_minus_tlm_roll_deg: float | None = None
    tlm_records: int = 0
    tlm_lat_deg: float | None = None
    tlm_lon_deg: float | None = None
    tlm_alt_msl_m: float | None = None
    tlm_course_deg: float | None = None
    tlm_ground_speed_kmh: float | None = None
    tlm_ir_roll_code: int | None = None
    tlm_ir_pitch_code: int | None = None
    tlm_ir_yaw_code: int | None = None
    tlm_pressure_code: int | None = None
    tlm_gps_time: str | None = None
    findings: int = 0
    faults: str = ""
    pilot_switch: int | None = None     # the safety pilot's switch (1 on, 0 off), with a pilot
    pilot_line: int | None = None       # the F2012's line to the board at the fix


EPOCH_COLUMNS = list(EpochRow._fields)

#: Truth at ``output.states_rate_hz``, each column with the printf format it is written
#: in: declared once, with its unit, by :class:`hil.loop.rows.StateRow`.
STATE_FORMATS = {name: column.fmt for name, column in STATE_COLUMN_SPECS.items()}
STATE_COLUMNS = list(STATE_FORMATS)
_STATE_LINE = ",".join(STATE_FORMATS.values()) + "\r\n"
_T, _ALT, _LAT, _LON = (STATE_COLUMNS.index(c) for c in ("t_s", "alt_msl_m", "lat_deg", "lon_deg"))


def json_safe(value):
    """Replace NaN/inf floats (not JSON) by None, recursively."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def write_json_atomic(path: Path, data) -> None:
    """Write JSON so that a reader never sees a half-written file."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    text = json.dumps(json_safe(data), indent=2, allow_nan=False)
    with open_output(tmp, "w") as fh:      # a full disk names the file
        fh.write(text + "\n")
    os.replace(tmp, path)


def _log_text(line) -> bytes:
    """An io line as io.log holds it: ASCII text without its line end."""
    if isinstance(line, str):
        return line.rstrip("\n").encode("utf-8")
    if line.endswith(b"\n"):
        line = line.rstrip(b"\n")
    return line if line.isascii() else line.decode("ascii", "replace").encode("utf-8")


_NEWLINES = itertools.repeat(b"\n")


class _Discard:
    """Where a log goes that is not written (``output.logs = false``): nothing is
    written to it (the writer's calls return first), it is only flushed and closed."""

    closed = False

    def write(self, data) -> int:
        return len(data)

    def flush(self) -> None:
        pass

    def close(self) -> None:
        self.closed = True


class RunWriter:
    """Owns the files of one run directory.

    Parameters
    ----------
    run_dir : Path
        Created if missing.
    logs : bool
        False: only summary.json and epochs.csv are written (``output.logs``); the
        other calls are accepted and return before formatting anything.
    """

    def __init__(self, run_dir: Path, logs: bool = True):
        self.run_dir = Path(run_dir)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.logs = logs
        # open_output: a full disk names the file (hil/outfiles.py)
        self._epochs_fh = open_output(self.run_dir / "epochs.csv", "w", newline="")
        self._epochs = csv.writer(self._epochs_fh)
        self._epochs.writerow(EPOCH_COLUMNS)
        self._states_fh = self._log("states.csv", "w")
        if logs:
            csv.writer(self._states_fh).writerow(STATE_COLUMNS)
        self._rx = self._log("uart0-rx.bin", "wb")
        self._tx = self._log("uart0-tx.bin", "wb")
        self._io = self._log("io.log", "wb")
        self._nmea = self._log("gps.nmea", "w")
        self._files = [self._epochs_fh, self._states_fh, self._rx, self._tx, self._io, self._nmea]
        self.io_tick = 0   # the clock value stamped on io.log lines
        self._io_pending: list = []   # (tick, direction, lines) not yet written
        self._track: GpxTrack | None = None
        self._utc: UtcClock | None = None

    def _log(self, name: str, mode: str):
        if not self.logs:
            return _Discard()
        if "b" in mode:
            return open_output(self.run_dir / name, mode)
        return open_output(self.run_dir / name, mode, newline="")

    # -- epochs.csv --------------------------------------------------------------------
    # The csv module writes None as an empty cell and a float as repr() does: the
    # shortest text that reads back to the same float, "nan" for NaN.
    def epoch_row(self, row: EpochRow) -> None:
        self._epochs.writerow(row)

    # -- states.csv and the track --------------------------------------------------------
    def begin_track(self, start, waypoints_lat_lon, name: str) -> None:
        """Stream ``track.gpx`` along with ``states.csv`` from now on.

        Parameters
        ----------
        start : datetime.datetime
            UTC time of t = 0 (naive).
        waypoints_lat_lon : list of [lat_deg, lon_deg]
        name : str
            The track's name (the scenario).
        """
        if not self.logs:
            return
        from hil.report.gpx import named_waypoints
        self._utc = UtcClock(start)
        self._track = GpxTrack(self.run_dir / TRACK_GPX, named_waypoints(waypoints_lat_lon), name)

    def state_rows(self, rows: list[tuple]) -> None:
        """Write states.csv rows, each a tuple in :data:`STATE_COLUMNS` order, all of
        them in one formatting operation; the track gets the same points."""
        if not rows or not self.logs:
            return
        flat: list[float] = [v for row in rows for v in row]
        self._states_fh.write((_STATE_LINE * len(rows)) % tuple(flat))
        if self._track is not None and self._utc is not None:
            # The track holds what states.csv says (the values as rounded there), as if
            # it had been read back from the file.
            utc = self._utc
            self._track.add([(utc(float("%.4f" % r[_T])), float("%.9f" % r[_LAT]), float("%.9f" % r[_LON]),
                              float("%.4f" % r[_ALT])) for r in rows])

    def state_row(self, row: dict) -> None:
        """One states.csv row given as a dict of :data:`STATE_COLUMNS`."""
        self.state_rows([tuple(row[c] for c in STATE_COLUMNS)])

    # -- captures ------------------------------------------------------------------------
    def uart0_rx(self, data: bytes) -> None:
        """Bytes as they went onto the wire to the board (after any injected faults)."""
        if self.logs:
            self._rx.write(data)

    def uart0_tx(self, data: bytes) -> None:
        """Bytes as they arrived from the board."""
        if self.logs:
            self._tx.write(data)

    def io_line(self, direction: str, text) -> None:
        """Log io lines, ``direction`` ``>`` (to the board) or ``<``: one line (str or
        bytes) or a list of them, stamped with the current :attr:`io_tick`."""
        if not self.logs:
            return
        lines = text if isinstance(text, list) else [text]
        if lines:
            self._io_pending.append((self.io_tick, direction, lines))

    def _write_io(self) -> None:
        pending, self._io_pending = self._io_pending, []
        out = []
        for tick, direction, lines in pending:
            prefix = b"%d %s " % (tick, direction.encode())
            sep = b"\n" + prefix
            # The usual case, lines of ASCII bytes, without a call per line: stripped in
            # one map, the ASCII test done once on the joined text (the prefix is ASCII).
            try:
                body = sep.join(map(bytes.rstrip, lines, _NEWLINES))
                ascii_bytes = body.isascii()
            except TypeError:     # a str or bytearray line
                ascii_bytes = False
            if not ascii_bytes:
                body = sep.join(map(_log_text, lines))
            out.append(prefix + body + b"\n")
        self._io.write(b"".join(out))

    def nmea(self, sentence: str) -> None:
        """One sentence per line, as sent (CR LF kept), for other NMEA tools."""
        if self.logs:
            self._nmea.write(sentence if sentence.endswith("\n") else sentence + "\r\n")

    # -- the rest ------------------------------------------------------------------------
    def write_summary(self, summary: dict) -> None:
        write_json_atomic(self.run_dir / "summary.json", summary)

    def flush_states(self) -> None:
        self._states_fh.flush()

    def flush(self) -> None:
        if self._io_pending:
            self._write_io()
        for fh in self._files:
            fh.flush()

    def close(self) -> None:
        """Flush and close every file; the track is ended and moved into place."""
        if self._io_pending and not self._io.closed:
            self._write_io()
        for fh in self._files:
            if not fh.closed:
                fh.flush()
                fh.close()
        if self._track is not None:
            self._track.close()
