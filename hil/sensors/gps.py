"""Garmin GPS 15L receiver model: truth state in a local frame -> NMEA sentences.

One call of :meth:`GpsReceiver.epoch` is one fix. The caller calls it at the
fix instants (every :data:`FIX_PERIOD_S` of simulated time) with the antenna's
position and inertial (ground) velocity in the local NED frame, and sends the
returned sentences back to back from the fix instant on (the GPS 15L starts
each burst on the second boundary, spec 4.2.1); :func:`byte_schedule` gives the
ACLK tick at which each byte has arrived.

Conventions (see docs/gps-and-nmea.md):

* Height: by default the flat-earth reading of the 6-DOF, height above the
  ellipsoid = h0 - D (``LocalFrame.flat_earth_to_geodetic``), with the
  horizontal position from the tangent plane; ``height_model="tangent-plane"``
  uses the exact tangent-plane point instead.
* MSL altitude = ellipsoidal height - geoid separation (constant over the area).
* Course over ground and ground speed come from the horizontal inertial velocity.
* Latency: the model keeps the states it is given (:meth:`GpsReceiver.observe`
  at the dynamics rate, plus every epoch) and reports the state ``latency_s``
  before the fix instant, interpolated linearly; the time field still shows the
  fix instant.
* Noise: a numpy Generator seeded from ``seed`` draws six normals per epoch,
  always, so the same seed and inputs give the same bytes whatever the
  dropouts are (they are drawn 64 epochs at a time: the same stream).
"""
from __future__ import annotations

import bisect
import datetime
import functools
import math
import numbers
from dataclasses import dataclass

import numpy as np

from hil.earth import LocalFrame
from hil.sensors.magnetic import declination_deg
from hil.sensors.receiver_time import Acquisition, leap_seconds_on, utc_at
from hil.sensors.sky import sky
from nmea.burst import FixReport, Options, Renderer
from nmea.profiles import KNOWN_TYPES, PROFILES

#: MSP430 ACLK, Hz: the 32.768 kHz watch crystal (the listing's configUART
#: divides it by 3.41 for 9600 baud: "32k/9600").
ACLK_HZ = 32768
#: UART0 rate of the flight computer and the GPS 15L as configured (thesis 7.1), baud.
DEFAULT_BAUD = 9600
#: Bits on the wire per byte at 8N1 (start, 8 data, stop): NMEA 0183 serial format.
UART_BITS_PER_BYTE = 10
#: One fix per second (GPS 15L spec 4.2.1, thesis 7.1).
FIX_PERIOD_S = 1.0
#: Knots per m/s: the international nautical mile is 1852 m.
KNOTS_PER_MPS = 3600.0 / 1852.0
#: km/h per m/s.
KMH_PER_MPS = 3.6

# Synthetic DOP and error figures for GSA, PGRMF and PGRME (the sky is hil.sensors.sky).
_VDOP_PER_HDOP = 1.5
_TDOP_PER_HDOP = 0.8
_UERE_M = 5.0
#: Fewer satellites used than this is no fix (three give a 2D fix with the altitude held).
MIN_SATS_FOR_FIX = 3

SENTENCE_SETS = {
    "gga+vtg": ("GGA", "VTG"),                          # what the thesis configures (7.1)
    "garmin-default": ("RMC", "GGA", "GSA", "GSV", "PGRME"),
}
HEIGHT_MODELS = ("flat-earth", "tangent-plane")
DGPS_MODES = ("none", "sbas", "rtcm")
DROPOUT_MODES = ("no-fix", "silence")
#: Normals per epoch (3 position, 3 velocity axes), drawn whatever the epoch sends.
_DRAWS_PER_EPOCH = 6
# Epochs of normals drawn in one call: numpy fills an array one normal after the
# other, so the stream is that of one call per epoch, for a fraction of the cost.
_DRAW_BLOCK_EPOCHS = 64


def _is_real(x) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool) and math.isfinite(x)


@dataclass(frozen=True)
class Dropout:
    """A window ``t0_s <= t < t1_s`` without a fix: ``no-fix`` sentences or ``silence``."""

    t0_s: float
    t1_s: float
    mode: str = "no-fix"

    def __post_init__(self):
        if not (_is_real(self.t0_s) and _is_real(self.t1_s) and self.t0_s < self.t1_s):
            raise ValueError(f"Dropout: expected finite t0_s < t1_s, got ({self.t0_s!r}, {self.t1_s!r})")
        if self.mode not in DROPOUT_MODES:
            raise ValueError(f"Dropout.mode: expected one of {DROPOUT_MODES}, got {self.mode!r}")


@dataclass(frozen=True)
class Glitch:
    """A window ``t0_s <= t < t1_s`` in which the reported position jumps by (dn, de, dd) m."""

    t0_s: float
    t1_s: float
    dn_m: float
    de_m: float
    dd_m: float = 0.0

    def __post_init__(self):
        if not (_is_real(self.t0_s) and _is_real(self.t1_s) and self.t0_s < self.t1_s):
            raise ValueError(f"Glitch: expected finite t0_s < t1_s, got ({self.t0_s!r}, {self.t1_s!r})")
        for name in ("dn_m", "de_m", "dd_m"):
            if not _is_real(getattr(self, name)):
                raise ValueError(f"Glitch.{name}: expected a finite number, got {getattr(self, name)!r}")


def resolve_sentence_set(name: str) -> tuple[str, ...] | None:
    """Sentence types of a set: a name of SENTENCE_SETS or types joined by ``+``.

    Returns the types in the GPS 15L transmit order (spec Table 3, then ZDA and RTE); None for ``""``
    (the receiver profile's own set).
    """
    if not isinstance(name, str):
        raise ValueError(f"GpsConfig.sentence_set: expected a string, got {name!r}")
    if name == "":
        return None
    if name in SENTENCE_SETS:
        return SENTENCE_SETS[name]
    types = [t.strip().upper() for t in name.split("+")]
    unknown = [t for t in types if t not in KNOWN_TYPES]
    if unknown or len(set(types)) != len(types):
        raise ValueError(f"GpsConfig.sentence_set {name!r}: expected one of {sorted(SENTENCE_SETS)} or "
                         f"distinct types from {KNOWN_TYPES} joined by '+'")
    return tuple(t for t in KNOWN_TYPES if t in types)


@dataclass(frozen=True)
class GpsConfig:
    """Receiver settings. Times in seconds of simulated time since the scenario start.

    A parameter record without range rules of its own: :func:`hil.compose.gps_config`
    makes it from the validated bench configuration, whose ranges are those the
    sentences can carry (``hdop`` 0.5 to 99.9, ``num_sats`` 0 to 12...).

    Attributes
    ----------
    start_utc_s : float
        UTC seconds of day at t = 0 (18:30:00 by default, as in the replay vector).
    start_date : datetime.date
        UTC date at t = 0 (RMC only).
    geoid_sep_m : float
        Geoid height above the ellipsoid, m (GGA field 11; about -22 m at the origin).
    hdop, num_sats
        Reported HDOP and satellites used.
    pos_noise_m, alt_noise_m : float
        1-sigma position error per horizontal axis and vertically, m.
    noise_tau_s : float
        Correlation time of the position error (first-order Gauss-Markov); 0 = white.
    vel_noise_mps : float
        1-sigma white error per horizontal velocity axis, m/s.
    latency_s : float
        Age of the reported state at the fix instant, s.
    dropouts, glitches : tuple
        :class:`Dropout` / :class:`Glitch` windows (tuples ``(t0, t1[, mode])`` and
        ``(t0, t1, dn, de[, dd])`` are accepted).
    mode_field : bool
        Append the NMEA 2.30 mode indicator to VTG and RMC (False: as the profile).
    sentence_set : str
        ``""`` (the profile's), ``"gga+vtg"``, ``"garmin-default"`` or types joined by ``+``.
    time_decimals : int or None
        Decimals on the time field (None: the profile's; > 0 on a GPS 15L is a fault).
    mag_var_deg : float or None
        Magnetic variation, east positive: fills the VTG magnetic course and
        the RMC variation; None: the geomagnetic model's where the receiver fills
        them (``magnetic`` or the profile), else empty.
    height_model : str
        ``"flat-earth"`` (h = h0 - D) or ``"tangent-plane"``.
    talker : str
        ``""`` (the profile's), ``"GP"`` or e.g. ``"GN"``.
    receiver : str
        Receiver profile, a name of :data:`nmea.profiles.PROFILES`.
    magnetic : bool
        Fill the magnetic fields even where the profile leaves them empty.
    dgps : str
        ``"none"``, ``"sbas"`` (WAAS/EGNOS: quality 2) or ``"rtcm"`` (quality 2 with the
        correction age ``dgps_age_s`` and station ``dgps_station`` in GGA).
    ttff_s, reacquisition_s : float
        No fix before ``ttff_s``, nor for ``reacquisition_s`` after a dropout ends.
    utc_offset_s : float
        A jump of the receiver's UTC (a time-jump fault), s.
    leap_second_s : float or None
        A leap second is inserted after the first hh:mm:59 at or after this time.
    leap_seconds : int or None
        GPS - UTC reported (PGRMF); None: the count in force on the date.
    """

    start_utc_s: float = 66600.0
    start_date: datetime.date = datetime.date(2009, 8, 1)
    geoid_sep_m: float = -22.0
    hdop: float = 1.0
    num_sats: int = 8
    pos_noise_m: float = 0.0
    alt_noise_m: float = 0.0
    noise_tau_s: float = 0.0
    vel_noise_mps: float = 0.0
    latency_s: float = 0.0
    dropouts: tuple[Dropout, ...] = ()
    glitches: tuple[Glitch, ...] = ()
    mode_field: bool = False
    sentence_set: str = ""
    time_decimals: int | None = None
    mag_var_deg: float | None = None
    height_model: str = "flat-earth"
    talker: str = ""
    receiver: str = "garmin-15l"
    magnetic: bool = False
    dgps: str = "none"
    dgps_age_s: float = 2.0
    dgps_station: int = 0
    ttff_s: float = 0.0
    reacquisition_s: float = 0.0
    utc_offset_s: float = 0.0
    leap_second_s: float | None = None
    leap_seconds: int | None = None

    def __post_init__(self):
        # A plain parameter record: the ranges of its values are those of the bench
        # configuration (hil.config), checked when bench.toml is loaded.
        resolve_sentence_set(self.sentence_set)
        object.__setattr__(self, "dropouts", tuple(
            d if isinstance(d, Dropout) else Dropout(*d) for d in self.dropouts))
        object.__setattr__(self, "glitches", tuple(
            g if isinstance(g, Glitch) else Glitch(*g) for g in self.glitches))


@dataclass(frozen=True)
class GpsEpoch:
    """One fix: the sentences in transmit order and the values they report.

    The values are the receiver's measurement (noise, glitches and latency
    included) before rounding to the field resolution; None where the
    sentences carry nothing (no fix, silence).
    """

    t_s: float
    utc_s: float
    sentences: list[str]
    fix_valid: bool
    lat_deg: float | None
    lon_deg: float | None
    alt_msl_m: float | None
    course_deg: float | None
    speed_kmh: float | None

    @property
    def payload(self) -> bytes:
        """The sentences as the bytes on the wire."""
        return "".join(self.sentences).encode("ascii")


class GpsReceiver:
    """A seeded GPS receiver model (by default the GPS 15L as the thesis set it up).

    Parameters
    ----------
    config : GpsConfig
        Receiver settings.
    frame : LocalFrame
        The host's local frame (origin of N, E, D).
    seed : int
        Seed of the noise generator.
    """

    def __init__(self, config: GpsConfig, frame: LocalFrame, seed: int):
        if not isinstance(frame, LocalFrame):
            raise TypeError(f"frame must be a LocalFrame, got {type(frame).__name__}")
        self.config = config
        self.frame = frame
        self._rng = np.random.default_rng(seed)
        # States as tuples of plain floats: one fix needs six numbers, and numpy's
        # per-call overhead would cost more than the arithmetic (same bits either way).
        self._times: list[float] = []
        self._states: list[tuple[float, ...]] = []
        self._pos_err_m: tuple[float, ...] = (0.0, 0.0, 0.0)
        self._draws: list[list[float]] = []
        self._last_epoch_t: float | None = None
        self._last_lat_lon: tuple[float, float] | None = None
        # -- receiver profiles and behaviour in time (hil.sensors.receiver_time) --
        self._fix_index = 0
        self._acquisition = Acquisition()
        self._last_mag_var: float | None = None

    @property
    def config(self) -> GpsConfig:
        """The settings; assigning a new GpsConfig between epochs (e.g. a fault that
        changes the noise or the sentence set) keeps the noise stream and the history."""
        return self._config

    @config.setter
    def config(self, config: GpsConfig) -> None:
        if not isinstance(config, GpsConfig):
            raise TypeError(f"config must be a GpsConfig, got {type(config).__name__}")
        self._renderer = _renderer(config.receiver, resolve_sentence_set(config.sentence_set), config.talker,
                                   config.mode_field, config.time_decimals)
        self._config = config

    def observe(self, t_s: float, n_m, e_m, d_m, vn_mps, ve_mps, vd_mps) -> None:
        """Record the antenna state at t_s (needed between epochs only when latency_s > 0)."""
        values = (n_m, e_m, d_m, vn_mps, ve_mps, vd_mps)
        try:
            state = tuple(map(float, values))
            finite = _is_real(t_s) and all(map(math.isfinite, state))
        except (TypeError, ValueError):
            finite = False
        if not finite:
            raise ValueError(f"GpsReceiver.observe: non-finite time or state at t={t_s!r}: {values}")
        if self._times and t_s < self._times[-1]:
            raise ValueError(f"GpsReceiver: time went backwards, {t_s} s after {self._times[-1]} s")
        if self._times and t_s == self._times[-1]:
            self._states[-1] = state
        else:
            self._times.append(float(t_s))
            self._states.append(state)

    def _state_at(self, t_s: float) -> tuple[float, ...]:
        i = bisect.bisect_right(self._times, t_s)
        if i == 0:
            return self._states[0]          # before the first state: hold it
        if i == len(self._times):
            return self._states[-1]
        t0, t1 = self._times[i - 1], self._times[i]
        w = (t_s - t0) / (t1 - t0)
        return tuple((1.0 - w) * a + w * b for a, b in zip(self._states[i - 1], self._states[i]))

    def _forget_before(self, t_s: float) -> None:
        keep = max(0, bisect.bisect_right(self._times, t_s) - 1)
        del self._times[:keep], self._states[:keep]

    def _noise(self, t_s: float, w: list[float]) -> tuple[float, ...]:
        c = self.config
        sigma = (c.pos_noise_m, c.pos_noise_m, c.alt_noise_m)
        if c.noise_tau_s > 0 and self._last_epoch_t is not None:
            a = math.exp(-(t_s - self._last_epoch_t) / c.noise_tau_s)
            k = math.sqrt(1.0 - a * a)
            self._pos_err_m = tuple(a * e + k * s * wi for e, s, wi in zip(self._pos_err_m, sigma, w))
        else:
            self._pos_err_m = tuple(s * wi for s, wi in zip(sigma, w))
        return self._pos_err_m

    def epoch(self, t_s: float, n_m, e_m, d_m, vn_mps, ve_mps, vd_mps) -> GpsEpoch:
        """One fix at t_s from the antenna's NED position (m) and ground velocity (m/s).

        Returns
        -------
        GpsEpoch
        """
        c = self.config
        if self._last_epoch_t is not None and t_s <= self._last_epoch_t:
            raise ValueError(f"GpsReceiver.epoch: t={t_s} s is not after the previous fix at "
                             f"{self._last_epoch_t} s")
        self.observe(t_s, n_m, e_m, d_m, vn_mps, ve_mps, vd_mps)
        w = self._epoch_draws()
        t_state = t_s - c.latency_s
        state = self._state_at(t_state)
        self._forget_before(t_state)
        pos_err = self._noise(t_s, w[:3])
        self._last_epoch_t = t_s

        # -- from here on: the receiver profile's output (nmea.burst) --------------------
        utc_s, utc_field, date, leap = self._utc(t_s)
        index, self._fix_index = self._fix_index, self._fix_index + 1

        modes = {d.mode for d in c.dropouts if d.t0_s <= t_s < d.t1_s}
        has_fix = self._acquisition.has_fix(t_s, bool(modes), c.ttff_s, c.reacquisition_s)
        if "silence" in modes:
            return GpsEpoch(t_s, utc_s, [], False, None, None, None, None, None)
        if not has_fix or c.num_sats < MIN_SATS_FOR_FIX:
            lat, lon = self._last_lat_lon or (None, None)
            report = FixReport(index, utc_field, date, False, lat, lon, mag_var_deg=self._last_mag_var,
                               leap_seconds=leap, satellites=sky(self._renderer.profile.systems, c.num_sats))
            return GpsEpoch(t_s, utc_s, self._renderer.render(report), False, lat, lon, None, None, None)

        lat, lon, h = self._position(t_s, state, pos_err)
        alt_msl = h - c.geoid_sep_m
        vn = state[3] + c.vel_noise_mps * w[3]
        ve = state[4] + c.vel_noise_mps * w[4]
        speed_mps = math.hypot(vn, ve)
        course = math.degrees(math.atan2(ve, vn)) % 360.0
        self._last_lat_lon = (lat, lon)

        mag_var = c.mag_var_deg
        if mag_var is None and (c.magnetic or self._renderer.profile.magnetic):
            mag_var = declination_deg(lat, lon, date, h)
        self._last_mag_var = mag_var
        vdop = c.hdop * _VDOP_PER_HDOP
        rtcm = c.dgps == "rtcm"
        report = FixReport(
            index, utc_field, date, True, lat, lon, alt_msl_m=alt_msl, geoid_sep_m=c.geoid_sep_m,
            speed_mps=speed_mps, course_deg=course, vel_enu_mps=(ve, vn, -state[5]),
            quality=1 if c.dgps == "none" else 2, num_sats=c.num_sats, hdop=c.hdop,
            pdop=math.hypot(c.hdop, vdop), vdop=vdop, tdop=c.hdop * _TDOP_PER_HDOP,
            epe_h_m=c.hdop * _UERE_M, epe_v_m=vdop * _UERE_M, mag_var_deg=mag_var,
            dgps_age_s=c.dgps_age_s if rtcm else None, dgps_station=c.dgps_station if rtcm else None,
            leap_seconds=leap, satellites=sky(self._renderer.profile.systems, c.num_sats))
        return GpsEpoch(t_s, utc_s, self._renderer.render(report), True, lat, lon, alt_msl, course,
                        speed_mps * KMH_PER_MPS)

    def _position(self, t_s: float, state, pos_err) -> tuple[float, float, float]:
        """The reported (latitude, longitude in degrees, height in m): the true NED
        position with its error and the glitches in force at ``t_s``."""
        c = self.config
        n, e, d = state[0] + pos_err[0], state[1] + pos_err[1], state[2] + pos_err[2]
        for g in c.glitches:
            if g.t0_s <= t_s < g.t1_s:
                n, e, d = n + g.dn_m, e + g.de_m, d + g.dd_m
        to_geodetic = (self.frame.flat_earth_to_geodetic if c.height_model == "flat-earth"
                       else self.frame.ned_to_geodetic)
        return to_geodetic(n, e, d)

    def _utc(self, t_s: float) -> tuple:
        """The fix's UTC at ``t_s``: (seconds of the day, the time field as sent, the
        date, GPS - UTC in seconds), a leap second and a time jump taken into account."""
        c = self.config
        utc_total, in_leap, inserted = utc_at(c.start_utc_s, t_s, c.utc_offset_s, c.leap_second_s)
        utc_total = round(utc_total, self._renderer.time_decimals)
        utc_s = utc_total % 86400
        utc_field = _leap_field(utc_s) if in_leap else utc_s
        leap = (leap_seconds_on(c.start_date) if c.leap_seconds is None else c.leap_seconds) + inserted
        return utc_s, utc_field, self._utc_date(utc_total), leap

    def _epoch_draws(self) -> list[float]:
        """This epoch's normals: position n, e, d, then velocity n, e, d."""
        if not self._draws:
            block = self._rng.standard_normal((_DRAW_BLOCK_EPOCHS, _DRAWS_PER_EPOCH)).tolist()
            self._draws = block[::-1]
        return self._draws.pop()

    def _utc_date(self, utc_total_s: float) -> datetime.date:
        """UTC date of a time counted from 00:00 UTC of the start date, s."""
        return self.config.start_date + datetime.timedelta(days=int(utc_total_s // 86400))


@functools.lru_cache(maxsize=64)
def _renderer(receiver: str, types, talker: str, mode_field: bool, time_decimals) -> Renderer:
    """The profile's renderer for these settings (built once per setting: a fault that
    changes the configuration every few seconds finds it ready)."""
    return Renderer(PROFILES[receiver], types, Options(talker, mode_field, time_decimals))


def _leap_field(utc_s: float) -> tuple[int, int, float]:
    """The time field of an inserted leap second. UTC (already set back by it) reads
    hh:mm:59 again; the receiver shows hh:mm:60."""
    minute_start = math.floor(utc_s / 60.0) * 60
    h, m = divmod(int(minute_start % 86400) // 60, 60)
    return (h, m, utc_s - minute_start + 1.0)


def byte_schedule(sentences, baud: int = DEFAULT_BAUD, start_tick: int = 0, aclk_hz: int = ACLK_HZ,
                  bits_per_byte: int = UART_BITS_PER_BYTE) -> list[int]:
    """ACLK tick at which each byte of back-to-back sentences has fully arrived.

    Byte k (0-based over all sentences) ends its stop bit at
    ``(k + 1) * bits_per_byte / baud`` seconds after ``start_tick``; the tick
    returned is the first one at or after that instant (exact integer arithmetic).

    Parameters
    ----------
    sentences : sequence of str, or bytes
        The sentences in transmit order (or their bytes).
    baud : int
        Line rate, bit/s.
    start_tick : int
        ACLK tick at which the first start bit begins.
    aclk_hz : int
        ACLK frequency, Hz.
    bits_per_byte : int
        Bits per byte on the wire (10 for 8N1).

    Returns
    -------
    list of int
        One tick per byte.
    """
    for name, value in (("baud", baud), ("aclk_hz", aclk_hz), ("bits_per_byte", bits_per_byte)):
        if not isinstance(value, numbers.Integral) or isinstance(value, bool) or value <= 0:
            raise ValueError(f"byte_schedule: {name} must be a positive integer, got {value!r}")
    if not isinstance(start_tick, numbers.Integral) or isinstance(start_tick, bool):
        raise ValueError(f"byte_schedule: start_tick must be an integer, got {start_tick!r}")
    if isinstance(sentences, (bytes, bytearray)):
        count = len(sentences)
    else:
        try:
            count = len("".join(sentences).encode("ascii"))
        except UnicodeEncodeError as exc:
            raise ValueError(f"byte_schedule: sentences are not ASCII ({exc})") from None
    num, start = bits_per_byte * aclk_hz, int(start_tick)
    return [start - (-k * num // baud) for k in range(1, count + 1)]
