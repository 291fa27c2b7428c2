"""Decode the flight computer's radio-modem downlink (uart0 TX) into typed records.

The board sends, once, a calibration packet and then one 98-byte record per GPS fix
(thesis section 7.2, Table 7.1; field offsets from the firmware's ``constructOutput``,
``addADCtoOutput`` and ``addCommandstoOutput``). There is no checksum: framing relies on
fixed separator bytes, the constant airspeed text at offset 33 and a strict format for
every field. See ``docs/telemetry.md`` for the formats and the resynchronisation rules.

``TelemetryDecoder`` is a streaming decoder: feed it bytes in any chunking and it returns
the same records. ``PlausibilityChecker`` flags records that frame correctly but whose
content is unlikely (a flipped digit can pass the format checks).
"""
from __future__ import annotations

import functools
import math
import operator
import re
from array import array
from dataclasses import dataclass, field
from typing import Callable, Iterator, cast

# --- constants, each with its source ------------------------------------------------------

RECORD_LEN = 98
"""``char output[98]``, all bytes sent by ``sendOutput2Ground`` (listing, Appendix C)."""

CAL_LEN = 10
"""``C``, ``,``, five digit characters, ``*``, CR, LF (``ADC12ISR`` in the listing)."""

AVCC_V = 3.3
"""A1..A3 are converted against AVcc = 3.3 V (``ADC12MCTL1..3``; thesis Table 7.1)."""

VREF_A0_V = 2.5
"""A0 (pressure) is converted against the internal 2.5 V reference (``SREF_1``, ``REF2_5V``)."""

ADC_FULL_SCALE_CODE = 4095
"""12-bit ADC12 of the MSP430F149."""

AIRSPEED_PLACEHOLDER = b"12.345"
"""``airspeedTest``: the firmware sends this constant in the airspeed field (Table 7.1 <6>:
"not currently implemented")."""

FRAMINGS = ("listing", "table-7.1")
"""``listing``: the Appendix C firmware, framing bytes never written (0x00).
``table-7.1``: the framed sentence of thesis Table 7.1 (a non-default firmware build)."""

SEPARATOR_OFFSETS = (0, 1, 4, 12, 16, 24, 32, 39, 43, 50, 56, 62, 68, 75, 82, 89, 95, 96, 97)
"""Bytes of ``output[]`` that the firmware never writes."""

_TABLE_FRAME = {0: b"J", 1: b",", 95: b"*", 96: b"\r", 97: b"\n"}
FRAME_BYTES = {
    "listing": {k: b"\x00" for k in SEPARATOR_OFFSETS},
    "table-7.1": {k: _TABLE_FRAME.get(k, b",") for k in SEPARATOR_OFFSETS},
}
"""Value of each framing byte, per framing."""

TRAILER_LEN = 3
"""Bytes 95..97 carry no data; the next record may overlap them (see ``docs/telemetry.md``)."""


# --- field formats --------------------------------------------------------------------------

def _left_text(width: int, signed: bool) -> bytes:
    """Exact-width regex of a left-aligned number copied without its terminator.

    The firmware copies the receiver's characters up to the next comma over the previous
    contents and never clears the buffer, so after the number may come stale characters of
    a longer earlier value, then the buffer's initial NULs. The field therefore starts with
    a digit (or ``-`` and a digit), continues with ``[-.0-9]`` and ends in NULs; or it is
    all NULs (nothing received yet).
    """
    head = rb"(?=-?\d)" if signed else rb"(?=\d)"
    cls = rb"[-.0-9]" if signed else rb"[.0-9]"
    alts = [head + cls + b"{%d}" % k + b"\x00" * (width - k) for k in range(width, 0, -1)]
    return b"|".join(alts + [b"\x00{%d}" % width])


# itoa into a space-filled buffer, copied mirrored: right-aligned, no leading zeros.
_RIGHT_INT5 = rb"[1-9]\d{4}| [1-9]\d{3}|  [1-9]\d\d|   [1-9]\d|    \d"
# snprintf(s, 6, "%f", x): six decimals cut to five characters and NUL; "nan"/"inf" are
# shorter, so byte 4 keeps a character of the previous value and byte 5 its NUL.
_CMD6 = (rb"(?=-?\d+(?:\.\d*)?\x00)[-.0-9]{5}\x00"
         rb"|(?:[nN][aA][nN]|[iI][nN][fF])\x00[-.0-9\x00]\x00"
         rb"|-(?:[nN][aA][nN]|[iI][nN][fF])\x00\x00")
_MINUTES7 = rb"[0-5]\d\.\d{4}|\x00{7}"
_HHMMSS = rb"(?:[01]\d|2[0-3])[0-5]\d(?:[0-5]\d|60)|\x00{6}"

_NUMBER_PREFIX = re.compile(rb"-?\d+(?:\.\d*)?")


def _c_number(text: bytes) -> float | None:
    """The number ``atof`` reads from a left-aligned field (stale tail ignored); None if empty."""
    m = _NUMBER_PREFIX.match(text)
    return float(m.group()) if m else None


def _int_or_none(text: bytes) -> int | None:
    return None if text[:1] == b"\x00" else int(text)


def _uint16(text: bytes) -> int:
    value = int(text)
    if value > 0xFFFF:  # itoa's argument is a 16-bit unsigned int
        raise ValueError(f"{text!r} exceeds a 16-bit unsigned int")
    return value


def _minutes(text: bytes) -> float | None:
    return None if text[:1] == b"\x00" else float(text)


def _command(text: bytes) -> float:
    return float(text.split(b"\x00", 1)[0])


def _hhmmss(text: bytes) -> str | None:
    return None if text[:1] == b"\x00" else text.decode("ascii")


@dataclass(frozen=True)
class Field:
    """One field of the 98-byte record.

    Parameters
    ----------
    name : str
        Name of the raw field.
    offset : int
        First byte in ``output[]``.
    width : int
        Bytes, including any NUL padding the firmware leaves.
    pattern : bytes
        Regex that matches exactly ``width`` bytes in every form the firmware produces.
    convert : callable
        Raw bytes -> value; may raise ``ValueError`` to reject the candidate.
    """

    name: str
    offset: int
    width: int
    pattern: bytes
    convert: Callable[[bytes], object]


FIELDS = (
    Field("lat_deg_text", 2, 2, rb"\d\d|\x00\x00", _int_or_none),
    Field("lat_min_text", 5, 7, _MINUTES7, _minutes),
    Field("lon_deg_text", 13, 3, rb"\d{3}|\x00{3}", _int_or_none),
    Field("lon_min_text", 17, 7, _MINUTES7, _minutes),
    Field("alt_msl_m", 25, 7, _left_text(7, signed=True), _c_number),
    Field("airspeed_mps", 33, 6, re.escape(AIRSPEED_PLACEHOLDER), float),
    Field("course_deg", 40, 3, _left_text(3, signed=False), _c_number),
    Field("ground_speed_kmh", 44, 6, _left_text(6, signed=False), _c_number),
    Field("ir_roll_code", 51, 5, _RIGHT_INT5, _uint16),
    Field("ir_pitch_code", 57, 5, _RIGHT_INT5, _uint16),
    Field("ir_yaw_code", 63, 5, _RIGHT_INT5, _uint16),
    Field("gps_time", 69, 6, _HHMMSS, _hhmmss),
    Field("pitch_cmd_deg", 76, 6, _CMD6, _command),
    Field("roll_cmd_deg", 83, 6, _CMD6, _command),
    Field("pressure_code", 90, 5, _RIGHT_INT5, _uint16),
)
"""The record layout as data; the parser is derived from it."""

_CONVERTERS = tuple(f.convert for f in FIELDS)

_FieldValues = tuple[int | None, float | None, int | None, float | None, float | None, float,
                     float | None, float | None, int, int, int, str | None, float, float, int]
"""What the converters of ``FIELDS`` return, in field order (the table holds them as
``Callable[[bytes], object]``, so a checker cannot follow them through it)."""

_CAL_RE = re.compile(rb"C,(" + _RIGHT_INT5 + rb")\*\r\n")


@functools.cache
def _record_regex(framing: str) -> re.Pattern[bytes]:
    """One regex for a whole record: framing literals and one group per field, in order.
    Compiled when a decoder first meets a record of that framing (a few ms each)."""
    parts, pos = [], 0
    frame = FRAME_BYTES[framing]
    for f in FIELDS:
        while pos < f.offset:
            parts.append(re.escape(frame[pos]))
            pos += 1
        parts.append(b"(" + f.pattern + b")")
        pos += f.width
    while pos < RECORD_LEN:
        parts.append(re.escape(frame[pos]))
        pos += 1
    return re.compile(b"".join(parts), re.DOTALL)


_ANCHOR_OFFSET = 33  # AIRSPEED_PLACEHOLDER sits at output[33..38]
_FRAMING_BY_BYTE32 = {FRAME_BYTES[n][32]: n for n in FRAMINGS}


# --- records --------------------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class Calibration:
    """The start-up packet: average of four A3 (vertical IR pair) codes.

    Attributes: ``offset`` (byte index in the stream), ``vmax_code`` (0..4095),
    ``vmax_v`` (volts, code * 3.3 / 4095), ``raw`` (the 10 bytes).
    """

    offset: int
    vmax_code: int
    vmax_v: float
    raw: bytes
    kind: str = "calibration"


@dataclass(frozen=True, slots=True)
class Record:
    """One telemetry record, in units.

    ``None`` marks a field the firmware had not filled yet (NULs, e.g. before the first GGA).
    ``pitch_cmd_deg`` / ``roll_cmd_deg`` may be NaN (the firmware's commands go NaN after
    its eighth waypoint switch). ``airspeed_mps`` is the firmware's constant placeholder
    (``airspeed_is_placeholder`` is True). ``gps_time`` is hhmmss, ``gps_time_s`` seconds of
    day. Hemispheres are an assumption of the decoder (the board sends unsigned values).
    """

    offset: int
    framing: str
    lat_deg: float | None
    lon_deg: float | None
    alt_msl_m: float | None
    airspeed_mps: float
    airspeed_is_placeholder: bool
    course_deg: float | None
    ground_speed_kmh: float | None
    ir_roll_code: int
    ir_pitch_code: int
    ir_yaw_code: int
    ir_roll_v: float
    ir_pitch_v: float
    ir_yaw_v: float
    pressure_code: int
    pressure_v: float
    gps_time: str | None
    gps_time_s: int | None
    pitch_cmd_deg: float
    roll_cmd_deg: float
    raw: bytes
    kind: str = "record"


RECORD_COLUMNS = tuple(n for n in Record.__slots__ if n not in ("raw", "kind"))
CALIBRATION_COLUMNS = ("vmax_code", "vmax_v")


def hemispheres(lat_deg: float, lon_deg: float) -> tuple[str, str]:
    """(lat, lon) hemisphere letters of a point (deg, east positive), for the decoder of a
    flight near it: the board sends unsigned degrees."""
    return ("S" if lat_deg < 0 else "N"), ("E" if lon_deg > 0 else "W")


def position_of(rec: Record) -> tuple[float, float, float, float]:
    """``(gps_time_s, lat_deg, lon_deg, alt_msl_m)`` of a record, NaN where it has no value
    (NULs: before the first GGA)."""
    nan = math.nan
    return (nan if rec.gps_time_s is None else float(rec.gps_time_s), nan if rec.lat_deg is None else rec.lat_deg,
            nan if rec.lon_deg is None else rec.lon_deg, nan if rec.alt_msl_m is None else rec.alt_msl_m)


class PositionLog:
    """:func:`position_of` each record of a flight, kept compact for the tracks drawn at
    its end (32 bytes a record however long the flight); iterates as the tuples."""

    def __init__(self):
        self._values = array("d")

    def add(self, rec: Record) -> None:
        self._values.extend(position_of(rec))

    def __len__(self) -> int:
        return len(self._values) // 4

    def __iter__(self) -> Iterator[tuple[float, float, float, float]]:
        v = self._values
        return zip(v[0::4], v[1::4], v[2::4], v[3::4])


def _code_to_v(code: int, ref_v: float) -> float:
    return code * ref_v / ADC_FULL_SCALE_CODE


# --- decoder --------------------------------------------------------------------------------

@dataclass
class DecoderCounters:
    """What the decoder has seen so far.

    ``good``: records + calibration packets emitted. ``rejected_spans``: maximal runs of
    bytes that belong to no emitted item. ``rejected_bytes``: their total length.
    ``resyncs``: items that follow a rejected span (the first lock on a capture that starts
    mid-record counts as one).
    """

    records: int = 0
    calibrations: int = 0
    rejected_spans: int = 0
    rejected_bytes: int = 0
    resyncs: int = 0

    @property
    def good(self) -> int:
        return self.records + self.calibrations


class TelemetryDecoder:
    """Streaming decoder of the uart0 TX byte stream.

    Parameters
    ----------
    framing : {"auto", "listing", "table-7.1"}
        Which record framing to accept; ``auto`` accepts either, record by record.
    lat_hemisphere : {"N", "S"}
        Sign given to the unsigned latitude (default N, the firmware's origin 33.5647 N).
    lon_hemisphere : {"W", "E"}
        Sign given to the unsigned longitude (default W, origin 101.878 W: west negative).
    """

    def __init__(self, framing: str = "auto", lat_hemisphere: str = "N", lon_hemisphere: str = "W"):
        if framing not in ("auto",) + FRAMINGS:
            raise ValueError(f"framing must be one of auto, {', '.join(FRAMINGS)}; got {framing!r}")
        if lat_hemisphere not in ("N", "S"):
            raise ValueError(f"lat_hemisphere must be 'N' or 'S'; got {lat_hemisphere!r}")
        if lon_hemisphere not in ("W", "E"):
            raise ValueError(f"lon_hemisphere must be 'W' or 'E'; got {lon_hemisphere!r}")
        self.framing = framing
        self._framings = FRAMINGS if framing == "auto" else (framing,)
        self._lat_sign = 1.0 if lat_hemisphere == "N" else -1.0
        self._lon_sign = -1.0 if lon_hemisphere == "W" else 1.0
        self.counters = DecoderCounters()
        self._buf = bytearray()
        self._base = 0          # stream offset of _buf[0]
        self._rec_scan = 0      # next buffer index to search for the airspeed anchor
        self._cal_scan = 0      # next buffer index to search for a calibration packet
        self._last_end = 0      # stream offset just past the last emitted item
        self._flushed = False

    # public API ------------------------------------------------------------------------------

    def feed(self, chunk: bytes) -> list[Record | Calibration]:
        """Add bytes; return the items completed by them, in stream order."""
        if self._flushed:
            raise RuntimeError("feed() after flush(): create a new TelemetryDecoder")
        self._buf += chunk
        out = self._scan()
        self._compact()
        return out

    def flush(self) -> list[Record | Calibration]:
        """End of stream: return the items still pending (a calibration packet held back
        behind an incomplete record candidate) and count the undecodable tail as a
        rejected span. An incomplete record is never emitted."""
        out: list[Record | Calibration] = []
        if not self._flushed:
            self._flushed = True
            out = self._scan(final=True)
            self._reject_until(self._base + len(self._buf))
            self._base += len(self._buf)
            self._buf.clear()
        return out

    @property
    def stream_offset(self) -> int:
        """Bytes fed so far."""
        return self._base + len(self._buf)

    # internals -------------------------------------------------------------------------------

    def _reject_until(self, stream_pos: int) -> bool:
        gap = stream_pos - self._last_end
        if gap > 0:
            self.counters.rejected_spans += 1
            self.counters.rejected_bytes += gap
        return gap > 0

    def _accept(self, start: int, length: int) -> None:
        if length == RECORD_LEN:
            self.counters.records += 1
        else:
            self.counters.calibrations += 1
        if self._reject_until(start):
            self.counters.resyncs += 1
        self._last_end = start + length

    def _scan(self, final: bool = False) -> list[Record | Calibration]:
        buf, base = self._buf, self._base
        out: list[Record | Calibration] = []
        n = len(buf)
        rec_idx = buf.find(AIRSPEED_PLACEHOLDER, self._rec_scan)
        cal_m = _CAL_RE.search(buf, self._cal_scan)
        while rec_idx >= 0 or cal_m is not None:
            rec_start = rec_idx - _ANCHOR_OFFSET if rec_idx >= 0 else n
            if cal_m is not None and cal_m.start() < rec_start:
                start = cal_m.start()
                if base + start >= self._last_end - TRAILER_LEN:
                    code = int(cal_m.group(1))
                    if code <= ADC_FULL_SCALE_CODE:
                        self._accept(base + start, CAL_LEN)
                        out.append(Calibration(base + start, code, _code_to_v(code, AVCC_V),
                                               bytes(cal_m.group())))
                self._cal_scan = start + 1
                cal_m = _CAL_RE.search(buf, self._cal_scan)
                continue
            possible = rec_start >= 0 and base + rec_start >= self._last_end - TRAILER_LEN
            if possible and rec_start + RECORD_LEN > n:
                if not final:
                    break  # wait for the rest of this candidate
            elif possible:
                rec = self._try_record(rec_start)
                if rec is not None:
                    self._accept(base + rec_start, RECORD_LEN)
                    out.append(rec)
            self._rec_scan = rec_idx + 1
            rec_idx = buf.find(AIRSPEED_PLACEHOLDER, self._rec_scan)
        if rec_idx < 0:
            # a partial anchor may sit at the very end
            self._rec_scan = max(self._rec_scan, n - len(AIRSPEED_PLACEHOLDER) + 1)
        if cal_m is None:
            self._cal_scan = max(self._cal_scan, n - CAL_LEN + 1)
        return out

    def _try_record(self, start: int) -> Record | None:
        framing = _FRAMING_BY_BYTE32.get(bytes(self._buf[start + 32:start + 33]))
        if framing is None or framing not in self._framings:
            return None
        m = _record_regex(framing).match(self._buf, start, start + RECORD_LEN)
        if m is None:
            return None
        try:
            vals = cast(_FieldValues, tuple(map(operator.call, _CONVERTERS, m.groups())))
        except ValueError:
            return None
        (lat_d, lat_m, lon_d, lon_m, alt, airspeed, course, gs,
         roll, pitch, yaw, hhmmss, pitch_cmd, roll_cmd, pressure) = vals
        gga = (lat_d, lat_m, lon_d, lon_m, hhmmss)
        if None in gga and gga.count(None) != len(gga):
            # parseGPS fills these from one GGA buffer at fixed offsets: they are all NULs
            # (no GGA yet) or none is. A partial set is shifted framing bytes.
            return None
        lat = None if lat_d is None or lat_m is None else self._lat_sign * (lat_d + lat_m / 60.0)
        lon = None if lon_d is None or lon_m is None else self._lon_sign * (lon_d + lon_m / 60.0)
        tod = None if hhmmss is None else (
            int(hhmmss[0:2]) * 3600 + int(hhmmss[2:4]) * 60 + int(hhmmss[4:6]))
        return Record(
            self._base + start, framing, lat, lon, alt, airspeed, True, course, gs,
            roll, pitch, yaw,
            _code_to_v(roll, AVCC_V), _code_to_v(pitch, AVCC_V), _code_to_v(yaw, AVCC_V),
            pressure, _code_to_v(pressure, VREF_A0_V), hhmmss, tod, pitch_cmd, roll_cmd,
            bytes(self._buf[start:start + RECORD_LEN]))

    def _compact(self) -> None:
        # Keep what a future candidate may still need: the bytes a record anchored at or
        # after _rec_scan would start with, and a calibration packet starting at _cal_scan.
        keep = min(self._rec_scan - _ANCHOR_OFFSET, self._cal_scan)
        if keep > 4096:
            del self._buf[:keep]
            self._base += keep
            self._rec_scan -= keep
            self._cal_scan -= keep


# --- plausibility ---------------------------------------------------------------------------

EARTH_MEAN_RADIUS_M = 6_371_008.8
"""IUGG mean Earth radius R1; ample for distances of a few hundred metres."""

SECONDS_PER_DAY = 86_400


def _distance_m(lat1_deg: float, lon1_deg: float, lat2_deg: float, lon2_deg: float) -> float:
    """Equirectangular distance (metres); exact enough for steps of one fix."""
    mean_lat_rad = math.radians(0.5 * (lat1_deg + lat2_deg))
    d_north = math.radians(lat2_deg - lat1_deg)
    d_east = math.radians(lon2_deg - lon1_deg) * math.cos(mean_lat_rad)
    return EARTH_MEAN_RADIUS_M * math.hypot(d_north, d_east)


@dataclass
class PlausibilityChecker:
    """Flag records that frame correctly but are unlikely: the record has no checksum.

    Each record is compared with the last record judged plausible (the reference):
    GPS time must advance by 1..``max_time_gap_s`` seconds (one per fix, more if records
    were lost), the position must move less than ``max_ground_speed_mps`` times that time,
    the altitude less than ``max_climb_mps`` times it. Ranges are checked on every record.
    A record that fails against the reference but agrees with the flagged record just
    before it becomes the new reference (a real jump, e.g. a receiver re-acquisition, so
    one bad record does not flag every later one).

    Parameters
    ----------
    max_time_gap_s : int
        Largest accepted step of GPS time between plausible records, s.
    max_ground_speed_mps : float
        Largest accepted horizontal speed implied by two records, m/s.
    max_climb_mps : float
        Largest accepted vertical speed implied by two records, m/s.
    """

    max_time_gap_s: int = 5
    max_ground_speed_mps: float = 60.0
    max_climb_mps: float = 25.0
    _ref: Record | None = field(default=None, init=False, repr=False)
    _prev: Record | None = field(default=None, init=False, repr=False)

    def check(self, rec: Record) -> tuple[str, ...]:
        """Return the flags raised by ``rec`` (empty tuple: plausible); updates the state."""
        flags = list(self._range_flags(rec))
        step = self._step_flags(self._ref, rec)
        if step and self._prev is not None and self._prev is not self._ref \
                and not self._step_flags(self._prev, rec):
            step = []  # consistent with its predecessor: the reference was the odd one
        flags += step
        if not flags:
            self._ref = rec
        self._prev = rec
        return tuple(flags)

    @staticmethod
    def _range_flags(rec: Record) -> Iterator[str]:
        if rec.lat_deg is not None and not abs(rec.lat_deg) <= 90.0:
            yield "lat_range"
        if rec.lon_deg is not None and not abs(rec.lon_deg) <= 180.0:
            yield "lon_range"
        if rec.course_deg is not None and not rec.course_deg < 360.0:
            yield "course_range"
        for name in ("ir_roll_code", "ir_pitch_code", "ir_yaw_code", "pressure_code"):
            if getattr(rec, name) > ADC_FULL_SCALE_CODE:
                yield name + "_range"  # also the firmware's pre-conversion rollADC=15678

    def _step_flags(self, ref: Record | None, rec: Record) -> list[str]:
        if ref is None or ref.gps_time_s is None or rec.gps_time_s is None:
            return []
        dt_s = (rec.gps_time_s - ref.gps_time_s) % SECONDS_PER_DAY
        if not 1 <= dt_s <= self.max_time_gap_s:
            return ["time_step"]
        flags = []
        if ref.lat_deg is not None and ref.lon_deg is not None \
                and rec.lat_deg is not None and rec.lon_deg is not None:
            if _distance_m(ref.lat_deg, ref.lon_deg, rec.lat_deg, rec.lon_deg) \
                    > self.max_ground_speed_mps * dt_s:
                flags.append("position_step")
        if ref.alt_msl_m is not None and rec.alt_msl_m is not None:
            if abs(rec.alt_msl_m - ref.alt_msl_m) > self.max_climb_mps * dt_s:
                flags.append("altitude_step")
        return flags
