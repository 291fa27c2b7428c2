"""Sentence types declared as data: field names and Garmin GPS 15L field formats.

Each sentence is a :class:`SentenceSpec`, a talker-less type name and a tuple of
:class:`Field` (name, format code). :func:`render` turns a spec and a mapping of
field values into a framed sentence. The format codes, one implementation each:

==============  ==========================================================  ===========
code            value                                                       example
==============  ==========================================================  ===========
``=X``          none: the constant text ``X``                               ``M``
``hhmmss``      UTC seconds of day, or ``(h, m, s)`` (s up to 60.999: a     ``183000``
                leap second); ``hhmmss.s``, ``hhmmss.ss`` ... add decimals
``ddmm.mmmm``   latitude, signed degrees (the sign goes to ``N/S``)         ``3333.8820``
``dddmm.mmmm``  longitude, signed degrees (the sign goes to ``E/W``)        ``10152.6800``
``N/S``         signed degrees: ``N`` for >= 0, ``S`` for < 0               ``N``
``E/W``         signed degrees: ``E`` for >= 0, ``W`` for < 0               ``W``
``d`` ``dd``    non-negative integer, zero-padded to that many digits       ``08``
``ddd.d`` ...   non-negative number, one decimal, zero-padded to that       ``054.4``
                many integer digits
``x.x``         number, one decimal, no padding, sign when negative         ``-22.0``
``x.xx`` ...    the same with two (three ...) decimals                      ``0.041``
``x``           integer, no padding, sign when negative                     ``226``
``c--c``        text of printable characters other than ``$ * , ! \\``      ``WGS 84``
``ddmmyy``      :class:`datetime.date`                                      ``010809``
``a``           one upper-case letter                                       ``A``
==============  ==========================================================  ===========

A value of None renders as an empty (null) field; a field marked
``optional`` is left out together with its comma when its value is None (the
NMEA 2.30 mode indicator). Fixed-width codes raise :class:`nmea.NmeaError`
for values that do not fit; nothing is silently truncated.

Field lists follow the Garmin GPS 15H & 15L Technical Specifications
(190-00266-01 Rev. D), section 4.2.
"""
from __future__ import annotations

import datetime
import functools
import math
import re
from dataclasses import dataclass
from typing import Any, Callable, Mapping

from nmea.checksum import NmeaError, frame


@dataclass(frozen=True)
class Field:
    """One field of a sentence: its name, format code and whether it may be omitted."""

    name: str
    fmt: str
    optional: bool = False


@dataclass(frozen=True)
class SentenceSpec:
    """A sentence type: the type name after the talker (e.g. ``GGA``) and its fields.

    ``proprietary`` sentences (``PGRME``) carry no talker.
    """

    type: str
    fields: tuple[Field, ...]
    proprietary: bool = False
    max_chars: int = 82

    def __post_init__(self):
        seen_optional = False
        for f in self.fields:
            if seen_optional and not f.optional:
                raise ValueError(f"{self.type}: optional field before required field {f.name!r}")
            seen_optional = seen_optional or f.optional

    @functools.cached_property
    def field_names(self) -> frozenset[str]:
        """Names of all fields."""
        return frozenset(f.name for f in self.fields)

    @functools.cached_property
    def formats(self) -> dict[str, str]:
        """Field name -> format code."""
        return {f.name: f.fmt for f in self.fields}

    @functools.cached_property
    def layout(self) -> tuple[tuple[str, str, bool, str | None], ...]:
        """(name, format code, optional, constant text or None) of each field, in order."""
        return tuple((f.name, f.fmt, f.optional, f.fmt[1:] if f.fmt.startswith("=") else None)
                     for f in self.fields)

    def with_format(self, name: str, fmt: str) -> "SentenceSpec":
        """A copy with the format code of field ``name`` replaced."""
        if name not in self.field_names:
            raise KeyError(f"{self.type} has no field {name!r}")
        fields = tuple(Field(f.name, fmt, f.optional) if f.name == name else f for f in self.fields)
        return SentenceSpec(self.type, fields, self.proprietary, self.max_chars)


_TALKER_RE = re.compile(r"[A-Z]{2}")
_TIME_RE = re.compile(r"hhmmss(?:\.(s+))?")
_DM_RE = re.compile(r"(d{2,3})mm\.(m+)")
_INT_RE = re.compile(r"d+")
_FIXED_RE = re.compile(r"(d+)\.(d+)")
_FREE_RE = re.compile(r"x\.(x+)")
_TEXT_FORBIDDEN = frozenset("$*,!\\\r\n")


def _number(value: Any, code: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) and not hasattr(value, "__float__"):
        raise NmeaError(f"field format {code!r}: expected a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise NmeaError(f"field format {code!r}: value {value!r} is not finite")
    return x


def dm_units(value_deg: float, decimals: int) -> tuple[int, int]:
    """Split |value| into whole degrees and minutes counted in units of 10**-decimals.

    Rounding is done once on the total number of minute units, so a value just
    below a whole degree carries into the degrees instead of printing 60.0000.

    Returns
    -------
    (int, int)
        Whole degrees, minutes * 10**decimals (0 <= minutes < 60).
    """
    scale = 10 ** decimals
    units = round(abs(value_deg) * 60 * scale)
    return divmod(units, 60 * scale)


def quantize_dm(value_deg: float, decimals: int = 4) -> float:
    """The signed degrees a ``ddmm.mmmm`` field with ``decimals`` minute decimals shows."""
    deg, minute_units = dm_units(value_deg, decimals)
    q = deg + minute_units / (60 * 10 ** decimals)
    return -q if value_deg < 0 and q != 0 else q


def format_field(code: str, value: Any) -> str:
    """Render one field value with a format code (see the module docstring).

    Parameters
    ----------
    code : str
        Format code such as ``"ddmm.mmmm"`` or ``"ddd.d"``.
    value
        The value, in the unit the code expects; None gives an empty field.

    Returns
    -------
    str
        The field text, without commas.
    """
    if code.startswith("="):
        return code[1:]
    if value is None:
        return ""
    return _formatter(code)(value)


@functools.lru_cache(maxsize=None)
def _formatter(code: str) -> Callable[[Any], str]:
    """The renderer of one value code (not ``=X``) for values that are not None.

    The code is parsed once here, not at every field of every sentence: a fixed code by
    :data:`_FIXED_CODES`, a pattern by :data:`_PATTERN_CODES`, first match.
    """
    if code in _FIXED_CODES:
        return _FIXED_CODES[code](code, None)
    for pattern, make in _PATTERN_CODES:
        if m := pattern.fullmatch(code):
            return make(code, m)
    raise NmeaError(f"unknown field format code {code!r}")


def _hemisphere(code: str, _m) -> Callable[[Any], str]:
    """``N/S``, ``E/W``: the letter of the value's sign."""
    positive, negative = code[0], code[2]

    def hemisphere(value):
        return negative if _number(value, code) < 0 else positive
    return hemisphere


def _letter(code: str, _m) -> Callable[[Any], str]:
    """``a``: one upper-case letter."""
    def letter(value):
        if not (isinstance(value, str) and len(value) == 1 and "A" <= value <= "Z"):
            raise NmeaError(f"field format 'a': expected one upper-case letter, got {value!r}")
        return value
    return letter


def _date(code: str, _m) -> Callable[[Any], str]:
    """``ddmmyy``: a :class:`datetime.date`."""
    def date(value):
        if not isinstance(value, datetime.date):
            raise NmeaError(f"field format 'ddmmyy': expected a datetime.date, got {value!r}")
        return f"{value.day:02d}{value.month:02d}{value.year % 100:02d}"
    return date


def _free_integer(code: str, _m) -> Callable[[Any], str]:
    """``x``: an integer of any length."""
    def free_integer(value):
        if isinstance(value, bool) or not isinstance(value, int) and not hasattr(value, "__index__"):
            raise NmeaError(f"field format 'x': expected an integer, got {value!r}")
        return str(int(value))
    return free_integer


def _text(code: str, _m) -> Callable[[Any], str]:
    """``c--c``: printable ASCII without the NMEA delimiters."""
    def text(value):
        if not isinstance(value, str) or not value.isascii() or not value.isprintable() \
                or _TEXT_FORBIDDEN.intersection(value):
            raise NmeaError(f"field format 'c--c': expected printable ASCII without $ * , ! \\, got {value!r}")
        return value
    return text


def _free_decimal(code: str, m) -> Callable[[Any], str]:
    """``x.x``-style: a number with a fixed count of decimals, no leading zeros."""
    decimals = len(m.group(1))
    negative_zero = "-" + f"{0.0:.{decimals}f}"

    def free_decimal(value):
        text = f"{_number(value, code):.{decimals}f}"
        return text[1:] if text == negative_zero else text
    return free_decimal


def _time_of_day(code: str, m) -> Callable[[Any], str]:
    """``hhmmss[.ss]``: seconds of the day, or an ``(h, m, s)`` clock time."""
    decimals = len(m.group(1) or "")
    scale = 10 ** decimals

    def time_of_day(value):
        if isinstance(value, tuple):
            return _clock_time(value, code, decimals)
        seconds = _number(value, code)
        if seconds < 0:
            raise NmeaError(f"field format {code!r}: seconds of day must be >= 0, got {value!r}")
        units = round(seconds * scale) % (86400 * scale)
        hours, units = divmod(units, 3600 * scale)
        minutes, units = divmod(units, 60 * scale)
        text = f"{hours:02d}{minutes:02d}{units // scale:02d}"
        return text + (f".{units % scale:0{decimals}d}" if decimals else "")
    return time_of_day


def _degrees_minutes(code: str, m) -> Callable[[Any], str]:
    """``ddmm.mmmm`` / ``dddmm.mmmm``: degrees as degrees and decimal minutes."""
    deg_digits, decimals = len(m.group(1)), len(m.group(2))
    limit = 90 if deg_digits == 2 else 180
    scale = 10 ** decimals

    def degrees_minutes(value):
        x = _number(value, code)
        if abs(x) > limit:
            raise NmeaError(f"field format {code!r}: |{x}| exceeds {limit} degrees")
        deg, minute_units = dm_units(x, decimals)
        return f"{deg:0{deg_digits}d}{minute_units // scale:02d}.{minute_units % scale:0{decimals}d}"
    return degrees_minutes


def _integer(code: str, _m) -> Callable[[Any], str]:
    """``xx``-style: an unsigned integer in exactly that many digits."""
    digits = len(code)

    def integer(value):
        if isinstance(value, bool) or not isinstance(value, int) and not hasattr(value, "__index__"):
            raise NmeaError(f"field format {code!r}: expected an integer, got {value!r}")
        n = int(value)
        text = f"{n:0{digits}d}"
        if n < 0 or len(text) > digits:
            raise NmeaError(f"field format {code!r}: {n} does not fit {digits} unsigned digits")
        return text
    return integer


def _fixed(code: str, m) -> Callable[[Any], str]:
    """``xxx.x``-style: a non-negative number, zero-padded to that width."""
    int_digits, decimals = len(m.group(1)), len(m.group(2))
    width = int_digits + 1 + decimals
    zero = f"{0.0:0{width}.{decimals}f}"

    def fixed(value):
        x = _number(value, code)
        text = f"{x:0{width}.{decimals}f}"
        if text.startswith("-"):
            if float(text) != 0.0:
                raise NmeaError(f"field format {code!r}: negative value {x}")
            text = zero
        if len(text) > width:
            raise NmeaError(f"field format {code!r}: {x} does not fit {int_digits} integer digits")
        return text
    return fixed


#: Value codes spelled out, and their renderers' makers.
_FIXED_CODES: dict[str, Callable[[str, Any], Callable[[Any], str]]] = {
    "N/S": _hemisphere, "E/W": _hemisphere, "a": _letter, "ddmmyy": _date, "x": _free_integer, "c--c": _text}
#: Value codes by pattern, tried in this order (the order the codes were always tried in).
_PATTERN_CODES: list[tuple[Any, Callable[[str, Any], Callable[[Any], str]]]] = [
    (_FREE_RE, _free_decimal), (_TIME_RE, _time_of_day), (_DM_RE, _degrees_minutes), (_INT_RE, _integer),
    (_FIXED_RE, _fixed)]


def _clock_time(value: tuple, code: str, decimals: int) -> str:
    """``(h, m, s)`` as ``hhmmss[.s...]``; s may reach 60.999 (the leap second 23:59:60)."""
    if len(value) != 3:
        raise NmeaError(f"field format {code!r}: expected (hours, minutes, seconds), got {value!r}")
    h, m, sec = value
    if not (isinstance(h, int) and isinstance(m, int) and 0 <= h < 24 and 0 <= m < 60):
        raise NmeaError(f"field format {code!r}: hours 0..23 and minutes 0..59 expected, got {value!r}")
    scale = 10 ** decimals
    units = round(_number(sec, code) * scale)
    if not 0 <= units < 61 * scale:
        raise NmeaError(f"field format {code!r}: seconds 0..60.999 expected, got {sec!r}")
    text = f"{h:02d}{m:02d}{units // scale:02d}"
    return text + (f".{units % scale:0{decimals}d}" if decimals else "")


def render(spec: SentenceSpec, values: Mapping[str, Any], *, talker: str = "GP") -> str:
    """Render a sentence from its spec and field values.

    Parameters
    ----------
    spec : SentenceSpec
        The sentence type.
    values : mapping
        Field name -> value for every field that is not a constant; optional
        fields may be absent.
    talker : str
        Two-letter talker identifier (ignored for proprietary sentences).

    Returns
    -------
    str
        ``$...*hh\\r\\n``.
    """
    unknown = values.keys() - spec.field_names
    if unknown:
        raise NmeaError(f"{spec.type}: unknown field(s) {sorted(unknown)}")
    if not spec.proprietary and talker not in _TALKERS_SEEN:
        if not _TALKER_RE.fullmatch(talker):
            raise NmeaError(f"talker must be two upper-case letters, got {talker!r}")
        _TALKERS_SEEN.add(talker)
    parts = [spec.type if spec.proprietary else talker + spec.type]
    append, get, formatter = parts.append, values.get, _formatter
    for name, fmt, optional, constant in spec.layout:
        if constant is not None:
            append(constant)
            continue
        value = get(name)
        if value is None:
            if not optional:
                if name not in values:
                    raise NmeaError(f"{spec.type}: missing value for field {name!r}")
                append("")
            continue
        try:
            append(formatter(fmt)(value))
        except NmeaError as exc:
            raise NmeaError(f"{spec.type} field {name!r}: {exc}") from None
    return frame(",".join(parts), max_chars=None)


# Talkers found valid (a burst renders each of its few talkers thousands of times).
_TALKERS_SEEN: set[str] = set()


def _f(name: str, fmt: str, optional: bool = False) -> Field:
    return Field(name, fmt, optional)


# 4.2.4 Global Positioning System Fix Data
GGA = SentenceSpec("GGA", (
    _f("utc_time", "hhmmss"),
    _f("lat", "ddmm.mmmm"), _f("lat_dir", "N/S"),
    _f("lon", "dddmm.mmmm"), _f("lon_dir", "E/W"),
    _f("quality", "d"),              # 0 no fix, 1 GPS fix, 2 differential
    _f("num_sats", "dd"),            # 00 to 12
    _f("hdop", "x.x"),               # 0.5 to 99.9
    _f("alt_msl", "x.x"), _f("alt_unit", "=M"),    # -9999.9 to 99999.9 m
    _f("geoid_sep", "x.x"), _f("geoid_unit", "=M"),  # -999.9 to 9999.9 m
    _f("dgps_age", "x.x"),           # null unless differential
    _f("dgps_station", "dddd"),      # null unless differential
), max_chars=82)

# 4.2.5 GPS DOP and Active Satellites
GSA = SentenceSpec("GSA", (
    _f("mode", "a"),                 # M manual, A automatic
    _f("fix_type", "d"),             # 1 not available, 2 2D, 3 3D
    *(_f(f"prn_{i:02d}", "dd") for i in range(1, 13)),
    _f("pdop", "x.x"), _f("hdop", "x.x"), _f("vdop", "x.x"),
    _f("system_id", "x", optional=True),  # NMEA 4.10 only: 1 GPS, 2 GLONASS, 3 Galileo, 4 BeiDou
), max_chars=66)

# 4.2.6 GPS Satellites in View: four satellite blocks, null when unused
GSV = SentenceSpec("GSV", (
    _f("num_messages", "d"), _f("msg_num", "d"),
    _f("num_sv_in_view", "dd"),
    *(f for i in range(1, 5) for f in (
        _f(f"prn_{i}", "dd"), _f(f"elevation_{i}", "dd"),
        _f(f"azimuth_{i}", "ddd"), _f(f"snr_{i}", "dd"))),
), max_chars=70)

# 4.2.7 Recommended Minimum Specific GPS/TRANSIT Data
RMC = SentenceSpec("RMC", (
    _f("utc_time", "hhmmss"),
    _f("status", "a"),               # A valid, V receiver warning
    _f("lat", "ddmm.mmmm"), _f("lat_dir", "N/S"),
    _f("lon", "dddmm.mmmm"), _f("lon_dir", "E/W"),
    _f("speed_knots", "ddd.d"),      # 000.0 to 999.9 knots
    _f("course_true", "ddd.d"),      # 000.0 to 359.9 degrees
    _f("date", "ddmmyy"),
    _f("mag_var", "ddd.d"), _f("mag_var_dir", "E/W"),  # 000.0 to 180.0 degrees
    _f("mode", "a", optional=True),  # NMEA 2.30 only: A, D, E, N
    _f("nav_status", "a", optional=True),  # NMEA 4.10 only: A safe, C caution, U unsafe, V not valid
), max_chars=74)

# 4.2.10 Estimated Error Information (Garmin proprietary)
PGRME = SentenceSpec("PGRME", (
    _f("hpe", "x.x"), _f("hpe_unit", "=M"),   # 0.0 to 999.9 m
    _f("vpe", "x.x"), _f("vpe_unit", "=M"),
    _f("epe", "x.x"), _f("epe_unit", "=M"),
), proprietary=True, max_chars=35)

# Track Made Good and Ground Speed
VTG = SentenceSpec("VTG", (
    _f("course_true", "ddd"), _f("true_ref", "=T"),   # 000 to 359 degrees
    _f("course_mag", "ddd"), _f("mag_ref", "=M"),     # 000 to 359 degrees
    _f("speed_knots", "ddd.d"), _f("knots_unit", "=N"),  # 000.0 to 999.9 knots
    _f("speed_kmh", "dddd.d"), _f("kmh_unit", "=K"),     # 0000.0 to 1851.8 km/h
    _f("mode", "a", optional=True),  # NMEA 2.30 only: A, D, E, N
), max_chars=42)

# 4.2.9 Geographic Position
GLL = SentenceSpec("GLL", (
    _f("lat", "ddmm.mmmm"), _f("lat_dir", "N/S"),
    _f("lon", "dddmm.mmmm"), _f("lon_dir", "E/W"),
    _f("utc_time", "hhmmss"),
    _f("status", "a"),               # A valid, V receiver warning
    _f("mode", "a", optional=True),  # NMEA 2.30 only
), max_chars=44)

# Time and date (NMEA 0183; not a GPS 15L sentence): local zone 00,00 on every receiver here
ZDA = SentenceSpec("ZDA", (
    _f("utc_time", "hhmmss"), _f("day", "dd"), _f("month", "dd"), _f("year", "dddd"),
    _f("zone_hours", "dd"), _f("zone_minutes", "dd"),
))

# 4.2.14 3D velocity information (Garmin proprietary), m/s
PGRMV = SentenceSpec("PGRMV", (
    _f("east", "x.x"), _f("north", "x.x"), _f("up", "x.x"),
), proprietary=True, max_chars=32)

# 4.2.11 GPS fix data (Garmin proprietary)
PGRMF = SentenceSpec("PGRMF", (
    _f("gps_week", "x"),             # 0 to 1023
    _f("gps_seconds", "x"),          # 0 to 604799
    _f("date", "ddmmyy"), _f("utc_time", "hhmmss"),
    _f("leap_seconds", "x"),         # GPS - UTC, s
    _f("lat", "ddmm.mmmm"), _f("lat_dir", "N/S"),
    _f("lon", "dddmm.mmmm"), _f("lon_dir", "E/W"),
    _f("mode", "a"),                 # M manual, A automatic
    _f("fix_type", "x"),             # 0 no fix, 1 2D, 2 3D
    _f("speed_kmh", "x"),            # 0 to 1851 km/h
    _f("course", "x"),               # 0 to 359 degrees true
    _f("pdop", "x"), _f("tdop", "x"),  # rounded to integers 0 to 9
), proprietary=True, max_chars=82)

# 4.2.15 DGPS beacon information (Garmin proprietary)
PGRMB = SentenceSpec("PGRMB", (
    _f("beacon_khz", "x.x"), _f("beacon_bps", "x"), _f("snr_db", "x"), _f("strength", "x"),
    _f("distance_km", "x"), _f("distance_unit", "=K"), _f("beacon_status", "x"),
    _f("fix_source", "a"),           # R RTCM, W WAAS, N non-differential
    _f("dgps_mode", "a"),            # A automatic, W WAAS only, R RTCM only, N none
), proprietary=True, max_chars=40)

# 4.2.12 Map datum (Garmin proprietary)
PGRMM = SentenceSpec("PGRMM", (_f("datum", "c--c"),), proprietary=True, max_chars=32)

# 4.2.13 Sensor status information (Garmin proprietary), once per minute
PGRMT = SentenceSpec("PGRMT", (
    _f("product", "c--c"), *(_f(f"status_{k}", "c--c") for k in range(2, 10)),
), proprietary=True, max_chars=50)


# Routes (NMEA 0183): what a Garmin handheld sends while a route is active; no GPS 15L
# sends it. The waypoint identifiers follow the route number; an empty route has none.
RTE = SentenceSpec("RTE", (
    _f("num_messages", "x"), _f("msg_num", "x"),
    _f("mode", "c--c"),              # c complete route, w working route (lower case)
    _f("route", "c--c"),
))


@functools.lru_cache(maxsize=None)
def gsv_spec(blocks: int = 4, signal_id: bool = False) -> SentenceSpec:
    """GSV with ``blocks`` satellite blocks (a receiver that does not pad its last
    sentence sends fewer than four) and, for NMEA 4.10, the signal ID at the end."""
    if not 0 <= blocks <= 4:
        raise ValueError(f"GSV holds 0 to 4 satellite blocks, got {blocks}")
    fields = GSV.fields[:3 + 4 * blocks]
    if signal_id:
        fields += (_f("signal_id", "x"),)
    return SentenceSpec("GSV", fields, max_chars=GSV.max_chars)


#: The order in which a GPS 15L sends the sentences of one burst (Table 3 of the
#: GPS 15H & 15L Technical Specifications Rev. D).
TRANSMIT_ORDER = ("RMC", "GGA", "GSA", "GSV", "PGRME", "GLL", "VTG", "PGRMV", "PGRMF", "PGRMB", "PGRMM",
                  "PGRMT")

SPECS = {s.type: s for s in (GGA, GSA, GSV, RMC, PGRME, VTG, GLL, ZDA, PGRMV, PGRMF, PGRMB, PGRMM, PGRMT, RTE)}
