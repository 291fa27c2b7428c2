"""One renderer for every receiver profile: a fix's values -> the sentences of its burst.

:class:`FixReport` is what a receiver knows at one fix (time, position, motion, the
sky, DGPS, its own error estimates); :func:`render_burst` turns it into the sentences
a :class:`~nmea.profiles.ReceiverProfile` sends, in its order and formats. Physical
values are rounded once, on the whole field, as in :mod:`nmea.garmin`.
"""
from __future__ import annotations

import datetime
import functools
import math
from dataclasses import dataclass
from typing import Any, Callable

from nmea.checksum import NmeaError
from nmea.garmin import course_integer_deg
from nmea.profiles import KNOWN_TYPES, ReceiverProfile, Rule
from nmea.sentences import SPECS, Field, SentenceSpec, gsv_spec, quantize_dm, render

#: GPS time began at 1980-01-06 00:00 UTC; PGRMF counts weeks modulo 1024.
GPS_EPOCH = datetime.date(1980, 1, 6)
GPS_WEEK_ROLLOVER = 1024
#: NMEA 4.10 system IDs of the GSA (and GNSS) sentences, by GSV talker.
SYSTEM_IDS = {"GP": 1, "GL": 2, "GA": 3, "BD": 4, "GB": 4}
#: PRNs a GSA lists; satellites a GSV sentence describes.
GSA_SLOTS = 12
GSV_SATS_PER_SENTENCE = 4
#: Knots and km/h per m/s (the international nautical mile is 1852 m).
KNOTS_PER_MPS = 3600.0 / 1852.0
KMH_PER_MPS = 3.6


@dataclass(frozen=True)
class Satellite:
    """One satellite in view: its system (GSV talker), PRN, position in the sky, C/No
    (None: not tracked), whether the fix uses it, and the receiver channel it is on."""

    system: str
    prn: int
    elevation_deg: float
    azimuth_deg: float
    snr_db: int | None
    used: bool
    channel: int


@dataclass(frozen=True)
class FixReport:
    """What the receiver reports at one fix.

    Attributes
    ----------
    index : int
        Fixes since power-on (sentence rates and GSV rotation count them).
    utc : float or (int, int, float)
        UTC seconds of day, or (h, m, s) with s >= 60 during a leap second.
    date : datetime.date
        UTC date.
    valid : bool
        A position fix; False sends the profile's no-fix forms.
    lat_deg, lon_deg : float or None
        Position, north/east positive (with no fix: the last one, or None).
    alt_msl_m, geoid_sep_m : float
        Height above mean sea level and geoid height above the ellipsoid, m.
    speed_mps, course_deg : float
        Ground speed and course over ground (true).
    vel_enu_mps : (float, float, float)
        East, north, up velocity (PGRMV).
    quality : int
        GGA fix quality: 1 GPS, 2 differential.
    num_sats, hdop, pdop, vdop, tdop
        Satellites used and dilutions of precision.
    epe_h_m, epe_v_m, epe_m : float
        Estimated horizontal, vertical and overall errors (PGRME), m; ``epe_m`` None:
        the root sum of squares of the other two.
    mag_var_deg : float or None
        Magnetic variation, east positive (None: the receiver has none).
    dgps_age_s, dgps_station : float or None, int or None
        RTCM correction age and station (None without RTCM corrections).
    leap_seconds : int
        GPS - UTC, s.
    satellites : tuple of Satellite
    """

    index: int
    utc: Any
    date: datetime.date
    valid: bool
    lat_deg: float | None = None
    lon_deg: float | None = None
    alt_msl_m: float = 0.0
    geoid_sep_m: float = 0.0
    speed_mps: float = 0.0
    course_deg: float = 0.0
    vel_enu_mps: tuple = (0.0, 0.0, 0.0)
    quality: int = 1
    num_sats: int = 0
    hdop: float = 1.0
    pdop: float = 1.0
    vdop: float = 1.0
    tdop: float = 1.0
    epe_h_m: float = 0.0
    epe_v_m: float = 0.0
    epe_m: float | None = None
    mag_var_deg: float | None = None
    dgps_age_s: float | None = None
    dgps_station: int | None = None
    leap_seconds: int = 15
    satellites: tuple = ()

    @property
    def fix_3d(self) -> bool:
        return self.num_sats >= 4

    @property
    def mode(self) -> str:
        """NMEA 2.30 mode indicator: A autonomous, D differential, N no fix."""
        if not self.valid:
            return "N"
        return "D" if self.quality == 2 else "A"


@dataclass(frozen=True)
class Options:
    """Settings that override a profile (the bench's ``[gps]`` keys)."""

    talker: str = ""
    mode_letter: bool = False
    time_decimals: int | None = None


class Renderer:
    """A profile made ready to render: its sentence specs built once.

    Parameters
    ----------
    profile : ReceiverProfile
    types : tuple of str or None
        Another sentence set (sent in the profile's order, then :data:`KNOWN_TYPES`
        order); None: the profile's own.
    options : Options
    """

    def __init__(self, profile: ReceiverProfile, types: tuple[str, ...] | None = None,
                 options: Options = Options()):
        self.profile = profile
        self.talker = options.talker or profile.talker
        self.mode_letter = options.mode_letter or profile.mode_letter
        self.time_decimals = profile.time_decimals if options.time_decimals is None else options.time_decimals
        own = {r.type: r for r in profile.sentences}
        if types is None:
            self.rules = profile.sentences
        else:
            unknown = [t for t in types if t not in KNOWN_TYPES]
            if unknown:
                raise NmeaError(f"sentence types {unknown} unknown; expected some of {KNOWN_TYPES}")
            # A set given by name goes out in the GPS 15L's Table 3 order.
            self.rules = tuple(own.get(t, Rule(t, every=60) if t == "PGRMT" else Rule(t))
                               for t in KNOWN_TYPES if t in types)
        overrides = dict(profile.formats)
        self._specs = {t: self._spec(spec, overrides) for t, spec in SPECS.items() if t != "GSV"}
        self._gsv_overrides = overrides
        self._builders: dict[str, Callable[[FixReport], list[str]]] = {
            "GGA": self._gga, "RMC": self._rmc, "VTG": self._vtg, "GLL": self._gll, "GSA": self._gsa,
            "GSV": self._gsv, "ZDA": self._zda, "PGRME": self._pgrme, "PGRMV": self._pgrmv,
            "PGRMF": self._pgrmf, "PGRMB": self._pgrmb, "PGRMM": self._pgrmm, "PGRMT": self._pgrmt,
            "RTE": self._rte}

    def _spec(self, spec: SentenceSpec, overrides: dict) -> SentenceSpec:
        """The profile's formats of one sentence type."""
        for f in spec.fields:
            code = overrides.get(f"{spec.type}.{f.name}")
            if code is None and f.fmt.startswith("hhmmss"):
                code = "hhmmss" + ("." + "s" * self.time_decimals if self.time_decimals else "")
            if code is None and f.fmt in ("ddmm.mmmm", "dddmm.mmmm"):
                code = f.fmt.split(".")[0] + "." + "m" * self.profile.minute_decimals
            if code is not None and code != f.fmt:
                spec = spec.with_format(f.name, code)
        return spec

    # -- the burst -----------------------------------------------------------------
    def render(self, report: FixReport) -> list[str]:
        """The sentences of one fix, in transmit order."""
        out: list[str] = []
        k = report.index
        for rule in self.rules:
            if k % rule.every == rule.phase % rule.every:
                out.extend(self._builders[rule.type](report))
        return out

    def _emit(self, spec: SentenceSpec, values: dict, talker: str | None = None) -> str:
        if not values.pop("_valid", True) and self.profile.no_fix.blank_units:
            spec = _blank_units(spec)
            for name, fmt, _, _ in spec.layout:
                values.setdefault(name, None)
        return render(spec, values, talker=talker or self.talker)

    # -- shared field values ---------------------------------------------------------
    def _position(self, r: FixReport) -> dict:
        keep = r.valid or self.profile.no_fix.keeps_position
        if not keep or r.lat_deg is None or r.lon_deg is None:
            return {"lat": None, "lat_dir": None, "lon": None, "lon_dir": None}
        d = self.profile.minute_decimals
        lat, lon = quantize_dm(r.lat_deg, d), quantize_dm(r.lon_deg, d)
        return {"lat": lat, "lat_dir": lat, "lon": lon, "lon_dir": lon}

    def _course(self, spec: SentenceSpec, name: str, course_deg: float) -> float | int:
        """A course as the field's format shows it, wrapped into [0, 360)."""
        code = spec.formats[name]
        if "." not in code:
            return course_integer_deg(course_deg)
        decimals = len(code.split(".")[1])
        scale = 10 ** decimals
        return (round(course_deg % 360.0 * scale) % (360 * scale)) / scale

    def _mode(self, r: FixReport) -> str | None:
        return r.mode if self.mode_letter else None

    def _nav_status(self, r: FixReport) -> str | None:
        # NMEA 4.10: V (not valid for navigation: no integrity monitoring) is what the
        # receivers here send with and without a fix.
        return "V" if self.profile.nmea_version == "4.10" else None

    # -- one builder per sentence type -------------------------------------------------
    def _gga(self, r: FixReport) -> list[str]:
        nf = self.profile.no_fix
        station: int | str | None = r.dgps_station  # a profile's SBAS station is text ("0000")
        if station is None and r.quality == 2 and self.profile.sbas_station is not None:
            station = self.profile.sbas_station
        if station is None and self.profile.dgps_station_always:
            station = "0000"
        values: dict[str, Any]
        if r.valid:
            values = {"quality": r.quality, "num_sats": r.num_sats, "hdop": r.hdop, "alt_msl": r.alt_msl_m,
                      "geoid_sep": r.geoid_sep_m, "dgps_age": r.dgps_age_s}
        else:
            values = {"quality": 0, "num_sats": 0, "hdop": nf.hdop, "alt_msl": None,
                      "geoid_sep": nf.geoid_sep_m, "dgps_age": None, "_valid": False}
            if not self.profile.dgps_station_always:
                station = None
        values.update(utc_time=r.utc, dgps_station=_station(station), **self._position(r))
        return [self._emit(self._specs["GGA"], values)]

    def _rmc(self, r: FixReport) -> list[str]:
        spec, nf = self._specs["RMC"], self.profile.no_fix
        speed: float | None
        course: float | int | None
        if r.valid or nf.rmc_motion_zero:
            speed = r.speed_mps * KNOTS_PER_MPS if r.valid else 0.0
            course = self._course(spec, "course_true", r.course_deg if r.valid else 0.0)
        else:
            speed = course = None
        var = r.mag_var_deg if (r.valid or nf.keeps_variation) else None
        values = {"utc_time": r.utc, "status": "A" if r.valid else "V", **self._position(r),
                  "speed_knots": speed, "course_true": course, "date": r.date,
                  "mag_var": None if var is None else abs(var), "mag_var_dir": var,
                  "mode": self._mode(r), "nav_status": self._nav_status(r), "_valid": r.valid}
        return [self._emit(spec, values)]

    def _vtg(self, r: FixReport) -> list[str]:
        spec = self._specs["VTG"]
        values: dict[str, Any]
        if r.valid:
            course = self._course(spec, "course_true", r.course_deg)
            mag = (None if r.mag_var_deg is None
                   else self._course(spec, "course_mag", r.course_deg - r.mag_var_deg))
            values = {"course_true": course, "course_mag": mag, "speed_knots": r.speed_mps * KNOTS_PER_MPS,
                      "speed_kmh": r.speed_mps * KMH_PER_MPS}
        else:
            values = {"course_true": None, "course_mag": None, "speed_knots": None, "speed_kmh": None,
                      "_valid": False}
        values["mode"] = self._mode(r)
        return [self._emit(spec, values)]

    def _gll(self, r: FixReport) -> list[str]:
        values = {**self._position(r), "utc_time": r.utc, "status": "A" if r.valid else "V",
                  "mode": self._mode(r), "_valid": r.valid}
        return [self._emit(self._specs["GLL"], values)]

    def _gsa(self, r: FixReport) -> list[str]:
        spec, p = self._specs["GSA"], self.profile
        out = []
        for system in p.systems:
            used = [s for s in r.satellites if s.system == system and s.used] if r.valid else []
            slots: list[int | None] = [None] * GSA_SLOTS
            if p.gsa_slots == "channels":
                for s in used:
                    if 1 <= s.channel <= GSA_SLOTS:
                        slots[s.channel - 1] = s.prn
            else:
                # From the first field on, in channel order (a receiver lists its channels).
                for i, s in enumerate(sorted(used, key=lambda s: s.channel)[:GSA_SLOTS]):
                    slots[i] = s.prn
            dops = (r.pdop, r.hdop, r.vdop) if r.valid else (p.no_fix.dops,) * 3
            values = {"mode": "A", "fix_type": (3 if r.fix_3d else 2) if r.valid else 1,
                      "pdop": dops[0], "hdop": dops[1], "vdop": dops[2],
                      "system_id": SYSTEM_IDS[system] if p.nmea_version == "4.10" else None,
                      **{f"prn_{i:02d}": prn for i, prn in enumerate(slots, start=1)}}
            out.append(self._emit(spec, values, talker=self.talker if len(p.systems) > 1 else None))
        return out

    def _gsv(self, r: FixReport) -> list[str]:
        p = self.profile
        out = []
        for system in p.systems:
            sats = [s for s in r.satellites if s.system == system]
            if not r.valid and not p.no_fix.lists_sky:
                sats = []
            # A multi-GNSS receiver (GN talker) sends each system's GSV with its own talker.
            sentences = self._gsv_cycle(sats, tracked=r.valid, talker=system if p.talker == "GN" else None)
            if p.gsv_per_fix:
                start = (r.index * p.gsv_per_fix) % len(sentences)
                sentences = (sentences * 2)[start:start + min(p.gsv_per_fix, len(sentences))]
            out.extend(sentences)
        return out

    def _gsv_cycle(self, sats: list, tracked: bool, talker: str | None) -> list[str]:
        p, per = self.profile, GSV_SATS_PER_SENTENCE
        signal = p.nmea_version == "4.10"
        count = max(1, -(-len(sats) // per))
        out = []
        for k in range(count):
            chunk = sats[k * per:(k + 1) * per]
            blocks = per if p.gsv_padded else len(chunk)
            spec = _formatted_gsv(blocks, signal, tuple(sorted(self._gsv_overrides.items())))
            values: dict = {"num_messages": count, "msg_num": k + 1, "num_sv_in_view": len(sats)}
            for slot in range(blocks):
                s = chunk[slot] if slot < len(chunk) else None
                values.update({
                    f"prn_{slot + 1}": None if s is None else s.prn,
                    f"elevation_{slot + 1}": None if s is None else round(s.elevation_deg),
                    f"azimuth_{slot + 1}": None if s is None else course_integer_deg(s.azimuth_deg),
                    f"snr_{slot + 1}": None if s is None or not tracked else s.snr_db})
            if signal:
                values["signal_id"] = 0    # 0: all signals of the system (as the L76K sends it)
            out.append(render(spec, values, talker=talker or self.talker))
        return out

    def _zda(self, r: FixReport) -> list[str]:
        values = {"utc_time": r.utc, "day": r.date.day, "month": r.date.month, "year": r.date.year,
                  "zone_hours": 0, "zone_minutes": 0}
        return [self._emit(self._specs["ZDA"], values)]

    def _pgrme(self, r: FixReport) -> list[str]:
        values: dict[str, float | None]
        if r.valid:
            epe = math.hypot(r.epe_h_m, r.epe_v_m) if r.epe_m is None else r.epe_m
            values = {"hpe": r.epe_h_m, "vpe": r.epe_v_m, "epe": epe}
        else:
            values = {"hpe": None, "vpe": None, "epe": None}
        return [self._emit(self._specs["PGRME"], values)]

    def _pgrmv(self, r: FixReport) -> list[str]:
        e, n, u = r.vel_enu_mps if r.valid else (None, None, None)
        return [self._emit(self._specs["PGRMV"], {"east": e, "north": n, "up": u})]

    def _pgrmf(self, r: FixReport) -> list[str]:
        week, seconds = gps_week_seconds(r.date, r.utc, r.leap_seconds)
        values = {"gps_week": week % GPS_WEEK_ROLLOVER, "gps_seconds": seconds, "date": r.date,
                  "utc_time": r.utc, "leap_seconds": r.leap_seconds, **self._position(r), "mode": "A",
                  "fix_type": (2 if r.fix_3d else 1) if r.valid else 0,
                  "speed_kmh": round(r.speed_mps * KMH_PER_MPS) if r.valid else 0,
                  "course": course_integer_deg(r.course_deg) if r.valid else 0,
                  "pdop": min(9, round(r.pdop)) if r.valid else 0, "tdop": min(9, round(r.tdop)) if r.valid else 0}
        return [self._emit(self._specs["PGRMF"], values)]

    def _pgrmb(self, r: FixReport) -> list[str]:
        # The GPS 17N capture's beacon fields (no beacon receiver fitted: 0.0 kHz, 200 bps),
        # the fix source (W WAAS, R RTCM, N none) and DGPS mode W (WAAS only).
        source = "N" if r.quality != 2 or not r.valid else ("R" if r.dgps_station is not None else "W")
        values = {"beacon_khz": 0.0, "beacon_bps": 200, "snr_db": None, "strength": None, "distance_km": None,
                  "beacon_status": None, "fix_source": source, "dgps_mode": "W"}
        return [self._emit(self._specs["PGRMB"], values)]

    def _pgrmm(self, r: FixReport) -> list[str]:
        return [self._emit(self._specs["PGRMM"], {"datum": self.profile.datum})]

    def _pgrmt(self, r: FixReport) -> list[str]:
        values = {"product": self.profile.product or "GPS", **{f"status_{k}": None for k in range(2, 10)}}
        return [self._emit(self._specs["PGRMT"], values)]


    def _rte(self, r: FixReport) -> list[str]:
        # The empty active route of the Garmin handheld captures (gpsd garmin48.log).
        return [self._emit(self._specs["RTE"], {"num_messages": 1, "msg_num": 1, "mode": "c", "route": "0"})]


def _station(station: int | str | None) -> int | None:
    if station is None:
        return None
    return int(station)


@functools.lru_cache(maxsize=None)
def _formatted_gsv(blocks: int, signal: bool, overrides: tuple) -> SentenceSpec:
    spec = gsv_spec(blocks, signal)
    for name, code in overrides:
        kind, _, fname = name.partition(".")
        if kind == "GSV" and fname in spec.field_names:
            spec = spec.with_format(fname, code)
    return spec


@functools.lru_cache(maxsize=None)
def _blank_units(spec: SentenceSpec) -> SentenceSpec:
    """The spec with its unit letters turned into fields that are empty when not given."""
    fields = tuple(Field(f.name, "a", f.optional) if f.fmt.startswith("=") else f for f in spec.fields)
    return SentenceSpec(spec.type, fields, spec.proprietary, spec.max_chars)


def gps_week_seconds(date: datetime.date, utc, leap_seconds: int) -> tuple[int, int]:
    """GPS week (not wrapped) and whole seconds of week of a UTC date and time of day."""
    if isinstance(utc, tuple):
        h, m, s = utc
        utc_s = h * 3600 + m * 60 + s
    else:
        utc_s = utc
    total = (date - GPS_EPOCH).days * 86400 + int(utc_s) + leap_seconds
    week, seconds = divmod(total, 7 * 86400)
    return week, seconds


def render_burst(profile: ReceiverProfile, report: FixReport, types: tuple[str, ...] | None = None,
                 options: Options = Options()) -> list[str]:
    """The sentences ``profile`` sends for one fix (a convenience over :class:`Renderer`)."""
    return Renderer(profile, types, options).render(report)
