"""Recorded NMEA logs played into the board in place of the receiver model.

A log is plain text, one sentence a line, with ``#`` comment lines (the gpsd project's
regression logs are such files). Lines that are not NMEA sentences (binary protocol
bytes some receivers interleave, blank lines) are skipped and counted. The sentences
are grouped into bursts by the second of their time field (GGA, RMC, GLL, ZDA, GNS,
GST, GBS, PGRMF): a sentence without one (VTG, GSA, GSV, ...) joins the burst it comes
in. A log at 5 Hz thus plays as one burst a second, as the log groups them.

Burst ``k`` goes out ``(second_k - second_0)`` s after the run starts (a log with a
missing second leaves that second silent; a time that does not advance takes the next
second), its bytes back to back at the wire's baud rate from the second boundary. A
burst that the wire cannot carry within its second delays the next one: every byte of
the log reaches the board, in order, and the lag is reported.

The first fix of the log (a GGA with quality > 0, else an RMC with status A) can be the
world origin. The listing firmware ignores the hemisphere letters: it reads every
latitude as north and every longitude as west. :func:`capture_notes` says what that
means for a log from another quarter of the globe.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

from hil.bounded import MAX_DATA_BYTES, read_bytes
from hil.config import ConfigError
from hil.sensors.gps import ACLK_HZ, UART_BITS_PER_BYTE, GpsEpoch

# Field index of the UTC time (after the address field) per sentence type.
_TIME_FIELD = {"GGA": 1, "RMC": 1, "ZDA": 1, "GNS": 1, "GST": 1, "GBS": 1, "GLL": 5}
_PROPRIETARY_TIME_FIELD = {"PGRMF": 4}


class CaptureError(ConfigError):
    """A log that cannot be played; the message names the file (a bad input, as a bad key is)."""


@dataclass(frozen=True)
class Burst:
    """The sentences of one second of the log (each ending in CR LF)."""

    second: int | None
    sentences: tuple[str, ...]
    line: int

    @property
    def payload(self) -> bytes:
        return "".join(self.sentences).encode("ascii")


@dataclass(frozen=True)
class Fix:
    """A position a burst reports (degrees, north/east positive; m; deg; km/h)."""

    lat_deg: float
    lon_deg: float
    alt_msl_m: float | None = None
    course_deg: float | None = None
    speed_kmh: float | None = None


@dataclass(frozen=True)
class Capture:
    """A parsed log: its bursts, the lines skipped and its first fix."""

    path: str
    bursts: tuple[Burst, ...]
    skipped_lines: int
    first_fix: Fix | None


def _fields(sentence: str) -> list[str]:
    body = sentence.strip()[1:].split("*", 1)[0]
    return body.split(",")


def _second_of(sentence: str) -> int | None:
    """The integer UTC second of day a sentence is stamped with, or None."""
    fields = _fields(sentence)
    address = fields[0]
    index = _PROPRIETARY_TIME_FIELD.get(address) if address.startswith("P") else _TIME_FIELD.get(address[2:5])
    if index is None or index >= len(fields):
        return None
    text = fields[index]
    if len(text) < 6 or not text[:6].isdigit():
        return None
    h, m, s = int(text[0:2]), int(text[2:4]), int(text[4:6])
    if h > 23 or m > 59 or s > 60:
        return None
    return h * 3600 + m * 60 + s


def _degrees(value: str, hemisphere: str, deg_digits: int) -> float | None:
    try:
        deg = int(value[:deg_digits])
        minutes = float(value[deg_digits:])
    except ValueError:
        return None
    if hemisphere not in ("N", "S", "E", "W") or not 0 <= minutes < 60:
        return None
    v = deg + minutes / 60.0
    return -v if hemisphere in ("S", "W") else v


def _float(text: str) -> float | None:
    try:
        x = float(text)
    except ValueError:
        return None
    return x if math.isfinite(x) else None


def burst_fix(burst: Burst) -> Fix | None:
    """The position a burst reports: its GGA (quality > 0), else its RMC (status A);
    course and speed from its VTG or RMC."""
    position = None
    alt = course = speed = None
    for sentence in burst.sentences:
        f = _fields(sentence)
        kind = f[0][2:5] if not f[0].startswith("P") else f[0]
        if kind == "GGA" and len(f) > 9 and f[6] not in ("", "0"):
            lat, lon = _degrees(f[2], f[3], 2), _degrees(f[4], f[5], 3)
            if lat is not None and lon is not None:
                position, alt = (lat, lon), _float(f[9])
        elif kind == "RMC" and len(f) > 8 and f[2] == "A":
            lat, lon = _degrees(f[3], f[4], 2), _degrees(f[5], f[6], 3)
            if position is None and lat is not None and lon is not None:
                position = (lat, lon)
            knots = _float(f[7])
            speed = speed if knots is None else knots * 1.852
            course = _float(f[8]) if course is None else course
        elif kind == "VTG" and len(f) > 7:
            course = _float(f[1]) if _float(f[1]) is not None else course
            speed = _float(f[7]) if _float(f[7]) is not None else speed
    if position is None:
        return None
    return Fix(position[0], position[1], alt, course, speed)


def read_capture(path: str | Path) -> Capture:
    """Parse a recorded log.

    Raises
    ------
    CaptureError
        The file cannot be read or holds no NMEA sentence.
    """
    try:
        raw = read_bytes(path, MAX_DATA_BYTES)
    except OSError as exc:
        raise CaptureError(f"{path}: cannot read the NMEA log: {exc.strerror or exc}") from None
    bursts: list[Burst] = []
    current: list[str] = []
    second: int | None = None
    first_line = 0
    skipped = 0
    unchecked: int | None = None     # the first line that starts as a sentence but has no '*'
    for number, line in enumerate(raw.split(b"\n"), start=1):
        text = line.rstrip(b"\r")
        if not text or text.startswith(b"#"):
            continue
        if not (text[:1] in (b"$", b"!") and b"*" in text and text.isascii()
                and all(32 <= c < 127 for c in text)):
            skipped += 1      # binary protocol bytes, a cut line
            if unchecked is None and text[:1] in (b"$", b"!") and b"*" not in text:
                unchecked = number
            continue
        sentence = text.decode("ascii") + "\r\n"
        stamp = _second_of(sentence)
        if stamp is not None and second is not None and stamp != second and current:
            bursts.append(Burst(second, tuple(current), first_line))
            current = []
        if not current:
            first_line = number
        if stamp is not None:
            second = stamp
        current.append(sentence)
    if current:
        bursts.append(Burst(second, tuple(current), first_line))
    if not bursts:
        if unchecked is not None:
            raise CaptureError(f"{path}: line {unchecked}: no '*hh' checksum: expected NMEA sentences "
                               "'$...*hh' (no sentence in the log has one)")
        raise CaptureError(f"{path}: no NMEA sentence in the log (expected lines starting with '$')")
    first_fix = next((fix for fix in map(burst_fix, bursts) if fix is not None), None)
    return Capture(str(path), tuple(bursts), skipped, first_fix)


def burst_offsets_s(capture: Capture) -> list[int]:
    """Seconds after the start at which each burst goes out: the log's own spacing, a
    burst a second where the time is missing, does not advance or steps back."""
    out: list[int] = []
    previous = None
    for burst in capture.bursts:
        if not out:
            t = 0
        else:
            step = 1 if burst.second is None or previous is None else (burst.second - previous) % 86400
            t = out[-1] + (step if 0 < step <= 3600 else 1)
        out.append(t)
        if burst.second is not None:
            previous = burst.second
    return out


class CapturePlayer:
    """Hands the bench each second's burst, with the arrival tick of every byte.

    Parameters
    ----------
    capture : Capture
    baud : int
        The uart0 rate, bit/s.
    """

    def __init__(self, capture: Capture, baud: int):
        self.capture = capture
        self.baud = baud
        offsets = burst_offsets_s(capture)
        self._by_second = {t: b for t, b in zip(offsets, capture.bursts)}
        self.last_second = offsets[-1]
        self._free_tick = 0        # the first tick at which the wire is idle again
        self.late_bursts = 0
        self.max_lag_s = 0.0
        self.bursts_sent = 0

    def burst(self, second: int, start_tick: int) -> tuple[Burst | None, list[int]]:
        """The burst of second ``second`` (None if the log has none) and the tick at
        which each of its bytes has arrived, starting at ``start_tick`` or, if the wire
        is still busy with the previous burst, when it is free."""
        burst = self._by_second.get(second)
        if burst is None:
            return None, []
        data = burst.payload
        begin = max(start_tick, self._free_tick)
        if begin > start_tick:
            self.late_bursts += 1
            self.max_lag_s = max(self.max_lag_s, (begin - start_tick) / ACLK_HZ)
        num = UART_BITS_PER_BYTE * ACLK_HZ
        ticks = [begin + -(-(k + 1) * num // self.baud) for k in range(len(data))]
        self._free_tick = ticks[-1] if ticks else begin
        self.bursts_sent += 1
        return burst, ticks

    def epoch(self, t_s: float, burst: Burst | None) -> GpsEpoch:
        """The epochs.csv view of a burst (its GGA/RMC position, VTG/RMC motion)."""
        if burst is None:
            return GpsEpoch(t_s, 0.0, [], False, None, None, None, None, None)
        fix = burst_fix(burst)
        utc = float(burst.second) if burst.second is not None else 0.0
        if fix is None:
            return GpsEpoch(t_s, utc, list(burst.sentences), False, None, None, None, None, None)
        return GpsEpoch(t_s, utc, list(burst.sentences), True, fix.lat_deg, fix.lon_deg, fix.alt_msl_m,
                        fix.course_deg, fix.speed_kmh)

    def summary(self) -> dict:
        """What summary.json says about the playback."""
        c = self.capture
        return {"file": c.path, "bursts": len(c.bursts), "bursts_sent": self.bursts_sent,
                "sentences": sum(len(b.sentences) for b in c.bursts), "skipped_lines": c.skipped_lines,
                "log_seconds": self.last_second + 1, "late_bursts": self.late_bursts,
                "max_lag_s": round(self.max_lag_s, 3),
                "first_fix": None if c.first_fix is None else dataclasses.asdict(c.first_fix)}


def firmware_view(lat_deg: float, lon_deg: float) -> tuple[float, float]:
    """Where the listing firmware believes a position is: it parses the digits and drops
    the hemisphere letters, so every latitude is north and every longitude west
    (returned north/east positive)."""
    return abs(lat_deg), -abs(lon_deg)


def capture_notes(capture) -> tuple[list[str], tuple | None]:
    """What to tell the user about a capture run, and the origins of its first fix:
    ``(notes, (lat_deg, lon_deg, firmware_lat_deg, firmware_lon_deg) or None)``, the
    firmware's being that fix as the listing reads it (hemisphere letters dropped;
    :func:`hil.compose.capture_setup` puts them in the configuration)."""
    notes = [f"[gps] capture {capture.path}: {len(capture.bursts)} bursts played in place of the receiver "
             "model (open loop: what the board is sent does not follow the aircraft)"]
    if capture.skipped_lines:
        notes.append(f"[gps] capture {capture.path}: {capture.skipped_lines} lines that are not NMEA sentences "
                     "skipped")
    fix = capture.first_fix
    if fix is None:
        notes.append(f"[gps] capture {capture.path}: no fix in the log; the origins stay as configured")
        return notes, None
    fw_lat, fw_lon = firmware_view(fix.lat_deg, fix.lon_deg)
    if (fw_lat, fw_lon) != (fix.lat_deg, fix.lon_deg):
        quarter = ("S" if fix.lat_deg < 0 else "N") + ("E" if fix.lon_deg > 0 else "W")
        notes.append(f"[gps] capture {capture.path}: the log is in the {quarter} quarter of the globe "
                     f"({fix.lat_deg:.5f}, {fix.lon_deg:.5f}); the listing firmware drops the hemisphere "
                     f"letters and reads it as ({fw_lat:.5f}, {fw_lon:.5f}): its north-east frame is mirrored "
                     "(east and west, or north and south, swapped) while the VTG course is not, so its path "
                     "following steers the wrong way")
    return notes, (fix.lat_deg, fix.lon_deg, fw_lat, fw_lon)
