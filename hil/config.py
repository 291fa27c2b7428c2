"""The bench configuration: ``bench.toml``, its model, validation and overrides.

The model is the msgspec structs below, one per section: every field's annotation carries
a :func:`key` (unit, range, doc text and, where a component takes the value, the
parameter it sets), and its default is the key's default. msgspec checks types and
ranges; this module adds what msgspec does not know: closest-name suggestions, messages
naming file, section, key and the ``--set`` that gave a value, the checks that involve
more than one key, defaults that follow other keys, :func:`to_toml` and the key
reference of ``docs/configuration.md`` (:func:`reference_markdown`). Components get
their parameters from :mod:`hil.compose`.

Regenerate the reference block of the doc after changing the model::

    python -m hil.config --write-doc docs/configuration.md
"""

import dataclasses
import datetime
import difflib
import functools
import json
import math
import re
import sys
import tomllib
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, ClassVar, Iterable, Literal

import msgspec


class ConfigError(Exception):
    """A bench configuration that cannot be used; the message names file, key and problem."""


# ------------------------------------------------------------------------ constants

#: Baud rates accepted on a serial link: the POSIX termios rates from 300 to 115200 baud
#: (a ``Literal`` so that the model's type names them; the tuple follows from it).
_Baud = Literal[300, 600, 1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200]
STANDARD_BAUDS: tuple[int, ...] = typing.get_args(_Baud)

#: UART0 rate of the listing: UBR0 = 3, UMCTL0 = 0x4A from the 32768 Hz ACLK (Appendix C).
LISTING_UART0_BAUD = 9600

#: Most waypoints the firmware can hold: ``struct northEastWaypoint NEwaypoint[15]``.
FIRMWARE_MAX_WAYPOINTS = 15

#: A start farther than this from the firmware's first waypoint is reported (m).
START_OFFSET_WARN_M = 1.0

#: The MSP430 C compiler's ``int``: 16 bits, two's complement. Integer build constants
#: must fit it (the board refuses a build that does not).
C_INT_MIN, C_INT_MAX = -0x8000, 0x7FFF

#: Largest finite binary32 (the firmware's ``float`` and ``double``).
FLT_MAX = float.fromhex("0x1.fffffep+127")

#: Longest run (s): 48 h of simulated time.
MAX_DURATION_S = 48 * 3600.0

#: Start airspeeds (m/s): from where the trim of the Appendix B model is in its linear lift
#: region (alpha <= 12 deg at 18 m/s, `hil trim`) to above the Aerosonde's top speed; the
#: trim solver itself converges from about 13 m/s up.
AIRSPEED_MIN_MPS, AIRSPEED_MAX_MPS = 18.0, 40.0

#: Half width of the local area (m) that positions, waypoints and glitches stay in.
LOCAL_AREA_M = 20000.0

#: Steady wind per axis (m/s); changes by steps and gusts add at most WIND_CHANGE_MAX_MPS.
WIND_MAX_MPS = 25.0
WIND_DOWN_MAX_MPS = 10.0
WIND_CHANGE_MAX_MPS = 10.0

#: Rails of the board's analog chain (V): the IR pairs, summing stage and DACs run on 3.3 V.
ANALOG_RAIL_V = 3.3

#: Largest step rate (1/dt_s, Hz) and analog update / state-row rate (Hz).
MAX_STEP_HZ = 1000


def key(unit: str = "", doc: str = "", *, ge: float | None = None, gt: float | None = None,
        le: float | None = None, lt: float | None = None, min_length: int | None = None,
        max_length: int | None = None, why: str = "", **extra: Any) -> msgspec.Meta:
    """The metadata of one configuration key, for its ``Annotated`` type.

    Parameters
    ----------
    unit, doc
        Unit and one-sentence meaning (both go into docs/configuration.md).
    ge, gt, le, lt, min_length, max_length
        Bounds of a number, lengths of an array, checked by msgspec at load time.
    why
        Why the range is what it is (listed in the doc).
    **extra
        ``to="component.parameter"`` names the parameter a key sets (see
        :mod:`hil.compose`), ``via`` the transform on the way (or ``to`` is a tuple of
        such targets, each a name or a ``(name, via)`` pair); ``derived="section.key"``
        a default that follows another key; ``gt_key`` a key of the same table the value
        must exceed; ``limit``: false disables it (None in the model).
    """
    # Any: msgspec.Meta's overloads spell out which bounds may go together, a combination
    # only known here at run time (where msgspec checks it).
    bounds: dict[str, Any] = {name: v for name, v in (("ge", ge), ("gt", gt), ("le", le), ("lt", lt),
                                                      ("min_length", min_length), ("max_length", max_length))
                              if v is not None}
    return msgspec.Meta(description=doc, extra={"unit": unit, "why": why, **extra}, **bounds)


def c_int(lo: int, hi: int) -> dict:
    """Bounds of an integer build constant; refuses, at import, a range a C int cannot hold."""
    if not C_INT_MIN <= lo <= hi <= C_INT_MAX:
        raise ValueError(f"[{lo}, {hi}] does not fit a 16-bit C int")
    return {"ge": lo, "le": hi}


def c_float(ge: float | None = None, le: float | None = None, **bounds: float) -> dict:
    """Bounds of a float build constant; both ends must be finite binary32 values."""
    out = {"ge": ge, "le": le, **bounds}
    if not all(v is None or abs(v) <= FLT_MAX for v in out.values()) or (
            (out.get("ge") is None and out.get("gt") is None) or (out.get("le") is None and out.get("lt") is None)):
        raise ValueError(f"{out}: a float build constant needs finite binary32 bounds")
    return {k: v for k, v in out.items() if v is not None}


_STRUCT = {"frozen": True, "forbid_unknown_fields": True, "kw_only": True}

Local = Annotated[float, msgspec.Meta(ge=-LOCAL_AREA_M, le=LOCAL_AREA_M)]
Points = tuple[tuple[Local, Local], ...]
_LOCAL_WHY = (f"within {LOCAL_AREA_M / 1000:g} km of the origin: the local flat-earth frames of host and "
              "firmware, and a latitude that stays inside +-80 deg")
_LAT_WHY = "+-80 deg: the bench's flat-earth frames break down towards the poles (UTM stops at 80 S too)"
_RATE_WHY = f"must divide the step rate 1/dt_s (at most {MAX_STEP_HZ} Hz)"


# --------------------------------------------------------------------------- sections


class ScenarioConfig(msgspec.Struct, **_STRUCT):
    """What is flown: duration, seed, time step, start state, world origin."""

    name: Annotated[str, key("", "Scenario name, copied into summary.json.")] = "thesis-hil-square"
    duration_s: Annotated[float, key("s", "Simulated time of the run.", ge=1, le=MAX_DURATION_S,
                                     why="at least one fix; at most 48 h")] = 130.0
    seed: Annotated[int, key("", "Seed of every random stream (noise, faults): same seed, same bytes.",
                             ge=0, le=2 ** 63 - 1, why="a TOML integer >= 0")] = 1
    dt_s: Annotated[float, key("s", "Integration step of the 6-DOF model; 1 s must be a whole number of steps.",
                               ge=1 / MAX_STEP_HZ, le=0.02,
                               why="up to 20 ms the RK4 airframe and the co-pilot's per-step update stay "
                                   "stable at the ends of the other ranges (40 m/s, gains 100 times Appendix "
                                   "B's); at 50 ms such runs go NaN. Below 1 ms a run takes longer than it "
                                   "teaches")] = 0.01
    start_date: Annotated[datetime.date, key(
        "UTC", "Date of the first fix (RMC sentences, GPX time stamps); a TOML date or a string.",
        ge_date="1980-01-06", le_date="2079-12-31",
        why="from the GPS epoch (1980-01-06) to the last date the two-digit RMC year names "
            "without ambiguity")] = datetime.date(2009, 8, 1)
    start_utc: Annotated[datetime.time, key("UTC", "Time of day of the first fix, whole seconds; a TOML "
                                            "time or a string.")] = datetime.time(18, 30)
    origin_lat_deg: Annotated[float, key("deg", "Geodetic latitude of the world origin (north_m = east_m = 0).",
                                         ge=-80, le=80, why=_LAT_WHY, derived="firmware.origin_lat_deg")] | None = None
    origin_lon_deg: Annotated[float, key("deg", "Longitude of the world origin, east positive.", ge=-180, le=180,
                                         derived="firmware.origin_lon_deg")] | None = None
    waypoints: Annotated[Points, key("m", "Path the host scores cross-track error against and plots, "
                                     "[north_m, east_m] from the origin.", min_length=2, max_length=1000,
                                     why=_LOCAL_WHY, derived="firmware.waypoints")] | None = None
    start_trimmed: Annotated[bool, key("", "Start in trimmed level flight (controls and thrust from the trim "
                                       "solution); false: level attitude, airspeed along the body x axis, "
                                       "controls at zero.")] = True
    start_north_m: Annotated[float, key("m", "Start position north of the origin.", ge=-LOCAL_AREA_M,
                                        le=LOCAL_AREA_M, why=_LOCAL_WHY)] = 0.0
    start_east_m: Annotated[float, key("m", "Start position east of the origin.", ge=-LOCAL_AREA_M,
                                       le=LOCAL_AREA_M, why=_LOCAL_WHY)] = 0.0
    start_alt_msl_m: Annotated[float, key("m", "Start altitude above mean sea level.", ge=C_INT_MIN, le=C_INT_MAX,
                                          why="the range of the firmware's altitude set point (int h_d)",
                                          derived="firmware.h_d_m")] | None = None
    start_heading_deg: Annotated[float, key("deg", "Start heading (psi), clockwise from true north.",
                                            ge=0, lt=360)] = 0.0
    ground_alt_msl_m: Annotated[float, key(
        "m", "Ground elevation under the flight, MSL: reaching it ends the run (criterion no_ground_impact). "
        "Default 200 m below the listing's 992 m set point, as the Appendix B simulations fly 200 m above "
        "their ground; Lubbock's real terrain is about 976-1000 m (docs/bench.md).", ge=-500, le=9000,
        why="from the shore of the Dead Sea (-430 m) to above any terrain on Earth")] = 792.0
    start_airspeed_mps: Annotated[float, key(
        "m/s", "Start airspeed, relative to the air (the thesis trim point).", ge=AIRSPEED_MIN_MPS,
        le=AIRSPEED_MAX_MPS, why="the trim of the Appendix B model keeps alpha <= 12 deg (linear lift) from "
                                 "18 m/s; 40 m/s is above the Aerosonde's top speed")] = 27.88


class AircraftConfig(msgspec.Struct, **_STRUCT):
    """The airframe model (thesis Appendix B)."""

    model: Annotated[Literal["aerosonde"], key("", "Airframe data set.")] = "aerosonde"
    thrust: Annotated[float, key("N", '"trim": the thrust of the trim solution, held constant; or a fixed '
                                 "thrust.", ge=0, le=50,
                                 why="up to about twice the trim thrust at 40 m/s (22 N)")] | Literal["trim"] = "trim"
    alpha_min_deg: Annotated[float, key("deg", "Validity envelope of the aerodynamics: lowest angle of attack "
                                        "(the linear lift curve down to about CL = -0.8).", ge=-30, le=0,
                                        why="negative stall of a small airfoil at the most")] = -10.0
    alpha_max_deg: Annotated[float, key("deg", "Highest angle of attack of the envelope: where the linear lift "
                                        "curve (CL about 2.2) is certainly past the stall the model does not "
                                        "have.", gt=0, le=30, why="beyond any stall of the airframe")] = 20.0
    beta_max_deg: Annotated[float, key("deg", "Largest sideslip magnitude of the envelope (the linear side "
                                       "force and yaw derivatives).", gt=0, le=45,
                                       why="the linear derivatives mean nothing further out")] = 25.0
    airspeed_min_mps: Annotated[float, key("m/s", "Lowest airspeed of the envelope.", ge=0, le=AIRSPEED_MIN_MPS,
                                           why="at most the lowest start airspeed")] = 15.0
    airspeed_max_mps: Annotated[float, key("m/s", "Highest airspeed of the envelope.", ge=AIRSPEED_MAX_MPS,
                                           le=100, why="at least the highest start airspeed")] = 45.0


_WIND_WHY = (f"+-{WIND_MAX_MPS:g} m/s horizontal, +-{WIND_DOWN_MAX_MPS:g} m/s vertical: the start is trimmed "
             "in the air mass, so any such wind can be flown")


class WindConfig(msgspec.Struct, **_STRUCT):
    """Steady wind (the faults section adds steps and gusts)."""

    north_mps: Annotated[float, key("m/s", "Wind velocity towards north.", ge=-WIND_MAX_MPS, le=WIND_MAX_MPS,
                                    why=_WIND_WHY, to="wind.north_mps")] = 0.0
    east_mps: Annotated[float, key("m/s", "Wind velocity towards east.", ge=-WIND_MAX_MPS, le=WIND_MAX_MPS,
                                   why=_WIND_WHY, to="wind.east_mps")] = 0.0
    down_mps: Annotated[float, key("m/s", "Wind velocity downwards.", ge=-WIND_DOWN_MAX_MPS, le=WIND_DOWN_MAX_MPS,
                                   why=_WIND_WHY, to="wind.down_mps")] = 0.0


#: Receiver profiles (nmea/profiles.py), by their gps.receiver names.
Receiver = Literal["garmin-15l", "garmin-15l-factory", "garmin-17n", "ublox-nmea", "quectel-l76k", "sirf-nmea"]


class GpsConfig(msgspec.Struct, **_STRUCT):
    """The simulated GPS receiver on uart0 (by default the Garmin GPS 15L of thesis 7.1: GGA + VTG
    once a second), or a recorded NMEA log played in its place."""

    receiver: Annotated[Receiver, key("", "Receiver profile: sentence set and order, formats, NMEA version, "
                                      "no-fix forms, acquisition times (docs/gps-and-nmea.md). garmin-15l: GGA + "
                                      "VTG as the thesis set it up.", to="gps.receiver")] = "garmin-15l"
    talker: Annotated[Literal["profile", "GP", "GN"], key("", "Talker ID of the fix sentences; profile: the "
                                                          "receiver's own.", to="gps.talker",
                                                          via="profile_talker")] = "profile"
    geoid_sep_m: Annotated[float, key("m", "Geoid separation written in the GGA sentence.", ge=-150, le=150,
                                      why="beyond the Earth's geoid extremes (about -106 to +85 m)",
                                      to="gps.geoid_sep_m")] = -22.0
    hdop: Annotated[float, key("", "HDOP written in the GGA sentence.", ge=0.5, le=99.9,
                               why="the GGA field's range in the GPS 15L specification (4.2.4)",
                               to="gps.hdop")] = 1.0
    num_sats: Annotated[int, key("", "Satellites in use written in the GGA sentence (12 channels).", ge=0, le=12,
                                 to="gps.num_sats")] = 8
    pos_noise_m: Annotated[float, key("m", "Standard deviation of the horizontal position noise, per axis.",
                                      ge=0, le=1000, why="an error far beyond any receiver's",
                                      to="gps.pos_noise_m")] = 0.0
    alt_noise_m: Annotated[float, key("m", "Standard deviation of the altitude noise.", ge=0, le=1000,
                                      why="an error far beyond any receiver's", to="gps.alt_noise_m")] = 0.0
    vel_noise_mps: Annotated[float, key("m/s", "Standard deviation of the velocity noise (course, speed), per "
                                        "axis.", ge=0, le=20, why="keeps the ground speed inside the VTG "
                                        "field (999.9 knots)", to="gps.vel_noise_mps")] = 0.0
    latency_s: Annotated[float, key("s", "Age of the reported fix when its first byte is sent.", ge=0, lt=1,
                                    why="younger than the previous fix", to="gps.latency_s")] = 0.0
    mode_field: Annotated[bool, key("", "Append the NMEA 2.30 mode indicator to VTG, RMC and GLL (false: as the "
                                    "receiver profile does).", to="gps.mode_field")] = False
    course_mag: Annotated[bool, key("", "Fill the VTG magnetic course and the RMC variation from the IGRF "
                                    "geomagnetic model at the fix's position and date (false: as the receiver "
                                    "profile does).", to="gps.magnetic")] = False
    start: Annotated[Literal["running", "hot", "warm", "cold"], key(
        "", "State of the receiver at t = 0: running (a fix from the first second), or a hot, warm or cold "
        "start: no-fix sentences for the profile's time to first fix.")] = "running"
    reacquisition: Annotated[bool, key("", "After a dropout, no fix for the profile's reacquisition time "
                                       "(false: the fix is back with the signal).")] = False
    dgps: Annotated[Literal["none", "sbas", "rtcm"], key(
        "", "Differential corrections: none (quality 1), sbas (WAAS/EGNOS, quality 2) or rtcm (quality 2 "
        "with correction age and station in GGA).", to="gps.dgps")] = "none"
    dgps_age_s: Annotated[float, key("s", "Age of the RTCM corrections written in GGA (dgps = rtcm).", ge=0,
                                     le=99.9, why="the GGA field's width (x.x, two integer digits)",
                                     to="gps.dgps_age_s")] = 2.0
    dgps_station: Annotated[int, key("", "RTCM reference station ID written in GGA (dgps = rtcm).", ge=0, le=1023,
                                     why="the RTCM SC-104 station ID is 10 bits", to="gps.dgps_station")] = 0
    capture: Annotated[str, key("", "A recorded NMEA log (one sentence a line, # comment lines, as gpsd's "
                                "regression logs) played into the board at board.baud, a burst per second of "
                                "its time field, in place of the receiver model (open loop). Relative to the "
                                "current directory.")] = ""
    capture_origin: Annotated[Literal["first-fix", "scenario"], key(
        "", "With a capture: first-fix puts the world origin and the emulated firmware's origin at the log's "
        "first fix; scenario keeps [scenario] and [firmware] as they are.")] = "first-fix"


_VOFFSET_WHY = f"inside the {ANALOG_RAIL_V:g} V rails of the analog chain"


def _pair_v(doc: str, to: str, gt_key: str = "") -> msgspec.Meta:
    if gt_key:
        return key("V", doc, gt=0, le=ANALOG_RAIL_V, why=f"above {gt_key}, at most the {ANALOG_RAIL_V:g} V rail",
                   gt_key=gt_key, to=to)
    return key("V", doc, gt=0, lt=ANALOG_RAIL_V, why=_VOFFSET_WHY, to=to)


class IrConfig(msgspec.Struct, **_STRUCT):
    """The infrared horizon sensor pairs (thesis eq. 4.1) and the analog update rate."""

    roll_vmax_v: Annotated[float, _pair_v("Roll pair output at 90 deg inclination (eq. 4.1).",
                                          "ir_roll.vmax_v", "roll_voffset_v")] = 3.0
    roll_voffset_v: Annotated[float, _pair_v("Roll pair output when level.", "ir_roll.voffset_v")] = 1.6
    pitch_vmax_v: Annotated[float, _pair_v("Pitch pair output at 90 deg inclination.", "ir_pitch.vmax_v",
                                           "pitch_voffset_v")] = 3.0
    pitch_voffset_v: Annotated[float, _pair_v("Pitch pair output when level.", "ir_pitch.voffset_v")] = 1.6
    vertical_vmax_v: Annotated[float, _pair_v("Vertical pair output at 90 deg inclination.",
                                              "ir_vertical.vmax_v", "vertical_voffset_v")] = 3.0
    vertical_voffset_v: Annotated[float, _pair_v("Vertical pair output when level.", "ir_vertical.voffset_v")] = 1.6
    noise_v: Annotated[float, key("V", "Standard deviation of the noise added to each pair voltage.", ge=0, le=1,
                                  why="a third of the rail")] = 0.0
    update_hz: Annotated[float, key("Hz", "Rate of the host's analog voltage updates (io V lines); must divide "
                                    "the step rate 1/dt_s, each update falls on the nearest ACLK tick.",
                                    ge=1, le=MAX_STEP_HZ, why="at least once per fix; " + _RATE_WHY)] = 10.0


class PressureConfig(msgspec.Struct, **_STRUCT):
    """The pressure sensor on A0 (ADC against the 2.5 V reference).

    The thesis names no part; the transfer functions and their datasheet sources are in
    ``hil/sensors/pressure.py``.
    """

    enabled: Annotated[bool, key("", "Drive A0 from the sensor model; false: A0 held at 0 V.")] = True
    sensor: Annotated[Literal["airspeed", "static"], key(
        "", "airspeed: differential pitot sensor (MPXV7002DP type); static: absolute pressure-altitude sensor "
        "(MP3H6115A type).")] = "airspeed"
    noise_v: Annotated[float, key("V", "Standard deviation of the noise added to the A0 voltage.", ge=0, le=1,
                                  why="40 % of the 2.5 V reference")] = 0.0


_GAIN_WHY = "up to 100 times the Appendix B gains; more only saturates the surfaces"


class CopilotConfig(msgspec.Struct, **_STRUCT):
    """The FMA FS-8 copilot inner loop: PID attitude hold (thesis ch. 3.3, Appendix B)."""

    voffset_v: Annotated[float, _pair_v("Level-flight voltage the copilot regulates the summed signal to.",
                                        "copilot.voffset_v")] = 1.6
    vmax_v: Annotated[float, _pair_v("Vmax the copilot assumes when turning voltage into inclination.",
                                     "copilot.vmax_v", "voffset_v")] = 3.0
    roll_kp: Annotated[float, key("rad/rad", "Roll error to aileron, proportional gain.", ge=0, le=100,
                                  why=_GAIN_WHY, to="copilot.roll_kp")] = 1.0
    roll_ki: Annotated[float, key("1/s", "Roll error to aileron, integral gain.", ge=0, le=100, why=_GAIN_WHY,
                                  to="copilot.roll_ki")] = 0.5
    roll_kd: Annotated[float, key("s", "Roll error to aileron, derivative gain.", ge=0, le=100, why=_GAIN_WHY,
                                  to="copilot.roll_kd")] = 0.0
    pitch_kp: Annotated[float, key("rad/rad", "Pitch error to elevator, proportional gain.", ge=0, le=1000,
                                   why=_GAIN_WHY, to="copilot.pitch_kp")] = 10.0
    pitch_ki: Annotated[float, key("1/s", "Pitch error to elevator, integral gain.", ge=0, le=100, why=_GAIN_WHY,
                                   to="copilot.pitch_ki")] = 1.0
    pitch_kd: Annotated[float, key("s", "Pitch error to elevator, derivative gain.", ge=0, le=100, why=_GAIN_WHY,
                                   to="copilot.pitch_kd")] = 1.0
    aileron_limit_deg: Annotated[float, key("deg", "Aileron saturation.", gt=0, le=90, to="copilot.aileron_limit_rad",
                                            via="radians")] = 45.0
    elevator_limit_deg: Annotated[float, key("deg", "Elevator saturation.", gt=0, le=90,
                                             to="copilot.elevator_limit_rad", via="radians")] = 60.0


class BoardConfig(msgspec.Struct, **_STRUCT):
    """The board under test and its two links."""

    kind: Annotated[Literal["emulated", "serial", "model", "native"], key(
        "", "emulated: the firmware model as a child process on ptys; serial: a real board on ports; model: "
        "the thesis's chapter 5-6 design in float64, in-process (see [model]); native: your own C firmware "
        "(board.firmware) built for the host against an MSP430F149 shim, on ptys (docs/native-board.md).")] = "emulated"
    link: Annotated[Literal["pty", "memory"], key(
        "", "emulated and native: how the board is reached. pty: a process of its own on two ptys; memory: in "
        "the host's process over in-memory links, the same io protocol and the same bytes, at a fraction of the "
        "cost (a sweep's default). A native coverage build always runs on ptys (gcov counts per process); "
        "serial and model boards ignore it.")] = "pty"
    firmware: Annotated[str, key("", "native: the firmware's C files, separated by spaces (shell quoting for a "
                                     "name with spaces), relative to the working directory.")] = ""
    cflags: Annotated[str, key("", "native: further compiler flags (-I DIR, -D NAME=VAL, ...), split as a shell "
                                   "splits CFLAGS.")] = ""
    opt: Annotated[Literal["O0", "O1", "O2"], key("", "native: optimisation level (O0 as IAR's debug build; O2 "
                                                      "shows what a release build's optimiser does).")] = "O0"
    sanitize: Annotated[bool, key("", "native: UndefinedBehaviorSanitizer's checks; each report is a firmware "
                                      "finding with file and line.")] = False
    coverage: Annotated[bool, key("", "native: the firmware's line and branch coverage of the run "
                                      "(coverage.json, coverage.txt in the run directory).")] = False
    uart0: Annotated[str, key("", "uart0 port path or pyserial URL (required for serial).")] = ""
    io: Annotated[str, key("", "io bridge port path or pyserial URL (optional for serial).")] = ""
    baud: Annotated[_Baud, key("baud", "uart0 rate: NMEA in, telemetry out.")] = 9600
    io_baud: Annotated[_Baud, key("baud", "io link rate (real ports only).")] = 115200
    command_source: Annotated[Literal["auto", "dac", "telemetry"], key(
        "", "Where pitch/bank commands come from: dac (SPI frames on io), telemetry (the record's pitch/roll "
        "fields), auto (dac when io exists).")] = "auto"
    no_telemetry_timeout_epochs: Annotated[int, key("epochs", "Fixes without a telemetry record before the board "
                                                    "is declared failed.", ge=1, le=3600,
                                                    why="up to an hour of fixes")] = 2
    board_timeout_s: Annotated[float, key("s", "Wall-clock watchdog for a board that stops answering.", ge=0.1,
                                          le=3600, why="0.1 s for tests that freeze a board; an hour at most, "
                                                       "so that a hung board ends the run")] = 10.0
    boot_s: Annotated[float, key("s", "Emulated board: time it runs on the bench, level and still, before the "
                                 "first fix; the firmware's start-up calibration averages four ADC conversions "
                                 "(0.4 s), so 0 lets the first record go out uncalibrated.", ge=0, le=10)] = 0.5


_GAIN_FW_WHY = "up to 100 times the listing's gain; more only saturates the command"


class FirmwareConfig(msgspec.Struct, **_STRUCT):
    """Build constants of the emulated firmware; the defaults are the Appendix C listing's.

    A change is a different build. With a serial board these only tell the host what the
    flashed firmware is expected to do. Each key names the build constant it sets (the
    name in the listing); integers must fit the 16-bit C int, floats binary32.
    """

    origin_lat_deg: Annotated[float, key("deg", "Hard-coded origin latitude (geodecOrigin.lambda).",
                                         **c_float(-80, 80), why=_LAT_WHY, to="build.origin_lat_deg")] = 33.5647
    origin_lon_deg: Annotated[float, key("deg", "Hard-coded origin longitude, east positive (the listing stores "
                                         "101.878, west positive).", **c_float(-180, 180),
                                         to="build.origin_lon_deg", via="west_positive")] = -101.878
    waypoints: Annotated[Points, key("m", "NEwaypoint[] from initWaypoints(): [north_m, east_m] pairs.",
                                     min_length=2, max_length=FIRMWARE_MAX_WAYPOINTS, why=_LOCAL_WHY,
                                     to="build.waypoints", via="pairs")] = (
        (0.0, 0.0), (400.0, 0.0), (400.0, 400.0), (0.0, 400.0), (0.0, 0.0),
        (400.0, 0.0), (400.0, 400.0), (0.0, 400.0), (0.0, 0.0))
    h_d_m: Annotated[int, key("m", "Altitude set point, MSL (int h_d).", **c_int(C_INT_MIN, C_INT_MAX),
                              why="a 16-bit C int", to="build.h_d")] = 992
    kp_roll: Annotated[float, key("rad/rad", "Course error to bank command (kProll = 3*0.5).", **c_float(0, 150),
                                  why=_GAIN_FW_WHY, to="build.kProll")] = 1.5
    kp_pitch: Annotated[float, key("rad/m", "Altitude error to pitch command (kPpitch).", **c_float(0, 2.5),
                                   why=_GAIN_FW_WHY, to="build.kPpitch")] = 0.025
    ki_pitch: Annotated[float, key("rad/(m fix)", "Altitude error integral (summed once per fix) to pitch command "
                                   "(kIpitch).", **c_float(0, 0.3), why=_GAIN_FW_WHY, to="build.kIpitch")] = 0.003
    max_bank_deg: Annotated[int, key("deg", "Bank command saturation (int maxBank).", **c_int(1, 90),
                                     to="build.maxBank")] = 45
    max_pitch_deg: Annotated[int, key("deg", "Pitch command saturation (int maxPitch).", **c_int(1, 90),
                                      to="build.maxPitch")] = 10
    switch_threshold: Annotated[float, key("", "Fraction of a leg (sprime) after which the next waypoint becomes "
                                           "active.", **c_float(le=1, gt=0), why="a fraction of the leg",
                                           to=("build.switch_threshold", "monitor.switch_threshold"))] = 0.8
    tau_m: Annotated[int, key("m", "Vector-field transition zone half width (int tau).", **c_int(1, C_INT_MAX),
                              why="a positive 16-bit C int", to=("build.tau", ("monitor.tau_m", "float")))] = 20
    chi_inf_deg: Annotated[int, key("deg", "Vector-field approach angle far from the path (xe = 45*PI/180: an "
                                    "int literal in the listing).", **c_int(1, 90),
                                    to=("build.xe_deg", ("monitor.chi_inf_rad", "radians")))] = 45
    vf_exponent: Annotated[int, key("", "Vector-field exponent inside the transition zone (int kp).",
                                    **c_int(1, 100), why="pow() of a fraction below one: beyond 100 it is 0",
                                    to=("build.kp", ("monitor.kp", "float")))] = 5
    vmax_v: Annotated[float, key("V", "Vmax used by actuatePitch/actuateBank.", **c_float(gt=0, le=ANALOG_RAIL_V),
                                 gt_key="voffset_v", why=f"above voffset_v, at most the {ANALOG_RAIL_V:g} V DAC "
                                                         "supply", to="build.Vmax")] = 3.0
    voffset_v: Annotated[float, key("V", "Voffset used by actuatePitch/actuateBank.",
                                    **c_float(gt=0, lt=ANALOG_RAIL_V), why=_VOFFSET_WHY, to="build.Voffset")] = 1.65
    framing: Annotated[Literal["listing", "table-7.1"], key(
        "", "Telemetry record layout: listing (98 bytes, unwritten bytes 0x00) or table-7.1 (the framed record of "
        "the thesis table).", to="build.framing")] = "listing"
    override_isr: Annotated[bool, key(
        "", "Build the remote-pilot override of thesis 7.3 as an extension on P2.0 (falling edge: telemetry off, "
        "DACs to zero bias; rising edge: autonomous operation resumes; docs/pilot-override.md); false: the listing, "
        "which has no handler for the line.", to="build.override_isr")] = False


def _limit(unit: str, doc: str, le: float, why: str = "") -> msgspec.Meta:
    return key(unit, doc, ge=0, le=le, why=why, limit=True)


class ModelConfig(msgspec.Struct, **_STRUCT):
    """The design board (``board.kind = "model"``): thesis chapters 5-6 in float64.

    Guidance uses the [firmware] waypoints, tau, approach angle, exponent, switching
    threshold and h_d; gains and saturations follow [firmware] unless set here.
    docs/design.md describes the model and where it departs from the listing.
    """

    autopilot: Annotated[Literal["pi", "fl"], key(
        "", "pi: P heading hold and PI altitude hold (ch. 6.3, eqs. 6.27, 6.29); fl: feedback linearization "
        "(ch. 6.1, eqs. 6.1-6.14) with the angle-of-attack estimator and high-gain observer "
        "(eqs. 6.16-6.25).")] = "pi"
    measurements: Annotated[Literal["sensors", "truth"], key(
        "", "sensors: what the board gets (the uart0 NMEA bytes, the analog voltages of the io V lines); "
        "truth: the true state (full-state feedback).")] = "sensors"
    kp_roll: Annotated[float, key("rad/rad", "P heading hold: course error to bank command (eq. 6.29).",
                                  ge=0, le=150, why="as [firmware] kp_roll", derived="firmware.kp_roll")] | None = None
    kp_pitch: Annotated[float, key("rad/m", "PI altitude hold: altitude error to pitch command (eq. 6.27).",
                                   ge=0, le=2.5, why="as [firmware] kp_pitch",
                                   derived="firmware.kp_pitch")] | None = None
    ki_pitch: Annotated[float, key("rad/(m s)", "PI altitude hold: altitude error integral to pitch command "
                                   "(eq. 6.27).", ge=0, le=0.3, why="as [firmware] ki_pitch",
                                   derived="firmware.ki_pitch")] | None = None
    max_bank_deg: Annotated[float, key("deg", "Bank command saturation (ch. 6.1.3 and 6.3 state 45 deg).",
                                       gt=0, le=90, derived="firmware.max_bank_deg")] | None = None
    max_pitch_deg: Annotated[float, key("deg", "Pitch command saturation (ch. 6.1.3 and 6.3 state 20 deg; the "
                                        "listing's build 10 deg).", gt=0, le=90,
                                        derived="firmware.max_pitch_deg")] | None = None
    vf_rate_term: Annotated[bool, key("", "Add the groundspeed and course term of eq. 5.6 to the commanded course "
                                      "inside the transition zone; off by default, as in the listing (with its "
                                      "exponent 5, tau 20 m and 1 Hz fixes the term overshoots: "
                                      "docs/design.md).")] = False
    a_chi: Annotated[float, key("1/s", "FL: time constant of the commanded ground-track dynamics (eq. 6.3); also "
                                "the rate eq. 5.6 assumes with autopilot = fl.", gt=0, le=10,
                                why="faster than the 1 Hz fixes can follow makes no sense")] = 0.25
    k1: Annotated[float, key("1/s^2", "FL altitude hold: gain on the altitude error (eq. 6.10).", gt=0, le=100,
                             why="a generous bound on a stable second-order altitude loop")] = 0.18
    k2: Annotated[float, key("1/s", "FL altitude hold: gain on the climb rate (eq. 6.10).", gt=0, le=100,
                             why="a generous bound on a stable second-order altitude loop")] = 0.7
    epsilon: Annotated[float, key("rad/(m s)", "High-gain observer: flight-path-angle gain on the altitude "
                                  "residual (eqs. 6.20, 6.25).", gt=0, le=1000,
                                  why="the observer is integrated at the step rate (at most 1000 Hz)")] = 10.0
    epsilon_h: Annotated[float, key("1/s", "High-gain observer: altitude gain on the altitude residual "
                                    "(eqs. 6.21, 6.25).", gt=0, le=1000,
                                    why="the observer is integrated at the step rate (at most 1000 Hz)")] = 20.0
    climb_filter_s: Annotated[float, key("s", "Time constant of the low-pass filter on the altimeter climb rate "
                                         "that feeds the angle-of-attack estimate (eq. 6.16).", gt=0, le=100,
                                         why="longer than a whole leg of the square")] = 0.5


class CriteriaConfig(msgspec.Struct, **_STRUCT):
    """Pass/fail limits of a run; false disables a check."""

    min_waypoint_switches: Annotated[int, _limit("", "Fewest waypoint switches a passing run shows.",
                                                 100000)] | None = 8
    cross_track_rms_max_m: Annotated[float, _limit("m", "Largest RMS distance from the planned path (the legs "
                                                   "around the active waypoint).", 100000)] | None = 20.0
    cross_track_max_m: Annotated[float, _limit("m", "Largest distance from the planned path.", 100000)] | None = 50.0
    altitude_rms_max_m: Annotated[float, _limit("m", "Largest RMS error of the altitude from h_d.",
                                                100000)] | None = 10.0
    max_telemetry_errors: Annotated[int, _limit("", "Most telemetry records that fail to decode.",
                                                10 ** 6)] | None = 0
    dac_vs_telemetry_max_deg: Annotated[float, _limit("deg", "Largest difference between the DAC-decoded and the "
                                                      "telemetry pitch/bank commands.", 180)] | None = 0.5
    no_ground_impact: Annotated[bool, key("", "Fail a run that reaches scenario.ground_alt_msl_m (it ends "
                                          "there).")] = True
    max_envelope_exceedances: Annotated[int, _limit("", "Most kinds of envelope exceedance ([aircraft] alpha, "
                                                    "sideslip and airspeed limits) a passing run shows.",
                                                    5)] | None = 0


class OutputConfig(msgspec.Struct, **_STRUCT):
    """Where and what a run writes."""

    dir: Annotated[str, key("", "Parent of the per-run directories (runs/<timestamp>/) unless --out.")] = "runs"
    states_rate_hz: Annotated[float, key("Hz", "Rate of states.csv rows; must divide the step rate 1/dt_s.",
                                         ge=0.01, le=MAX_STEP_HZ, why="a row every 100 s at least; "
                                         + _RATE_WHY)] = 10.0
    plots: Annotated[bool, key("", "Draw the PNG plots at the end of the run (default: as logs, since they are "
                                   "drawn from states.csv).", derived="output.logs")] | None = None
    logs: Annotated[bool, key("", "Write the logs and tracks (states.csv, io.log, uart0-rx.bin, uart0-tx.bin, "
                              "gps.nmea, track.gpx, track.kml, report.html); false: summary.json and "
                              "epochs.csv only, for runs nobody keeps (hil sweep --keep none). The flight "
                              "and its bytes are the same either way.")] = True


# ----------------------------------------------------------------------------- faults

_Pair = Literal["roll", "pitch", "vertical"]
_TIME_WHY = "within the longest run (48 h)"
_START = key("s", "Window start.", ge=0, le=MAX_DURATION_S, why=_TIME_WHY, required=True)
_END = key("s", "Window end (omitted: the end of the run).", ge=0, le=MAX_DURATION_S, gt_key="start_s",
           why="after start_s; " + _TIME_WHY)
_AT = key("s", "Time of the event.", ge=0, le=MAX_DURATION_S, why=_TIME_WHY, required=True)
_CHANGE_WHY = (f"+-{WIND_CHANGE_MAX_MPS:g} m/s, and all steps and gusts together change the wind by at most "
               f"{WIND_CHANGE_MAX_MPS:g} m/s per axis: a sudden tail wind the size of the airspeed stalls the "
               "model (zero airspeed)")


def _change(doc: str) -> msgspec.Meta:
    return key("m/s", doc, ge=-WIND_CHANGE_MAX_MPS, le=WIND_CHANGE_MAX_MPS, why=_CHANGE_WHY)


class _Window(msgspec.Struct, **_STRUCT):
    #: Keys whose equal values (or "both"/"all") put two windows on the same target, which
    #: must not overlap; None: an event (no window), (): windows of the kind may overlap.
    conflicts_by: ClassVar[tuple | None] = ()


class _Span(_Window, **_STRUCT):
    """A window from start_s to end_s (left out: to the end of the run); the kind's own
    keys follow these two."""

    start_s: Annotated[float, _START]
    end_s: Annotated[float, _END] | None = None


class GpsDropout(_Span, **_STRUCT):
    """No fix for a while: no-fix sentences (quality 0, empty fields) or no bytes at all."""

    mode: Annotated[Literal["no-fix", "silence"], key("", "no-fix: sentences with empty fields; silence: nothing "
                                                      "sent.")] = "no-fix"


class GpsGlitch(_Span, **_STRUCT):
    """The reported position jumps by an offset for the window."""

    north_m: Annotated[float, key("m", "Offset north.", ge=-LOCAL_AREA_M, le=LOCAL_AREA_M, why=_LOCAL_WHY)] = 0.0
    east_m: Annotated[float, key("m", "Offset east.", ge=-LOCAL_AREA_M, le=LOCAL_AREA_M, why=_LOCAL_WHY)] = 0.0
    up_m: Annotated[float, key("m", "Offset up.", ge=-10000, le=10000, why="10 km either way")] = 0.0


class GpsLatency(_Span, **_STRUCT):
    """Extra age of the reported fix, on top of [gps] latency_s."""

    extra_s: Annotated[float, key("s", "Added latency.", gt=0, lt=1, why="younger than the previous fix; "
                                  "the total of [gps] latency_s and overlapping windows too")] = 0.5


class GpsNoise(_Span, **_STRUCT):
    """Extra position/velocity noise, on top of [gps]."""

    pos_m: Annotated[float, key("m", "Standard deviation of the added position noise, per axis.", ge=0, le=1000,
                                why="as [gps] pos_noise_m")] = 0.0
    vel_mps: Annotated[float, key("m/s", "Standard deviation of the added velocity noise, per axis.", ge=0, le=20,
                                  why="as [gps] vel_noise_mps")] = 0.0


class GpsSentenceSet(_Span, **_STRUCT):
    """The receiver sends another sentence set (GSA and GSV overwrite the firmware's GGA buffer)."""

    sentences: Annotated[Literal["garmin-default"], key("", "garmin-default: the GPS 15L factory output set "
                                                        "(RMC, GGA, GSA, GSV, PGRME, VTG).")] = "garmin-default"


class GpsTimeDecimals(_Span, **_STRUCT):
    """Time of fix written with decimals (hhmmss.ss), as a misconfigured receiver does."""

    decimals: Annotated[int, key("", "Decimals of the seconds.", ge=1, le=3)] = 2


class GpsSatellites(_Span, **_STRUCT):
    """Fewer or more satellites for the window: GSA, GSV and GGA change with them; under three, no fix."""

    num_sats: Annotated[int, key("", "Satellites used during the window.", ge=0, le=12)] = 4
    hdop: Annotated[float, key("", "HDOP during the window.", ge=0.5, le=99.9,
                               why="the GGA field's range in the GPS 15L specification (4.2.4)")] = 4.0


class GpsLeapSecond(_Window, **_STRUCT):
    """A UTC leap second: the second after the first hh:mm:59 at or after t_s reads hh:mm:60, and
    the receiver's UTC runs a second behind from then on."""

    conflicts_by: ClassVar[tuple | None] = None
    t_s: Annotated[float, _AT]


class GpsTimeJump(_Window, **_STRUCT):
    """The receiver's UTC (and date) jumps by jump_s from t_s on (a week-number rollover is
    -619315200 s)."""

    conflicts_by: ClassVar[tuple | None] = None
    t_s: Annotated[float, _AT]
    jump_s: Annotated[float, key("s", "Size of the jump (negative: back in time).", ge=-700_000_000,
                                 le=700_000_000, why="about 22 years either way: a week-number rollover "
                                 "(1024 weeks) fits, and the date stays one RMC can write")] = 3600.0


class UartGarbage(_Window, **_STRUCT):
    """A burst of random bytes on the uart0 wire."""

    conflicts_by: ClassVar[tuple | None] = None
    t_s: Annotated[float, _AT]
    nbytes: Annotated[int, key("bytes", "Length of the burst.", ge=1, le=4096,
                               why="about four seconds of the wire at 9600 baud")] = 32
    direction: Annotated[Literal["rx", "tx"], key("", "rx: into the board (with the NMEA); tx: out of the "
                                                  "board.")] = "rx"


class UartCut(_Span, **_STRUCT):
    """The uart0 wire is cut: bytes in the window are lost."""

    conflicts_by: ClassVar[tuple | None] = ("direction",)
    direction: Annotated[Literal["rx", "tx", "both"], key("", "rx (into the board), tx (out of the board) or "
                                                          "both.")] = "both"


class IrBias(_Span, **_STRUCT):
    """A constant voltage added to one IR pair."""

    conflicts_by: ClassVar[tuple | None] = ("pair",)
    pair: Annotated[_Pair, key("", "IR pair.")] = "roll"
    bias_v: Annotated[float, key("V", "Added voltage.", ge=-ANALOG_RAIL_V, le=ANALOG_RAIL_V,
                                 why="the whole rail either way")] = 0.0


class IrVmax(_Span, **_STRUCT):
    """One IR pair has another Vmax than the firmware and copilot assume."""

    conflicts_by: ClassVar[tuple | None] = ("pair",)
    pair: Annotated[_Pair, key("", "IR pair.")] = "roll"
    vmax_v: Annotated[float, key("V", "Vmax of the pair during the window.", gt=0, le=ANALOG_RAIL_V,
                                 why="above the pair's [ir] voffset_v, at most the rail")] = 3.0


class IrNoise(_Span, **_STRUCT):
    """Extra noise on the IR pair voltages, on top of [ir] noise_v."""

    conflicts_by: ClassVar[tuple | None] = ("pair",)
    pair: Annotated[Literal["roll", "pitch", "vertical", "all"], key("", "IR pair, or all.")] = "all"
    noise_v: Annotated[float, key("V", "Standard deviation of the added noise.", ge=0, le=1,
                                  why="as [ir] noise_v")] = 0.0


class WindStep(_Window, **_STRUCT):
    """From t_s on, the wind changes by this much (and stays)."""

    conflicts_by: ClassVar[tuple | None] = None
    t_s: Annotated[float, _AT]
    north_mps: Annotated[float, _change("Change of the wind towards north.")] = 0.0
    east_mps: Annotated[float, _change("Change of the wind towards east.")] = 0.0
    down_mps: Annotated[float, _change("Change of the wind downwards.")] = 0.0


class WindGust(_Span, **_STRUCT):
    """A 1-cosine gust over the window, peaking at its middle with these amplitudes."""

    north_mps: Annotated[float, _change("Peak gust towards north.")] = 0.0
    east_mps: Annotated[float, _change("Peak gust towards east.")] = 0.0
    down_mps: Annotated[float, _change("Peak gust downwards.")] = 0.0


class BoardReset(_Window, **_STRUCT):
    """The board is reset: the firmware restarts from main() and recalibrates."""

    conflicts_by: ClassVar[tuple | None] = None
    t_s: Annotated[float, _AT]


_PULSE_WHY = ("what RC receivers put out: nominally 1000 to 2000 us, about 800 to 2200 us with the "
              "transmitter's travel adjust")


def _pulse(doc: str, to: str) -> msgspec.Meta:
    return key("us", doc, ge=800, le=2200, why=_PULSE_WHY, to=to)


class PilotSwitchGlitch(_Span, **_STRUCT):
    """A noisy switch channel: in the window, each 20 ms frame's pulse is, with probability
    rate, a short one (width_us) instead of the switch's, as a receiver with a weak signal
    puts out (0: the pulse is missing)."""

    rate: Annotated[float, key("", "Probability that a frame's pulse is a glitch.", ge=0, le=1,
                               why="a probability")] = 0.1
    width_us: Annotated[float, key("us", "Width of a glitched pulse (0: no pulse in the frame).", ge=0, le=2200,
                                   why="from no pulse to the longest a receiver puts out")] = 1000.0


class PilotOverride(_Span, **_STRUCT):
    """A time the safety pilot holds the transmitter switch off: the pilot flies (thesis 7.3)."""



_DEMAND_WHY = ("the IR pairs follow eq. 4.1's sine only for modest angles (about +-45 deg, thesis 4.1): the FS-8 "
               "can hold no more")


class PilotStick(_Window, **_STRUCT):
    """From t_s on (to the next entry), the attitude the pilot's sticks ask the FS-8 for
    (mode "script"; the sticks are centred outside the override windows)."""

    conflicts_by: ClassVar[tuple | None] = None
    t_s: Annotated[float, _AT]
    roll_deg: Annotated[float, key("deg", "Bank demand, right wing down positive.", ge=-45, le=45,
                                   why=_DEMAND_WHY)] = 0.0
    pitch_deg: Annotated[float, key("deg", "Pitch demand, nose up positive.", ge=-45, le=45, why=_DEMAND_WHY)] = 0.0


class PilotConfig(msgspec.Struct, **_STRUCT):
    """The safety pilot of thesis 7.3: the transmitter switch (a PWM channel of the 72 MHz RC
    receiver), the MSP430F2012 that turns it into the flight computer's digital line, and
    the pilot's sticks into the FS-8's receiver. No windows: the switch stays on all run.
    docs/pilot-override.md states every assumption."""

    mode: Annotated[Literal["level", "script", "home"], key(
        "", "What the pilot does with the sticks while the switch is off: level (hands off: the FS-8 holds "
        "level), script (the [[pilot.stick]] demands), home (turn towards the origin, hold the altitude of the "
        "take-over).")] = "level"
    override: tuple[PilotOverride, ...] = ()
    stick: tuple[PilotStick, ...] = ()
    pwm_on_us: Annotated[float, _pulse("Pulse width of the switch channel with the switch on (autonomous "
                                       "operation).", "switch.on_us")] = 1900.0
    pwm_off_us: Annotated[float, _pulse("Pulse width with the switch off (the pilot flies).", "switch.off_us")] = 1100.0
    threshold_us: Annotated[float, _pulse("The F2012's threshold: a pulse longer than this is the switch on; "
                                          "must lie between pwm_off_us and pwm_on_us.",
                                          "f2012.threshold_us")] = 1500.0
    debounce_frames: Annotated[int, key("frames", "Frames in a row on the other side of the threshold before the "
                                        "F2012 changes its line (1: every frame counts).", ge=1, le=50,
                                        why="up to one second of 20 ms frames", to="f2012.debounce_frames")] = 3
    home_max_bank_deg: Annotated[float, key("deg", 'Mode "home": largest bank the pilot asks for.', gt=0, le=45,
                                            why=_DEMAND_WHY, to="home.max_bank_deg")] = 30.0
    home_kp_course: Annotated[float, key("deg/deg", 'Mode "home": bank asked for per degree of course error '
                                         "towards the origin.", ge=0, le=10,
                                         why="at 10 the bank saturates at a few degrees of course error",
                                         to="home.kp_course")] = 1.0
    home_max_pitch_deg: Annotated[float, key("deg", 'Mode "home": largest pitch change from the trim attitude the '
                                             "pilot asks for.", gt=0, le=45, why=_DEMAND_WHY,
                                             to="home.max_pitch_deg")] = 10.0
    home_kp_alt: Annotated[float, key("deg/m", 'Mode "home": pitch asked for per metre below the take-over '
                                      "altitude.", ge=0, le=10,
                                      why="at 10 the pitch saturates within a metre of the altitude",
                                      to="home.kp_alt_deg_per_m")] = 0.5


def _rate(doc: str) -> msgspec.Meta:
    return key("", doc, ge=0, le=1, why="a probability")


class FaultsConfig(msgspec.Struct, **_STRUCT):
    """Faults injected in simulated time; none by default. uart0 directions are the board's:
    rx = into the board (NMEA), tx = out of the board (telemetry)."""

    gps_dropout: tuple[GpsDropout, ...] = ()
    gps_glitch: tuple[GpsGlitch, ...] = ()
    gps_latency: tuple[GpsLatency, ...] = ()
    gps_noise: tuple[GpsNoise, ...] = ()
    gps_sentence_set: tuple[GpsSentenceSet, ...] = ()
    gps_time_decimals: tuple[GpsTimeDecimals, ...] = ()
    gps_satellites: tuple[GpsSatellites, ...] = ()
    gps_leap_second: tuple[GpsLeapSecond, ...] = ()
    gps_time_jump: tuple[GpsTimeJump, ...] = ()
    uart_rx_loss_rate: Annotated[float, _rate("Probability that a byte into the board is lost, whole run.")] = 0.0
    uart_tx_loss_rate: Annotated[float, _rate("Probability that a byte out of the board is lost, whole run.")] = 0.0
    uart_rx_bitflip_rate: Annotated[float, _rate("Probability that a bit into the board is flipped, "
                                                 "whole run.")] = 0.0
    uart_tx_bitflip_rate: Annotated[float, _rate("Probability that a bit out of the board is flipped, "
                                                 "whole run.")] = 0.0
    uart_garbage: tuple[UartGarbage, ...] = ()
    uart_cut: tuple[UartCut, ...] = ()
    ir_bias: tuple[IrBias, ...] = ()
    ir_vmax: tuple[IrVmax, ...] = ()
    ir_noise: tuple[IrNoise, ...] = ()
    wind_step: tuple[WindStep, ...] = ()
    wind_gust: tuple[WindGust, ...] = ()
    board_reset: tuple[BoardReset, ...] = ()
    pilot_switch_glitch: tuple[PilotSwitchGlitch, ...] = ()

    def schedule(self) -> list[dict]:
        """Every injected fault as ``{kind, start_s, end_s, **params}`` in time order (s).

        Events (``t_s``) have ``start_s == end_s``; rates that are not zero span the run
        and carry ``rate``. Suitable for ``summary.json``.
        """
        out = []
        for name in self.__struct_fields__:
            value = getattr(self, name)
            if isinstance(value, tuple):
                for w in value:
                    d = msgspec.structs.asdict(w)
                    if "t_s" in d:
                        t = d.pop("t_s")
                        d = {"start_s": t, "end_s": t, **d}
                    out.append({"kind": name, **d})
            elif value:
                out.append({"kind": name, "start_s": 0.0, "end_s": None, "rate": value})
        out.sort(key=lambda d: (d["start_s"], d["kind"]))
        return out

    def any(self) -> bool:
        """True when at least one fault is configured."""
        return bool(self.schedule())


@dataclass(frozen=True)
class BenchConfig:
    """A validated bench configuration, one frozen struct per section."""

    scenario: ScenarioConfig = field(default_factory=ScenarioConfig)
    aircraft: AircraftConfig = field(default_factory=AircraftConfig)
    wind: WindConfig = field(default_factory=WindConfig)
    gps: GpsConfig = field(default_factory=GpsConfig)
    ir: IrConfig = field(default_factory=IrConfig)
    pressure: PressureConfig = field(default_factory=PressureConfig)
    copilot: CopilotConfig = field(default_factory=CopilotConfig)
    board: BoardConfig = field(default_factory=BoardConfig)
    firmware: FirmwareConfig = field(default_factory=FirmwareConfig)
    model: ModelConfig = field(default_factory=ModelConfig)
    pilot: PilotConfig = field(default_factory=PilotConfig)
    criteria: CriteriaConfig = field(default_factory=CriteriaConfig)
    output: OutputConfig = field(default_factory=OutputConfig)
    faults: FaultsConfig = field(default_factory=FaultsConfig)
    #: Where the configuration came from (file name), for messages; not part of equality.
    source: str = field(default="", compare=False)


#: Section name -> struct, in document order.
SECTIONS: dict[str, type] = {
    "scenario": ScenarioConfig, "aircraft": AircraftConfig, "wind": WindConfig, "gps": GpsConfig,
    "ir": IrConfig, "pressure": PressureConfig, "copilot": CopilotConfig, "board": BoardConfig,
    "firmware": FirmwareConfig, "model": ModelConfig, "pilot": PilotConfig, "criteria": CriteriaConfig,
    "output": OutputConfig,
    "faults": FaultsConfig,
}


# ------------------------------------------------------------------- the model, read


@dataclass(frozen=True)
class Key:
    """One key of a struct as the model declares it (see :func:`key`)."""

    name: str
    base: Any              # float, int, bool, str, datetime.date, datetime.time, "points", "windows"
    default: Any
    optional: bool         # None allowed: a derived default, a limit's false, an open end
    meta: msgspec.Meta | None
    choices: tuple = ()    # a Literal's values
    item: type[_Window] | None = None   # the struct of a windows entry
    alternative: str = ""  # a string a number key also takes ("trim")

    @property
    def window(self) -> type[_Window]:
        """The struct of one entry of a ``windows`` key."""
        assert self.item is not None, f"{self.name} is not a windows key"
        return self.item

    def x(self, name: str, default: Any = None) -> Any:
        """An ``extra`` item of the key's metadata."""
        return ((self.meta.extra or {}) if self.meta else {}).get(name, default)

    @property
    def targets(self) -> tuple[tuple[str, str], ...]:
        """``(component.parameter, transform)`` of every parameter the key sets."""
        to = self.x("to")
        if not to:
            return ()
        if isinstance(to, str):
            return ((to, self.x("via", "")),)
        return tuple((t, "") if isinstance(t, str) else tuple(t) for t in to)

    @property
    def unit(self) -> str:
        return self.x("unit", "")

    @property
    def doc(self) -> str:
        return self.meta.description if self.meta and self.meta.description else ""

    @property
    def required(self) -> bool:
        return self.default is msgspec.NODEFAULT


def _unwrap(tp: Any) -> tuple[Any, msgspec.Meta | None]:
    if typing.get_origin(tp) is Annotated:
        args = typing.get_args(tp)
        metas = [m for m in args[1:] if isinstance(m, msgspec.Meta)]
        return args[0], metas[-1] if metas else None
    return tp, None


@functools.cache
def keys_of(cls: type) -> dict[str, Key]:
    """The keys of a section or window struct, in declaration order."""
    hints = typing.get_type_hints(cls, include_extras=True)
    out = {}
    for f in msgspec.structs.fields(cls):
        tp, meta = _unwrap(hints[f.name])
        optional = False
        alternative = ""
        choices: tuple = ()
        item = None
        if typing.get_origin(tp) in (typing.Union, types.UnionType):
            args = typing.get_args(tp)
            optional = type(None) in args
            lits = [a for a in args if typing.get_origin(a) is Literal]
            alternative = typing.get_args(lits[0])[0] if lits else ""
            rest = [a for a in args if a is not type(None) and typing.get_origin(a) is not Literal]
            tp, meta = _unwrap(rest[0])
        if typing.get_origin(tp) is Literal:
            choices = typing.get_args(tp)
            base: Any = type(choices[0])
        elif tp == Points:
            base = "points"
        elif typing.get_origin(tp) is tuple:
            base, item = "windows", typing.get_args(tp)[0]
        else:
            base = tp
        default = f.default if f.default is not msgspec.NODEFAULT else (
            f.default_factory() if f.default_factory is not msgspec.NODEFAULT else msgspec.NODEFAULT)
        out[f.name] = Key(f.name, base, default, optional, meta, choices, item, alternative or "")
    return out


# ------------------------------------------------------------------------- formatting


def _fmt(x: Any) -> str:
    """A bound or value as written in TOML: 0 rather than 0.0."""
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(x) if isinstance(x, float) else str(x)


def _show(v: Any, limit: int = 80) -> str:
    """A found value, written the TOML way, shortened."""
    if isinstance(v, bool):
        s = "true" if v else "false"
    elif isinstance(v, str):
        s = json.dumps(v)
    elif isinstance(v, (int, float)):
        s = repr(v)
    elif isinstance(v, (list, tuple)):
        s = "[" + ", ".join(_show(x, limit) for x in v) + "]"
    elif isinstance(v, dict):
        s = "{" + ", ".join(f"{k} = {_show(x, limit)}" for k, x in v.items()) + "}"
    elif isinstance(v, (datetime.date, datetime.time)):
        s = v.isoformat()
    else:
        s = repr(v)
    return s if len(s) <= limit else s[: limit - 3] + "..."


def _bounds_of(meta: msgspec.Meta | None) -> str:
    if meta is None:
        return ""
    lo = ("[", meta.ge) if meta.ge is not None else ("(", meta.gt) if meta.gt is not None else None
    hi = ("]", meta.le) if meta.le is not None else (")", meta.lt) if meta.lt is not None else None
    if lo and hi:
        return f"{lo[0]}{_fmt(lo[1])}, {_fmt(hi[1])}{hi[0]}"
    if lo:
        return f"{'>=' if lo[0] == '[' else '>'} {_fmt(lo[1])}"
    if hi:
        return f"{'<=' if hi[0] == ']' else '<'} {_fmt(hi[1])}"
    return ""


def range_text(k: Key) -> str:
    """The key's range as the doc and the messages write it ("" when none)."""
    if k.base == "points":
        assert k.meta is not None  # a points key declares its lengths (see key())
        n = f"{k.meta.min_length} to {k.meta.max_length}"
        return f"{n} pairs, each coordinate in [{_fmt(-LOCAL_AREA_M)}, {_fmt(LOCAL_AREA_M)}]"
    if k.base is datetime.date:
        return f"{k.x('ge_date')} to {k.x('le_date')}"
    if k.choices and k.base is int:
        return ", ".join(map(str, k.choices))
    s = _bounds_of(k.meta)
    if k.x("gt_key"):
        s = (s + ", " if s else "") + f"> {k.x('gt_key')}"
    return s


def _phrase(k: Key, table: dict | None = None) -> str:
    """What a key accepts, as a phrase for messages and the reference table."""
    b = k.base
    rng = range_text(k)
    if b in (float, int):
        noun = "a number" if b is float else "an integer"
        if k.choices:
            return "one of " + rng
        bounds = _bounds_of(k.meta)
        s = noun + (f" in {bounds}" if bounds.startswith(("[", "(")) else f" {bounds}" if bounds else "")
        if k.x("gt_key"):
            other = (table or {}).get(k.x("gt_key"))
            s += f" > {k.x('gt_key')}" + (f" ({_fmt(other)})" if other is not None else "")
        if k.alternative:
            s = f'"{k.alternative}" or {s}'
        if k.x("limit"):
            s += " or false"
        return s
    if b is bool:
        return "true or false"
    if b is str and k.choices:
        return ("one of " if len(k.choices) > 1 else "") + ", ".join(json.dumps(c) for c in k.choices)
    if b is str:
        return "a string"
    if b is datetime.time:
        return 'a time "HH:MM:SS"'
    if b is datetime.date:
        return f'a date "YYYY-MM-DD" from {rng}'
    if b == "points":
        assert k.meta is not None  # a points key declares its lengths (see key())
        return (f"an array of {k.meta.min_length} to {k.meta.max_length} [north_m, east_m] number pairs, "
                f"each in [{_fmt(-LOCAL_AREA_M)}, {_fmt(LOCAL_AREA_M)}]")
    if b == "windows":
        return "an array of tables"
    raise ValueError(f"unknown key type {b!r}")


# ------------------------------------------------------------------------- validation


class _Ctx:
    """Names the source of a value in messages: the file, and the --set that gave it."""

    def __init__(self, source: str, set_by: dict[tuple[str, str], str]):
        self.source = source
        self.set_by = set_by

    def error(self, where: str, name: str | None, problem: str, by: tuple[str, str] | None = None,
              *also: tuple[str, str]) -> ConfigError:
        """A ConfigError for ``where name``; ``by`` is the (section, key) whose --set gave the
        value, ``also`` the other keys a check involves (the first one set by --set is named)."""
        origin = self.source
        override = next((self.set_by[b] for b in (by, *also) if b in self.set_by), None)
        if override:
            origin += f", --set {override}"
        head = f"{where} {name}" if name else where
        return ConfigError(f"{origin}: {head}: {problem}")


def _suggest(name: str, options: Iterable[str], form: str = '"{}"') -> str:
    close = difflib.get_close_matches(name, list(options), n=1, cutoff=0.6)
    return f" (did you mean {form.format(close[0])}?)" if close else ""


_PATH_RE = re.compile(r"\s*- at `\$(.*)`$")
_MISSING_RE = re.compile(r"missing required field `(\w+)`")


def _prepare(cls: type, table: Any, where: str, by: tuple[str, str], ctx: _Ctx) -> dict:
    """Check names and shapes of one table before msgspec converts it; returns the table
    with TOML's spellings turned into the model's (false of a limit: None; 45.0 of an
    integer: 45)."""
    if not isinstance(table, dict):
        raise ctx.error(where, None, f"expected a table, got {_show(table)}", by)
    keys = keys_of(cls)
    out = {}
    for name, v in table.items():
        k = keys.get(name)
        if k is None:
            raise ctx.error(where, name, "unknown key" + _suggest(name, keys), by if by[1] else (by[0], name))
        if k.x("limit") and v is False:
            v = None
        elif k.base is int and isinstance(v, float) and v.is_integer() and math.isfinite(v):
            v = int(v)
        elif k.base is datetime.date and isinstance(v, datetime.datetime):
            raise _bad(ctx, where, k, v, by if by[1] else (by[0], name))
        elif k.base == "windows":
            label = f"[[{by[0]}.{name}]]"
            if not isinstance(v, list) or not all(isinstance(w, dict) for w in v):
                raise ctx.error(where, name, f"expected an array of tables ({label}), got {_show(v)}", (by[0], name))
            v = [_prepare(k.window, w, f"{label} #{i + 1}", (by[0], name), ctx) for i, w in enumerate(v)]
        out[name] = v
    return out


def _bad(ctx: _Ctx, where: str, k: Key, v: Any, by: tuple[str, str], table: dict | None = None) -> ConfigError:
    return ctx.error(where, k.name, f"expected {_phrase(k, table)}, got {_show(v)}", by)


def _convert(cls: type, table: dict, where: str, section: str, ctx: _Ctx) -> Any:
    """msgspec's conversion of one prepared table; its errors become ours."""
    try:
        return msgspec.convert(table, cls, strict=True)
    except msgspec.ValidationError as exc:
        text = str(exc)
        m = _PATH_RE.search(text)
        path = re.findall(r"\.(\w+)|\[(\d+)\]", m.group(1)) if m else []
        keys, at, label = keys_of(cls), where, ""
        item_table: Any = table
        k = None
        for name, index in path:
            if name and k is None:
                k = keys[name]
                item_table = table.get(name)
            elif index and k is not None and k.base == "windows":
                i = int(index)
                label, item_table = f"[[{section}.{k.name}]] #{i + 1}", item_table[i]
                keys, k, table = keys_of(k.window), None, item_table
            else:
                break   # an element of an array: the message shows the whole value
        by = (section, path[0][0]) if path else (section, "")
        if k is None:
            missing = _MISSING_RE.search(text)
            if missing:
                mk = keys[missing.group(1)]
                raise ctx.error(label or at, mk.name, f"missing, expected {_phrase(mk)}", by) from None
            raise ctx.error(label or at, None, text.split(" - at ")[0], by) from None
        raise _bad(ctx, label or at, k, table[k.name], by, table) from None


def _gt_keys(cls: type, obj: Any, table: dict, where: str, by: tuple[str, str], ctx: _Ctx) -> None:
    for k in keys_of(cls).values():
        other = k.x("gt_key")
        mine, theirs = getattr(obj, k.name), getattr(obj, other, None) if other else None
        if other and None not in (mine, theirs) and not mine > theirs:
            mine_by = by if by[1] else (by[0], k.name)
            raise ctx.error(where, k.name, f"expected {_phrase(k, msgspec.structs.asdict(obj))}, got "
                            f"{_show(table.get(k.name, mine))}", mine_by, by if by[1] else (by[0], other))


def _build(cls: type, table: Any, section: str, ctx: _Ctx) -> Any:
    where = f"[{section}]"
    prepared = _prepare(cls, table, where, (section, ""), ctx)
    obj = _convert(cls, prepared, where, section, ctx)
    _gt_keys(cls, obj, prepared, where, (section, ""), ctx)
    for k in keys_of(cls).values():
        if k.base == "windows":
            for i, (w, raw) in enumerate(zip(getattr(obj, k.name), prepared.get(k.name, ()))):
                _gt_keys(k.window, w, raw, f"[[{section}.{k.name}]] #{i + 1}", (section, k.name), ctx)
    return obj


def _resolve(cfg: BenchConfig) -> BenchConfig:
    """Fill the derived defaults and the open window ends (end of the run)."""
    sections = {}
    for name, cls in SECTIONS.items():
        sec = getattr(cfg, name)
        changes = {}
        for k in keys_of(cls).values():
            if k.x("derived") and getattr(sec, k.name) is None:
                src_section, src_key = k.x("derived").split(".")
                value = getattr(getattr(cfg, src_section), src_key)
                changes[k.name] = float(value) if isinstance(value, int) and not isinstance(value, bool) else value
            if k.base == "windows":
                changes[k.name] = tuple(
                    msgspec.structs.replace(w, end_s=cfg.scenario.duration_s)
                    if getattr(w, "end_s", 0.0) is None else w for w in getattr(sec, k.name))
        sections[name] = msgspec.structs.replace(sec, **changes) if changes else sec
    return dataclasses.replace(cfg, **sections)


def _divides(rate_hz: float, step_rate_hz: float) -> bool:
    n = step_rate_hz / rate_hz
    return rate_hz <= step_rate_hz * (1 + 1e-12) and abs(n - round(n)) < 1e-9 * n


def _check_across(cfg: BenchConfig, ctx: _Ctx) -> None:
    """Checks that involve more than one key."""
    sc, board = cfg.scenario, cfg.board
    lo, hi = (datetime.date.fromisoformat(keys_of(ScenarioConfig)["start_date"].x(b)) for b in ("ge_date", "le_date"))
    if not lo <= sc.start_date <= hi:
        raise _bad(ctx, "[scenario]", keys_of(ScenarioConfig)["start_date"], sc.start_date, ("scenario", "start_date"))
    t = sc.start_utc
    if t.tzinfo is not None or t.microsecond:
        raise _bad(ctx, "[scenario]", keys_of(ScenarioConfig)["start_utc"], t, ("scenario", "start_utc"))
    steps_per_s = 1.0 / sc.dt_s
    if abs(steps_per_s - round(steps_per_s)) > 1e-9 * steps_per_s:
        raise ctx.error("[scenario]", "dt_s", f"expected a step that divides 1 s (e.g. 0.01), got {_show(sc.dt_s)}",
                        ("scenario", "dt_s"))
    for section, name in (("ir", "update_hz"), ("output", "states_rate_hz")):
        rate = getattr(getattr(cfg, section), name)
        if not _divides(rate, round(steps_per_s)):
            raise ctx.error(f"[{section}]", name, f"expected a rate that divides the step rate 1/dt_s = "
                            f"{round(steps_per_s)} Hz, got {_show(rate)}", (section, name), ("scenario", "dt_s"))
    if cfg.output.plots and not cfg.output.logs:
        raise ctx.error("[output]", "plots", "expected false when logs = false (the plots are drawn from "
                        "states.csv), got true", ("output", "plots"), ("output", "logs"))
    if board.kind == "native" and not board.firmware.strip():
        raise ctx.error("[board]", "firmware", 'expected the firmware\'s C files when kind = "native", got ""',
                        ("board", "firmware"), ("board", "kind"))
    if board.kind == "serial" and not board.uart0:
        raise ctx.error("[board]", "uart0", 'expected a port path or pyserial URL when kind = "serial", got ""',
                        ("board", "uart0"), ("board", "kind"))
    gps = cfg.gps
    if gps.start != "running":
        from nmea.profiles import PROFILES
        profile = PROFILES[gps.receiver]
        if getattr(profile, f"{gps.start}_start_s") is None:
            stated = [k for k in ("hot", "warm", "cold") if getattr(profile, f"{k}_start_s") is not None]
            raise ctx.error("[gps]", "start", f"expected one of the start times the {gps.receiver} profile states "
                            f"({', '.join(stated)}), got {_show(gps.start)}", ("gps", "start"), ("gps", "receiver"))
    from hil.bounded import input_problem    # "a directory", "no such file", ...
    if gps.capture and (problem := input_problem(gps.capture)):
        raise ctx.error("[gps]", "capture", f"expected a readable NMEA log file, got {_show(gps.capture)} "
                        f"({problem})", ("gps", "capture"))
    if board.kind == "serial" and board.command_source == "dac" and not board.io:
        raise ctx.error("[board]", "io", 'expected a port path or pyserial URL when command_source = "dac" '
                        'and kind = "serial", got ""', ("board", "io"), ("board", "command_source"), ("board", "kind"))
    f = cfg.faults
    for section, cls in (("faults", FaultsConfig), ("pilot", PilotConfig)):
        for kind, k in keys_of(cls).items():
            if k.base == "windows" and k.window.conflicts_by is not None:
                _check_overlaps(getattr(getattr(cfg, section), kind), kind, k.window.conflicts_by, ctx, section)
    p = cfg.pilot
    if not p.pwm_off_us < p.threshold_us < p.pwm_on_us:
        raise ctx.error("[pilot]", "threshold_us", f"expected a number between pwm_off_us ({_fmt(p.pwm_off_us)}) and "
                        f"pwm_on_us ({_fmt(p.pwm_on_us)}), got {_show(p.threshold_us)}", ("pilot", "threshold_us"),
                        ("pilot", "pwm_off_us"), ("pilot", "pwm_on_us"))
    for i, w in enumerate(f.ir_vmax):
        voffset = getattr(cfg.ir, f"{w.pair}_voffset_v")
        if not w.vmax_v > voffset:
            raise ctx.error(f"[[faults.ir_vmax]] #{i + 1}", "vmax_v", f"expected a number > [ir] {w.pair}_voffset_v "
                            f"({_fmt(voffset)}), got {_show(w.vmax_v)}", ("faults", "ir_vmax"), ("ir", f"{w.pair}_voffset_v"))
    _check_sums(cfg, ctx)


def _check_sums(cfg: BenchConfig, ctx: _Ctx) -> None:
    """What several keys add up to: the latency of a fix, and the change of the wind."""
    f = cfg.faults
    for i, w in enumerate(f.gps_latency):   # windows of a kind do not overlap
        if not cfg.gps.latency_s + w.extra_s < 1:
            raise ctx.error(f"[[faults.gps_latency]] #{i + 1}", "extra_s", f"expected a number < 1 - [gps] latency_s "
                            f"({_fmt(cfg.gps.latency_s)}): the fix must stay younger than the previous one, got "
                            f"{_show(w.extra_s)}", ("faults", "gps_latency"), ("gps", "latency_s"))
    for axis in ("north_mps", "east_mps", "down_mps"):
        change = (abs(sum(getattr(w, axis) for w in f.wind_step)) + sum(abs(getattr(w, axis)) for w in f.wind_gust))
        if change > WIND_CHANGE_MAX_MPS:
            raise ctx.error("[faults]", f"wind_step/wind_gust {axis}", f"expected the steps and gusts to change the "
                            f"wind by at most {_fmt(WIND_CHANGE_MAX_MPS)} m/s, got up to {_fmt(change)} m/s",
                            ("faults", "wind_step"), ("faults", "wind_gust"))


def _check_overlaps(windows: tuple, kind: str, by: tuple, ctx: _Ctx, section: str = "faults") -> None:
    for i, a in enumerate(windows):
        for j in range(i):
            b = windows[j]
            same_target = all(getattr(a, k) == getattr(b, k) or "both" in (getattr(a, k), getattr(b, k))
                              or "all" in (getattr(a, k), getattr(b, k)) for k in by)
            if same_target and a.start_s < b.end_s and b.start_s < a.end_s:
                raise ctx.error(f"[[{section}.{kind}]] #{i + 1}", "start_s",
                                f"expected no overlap with #{j + 1} ({_fmt(b.start_s)} to {_fmt(b.end_s)} s), "
                                f"got {_fmt(a.start_s)} to {_fmt(a.end_s)} s", (section, kind))


# ------------------------------------------------------------------------ public API


def _parse_override(text: str) -> tuple[str, str, Any]:
    name, sep, raw = text.partition("=")
    parts = name.strip().split(".")
    if not sep or len(parts) != 2 or not all(parts):
        raise ConfigError(f"--set {text}: expected SECTION.KEY=VALUE, e.g. gps.pos_noise_m=2")
    raw = raw.strip()
    from hil.bounded import loads_toml     # deep nesting is a TOML error, not a RecursionError
    try:
        parsed = loads_toml(f"v = {raw}")
    except tomllib.TOMLDecodeError:
        return parts[0], parts[1], raw  # a bare word such as serial or /dev/ttyUSB0
    if list(parsed) != ["v"]:
        # "1\nx = 2": more TOML after the value, which would be dropped without a word.
        raise ConfigError(f"--set {text!r}: expected one value after '=', got more TOML after it")
    return parts[0], parts[1], parsed["v"]


def _from_table(raw: dict, source: str, overrides: Iterable[str]) -> BenchConfig:
    raw = {k: (dict(v) if isinstance(v, dict) else v) for k, v in raw.items()}
    set_by: dict[tuple[str, str], str] = {}
    for text in overrides:
        section, name, value = _parse_override(text)
        if section not in SECTIONS:
            raise ConfigError(f"{source}, --set {text}: [{section}]: unknown section"
                              + _suggest(section, SECTIONS, "[{}]"))
        table = raw.setdefault(section, {})
        if not isinstance(table, dict):
            raise ConfigError(f"{source}: [{section}]: expected a table, got {_show(table)}")
        table[name] = value
        set_by[(section, name)] = text
    ctx = _Ctx(source, set_by)
    for section in raw:
        if section not in SECTIONS:
            raise ctx.error(f"[{section}]", None, "unknown section" + _suggest(section, SECTIONS, "[{}]"))
    built = {name: _build(cls, raw.get(name, {}), name, ctx) for name, cls in SECTIONS.items()}
    cfg = _resolve(BenchConfig(**built, source=source))
    _check_across(cfg, ctx)
    return cfg


def loads_config(text: str, source: str = "<string>", overrides: Iterable[str] = ()) -> BenchConfig:
    """Parse and validate TOML text; ``source`` names it in messages.

    Raises
    ------
    ConfigError
        Syntax error (with line and column), unknown section or key, wrong type or
        a value out of its range.
    """
    from hil.bounded import loads_toml     # deep nesting is a TOML error, not a RecursionError
    try:
        raw = loads_toml(text)
    except tomllib.TOMLDecodeError as e:
        m = re.search(r"\(at line (\d+), column (\d+)\)", str(e))
        msg = re.sub(r"\s*\(at .*\)$", "", str(e))
        where = f"line {m.group(1)}, column {m.group(2)}" if m else "end of file"
        raise ConfigError(f"{source}: {where}: TOML syntax error: {msg}") from None
    return _from_table(raw, source, overrides)


def load_config(path: str | Path, overrides: Iterable[str] = ()) -> BenchConfig:
    """Read, merge ``--set`` style overrides into, and validate a bench.toml.

    Parameters
    ----------
    path
        The TOML file.
    overrides
        ``SECTION.KEY=VALUE`` strings; VALUE is read as a TOML value, else as a bare
        string (``board.kind=serial``). Applied in order, before validation.

    Raises
    ------
    ConfigError
        The file cannot be read or the configuration is invalid.
    """
    from hil.bounded import read_bytes      # within a stated size: /dev/zero is refused
    try:
        text = read_bytes(path).decode("utf-8")
    except OSError as e:
        raise ConfigError(f"{path}: cannot read: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise ConfigError(f"{path}: not UTF-8 text (byte {e.start})") from None
    return loads_config(text, str(path), overrides)


def default_config() -> BenchConfig:
    """The configuration an empty bench.toml gives (the thesis HIL scenario)."""
    return _from_table({}, "<defaults>", ())


def firmware_differs_from_listing(cfg: BenchConfig) -> list[str]:
    """The ``[firmware]`` build constants that differ from the Appendix C listing.

    Returns
    -------
    list of str
        One ``"[firmware] key = value (listing: value)"`` line per difference; empty for
        the listing's build.
    """
    listing = FirmwareConfig()
    out = []
    for name in FirmwareConfig.__struct_fields__:
        ours, theirs = getattr(cfg.firmware, name), getattr(listing, name)
        if ours != theirs:
            out.append(f"[firmware] {name} = {_toml_inline(ours)} (listing: {_toml_inline(theirs)})")
    return out


def config_warnings(cfg: BenchConfig) -> list[str]:
    """Legal but suspicious settings, one message each (the bench prints them, runs on).

    Covers a scenario origin, path or start that differs from the firmware build, a
    uart0 rate the emulated firmware was not built for, waypoints the firmware divides
    by zero on, and faults scheduled after the end of the run.
    """
    sc, fw, src = cfg.scenario, cfg.firmware, cfg.source or "<config>"
    out = []
    if (sc.origin_lat_deg, sc.origin_lon_deg) != (fw.origin_lat_deg, fw.origin_lon_deg):
        out.append(f"{src}: [scenario] origin ({_fmt(sc.origin_lat_deg)}, {_fmt(sc.origin_lon_deg)}) differs from "
                   f"the firmware's ({_fmt(fw.origin_lat_deg)}, {_fmt(fw.origin_lon_deg)}): the board computes "
                   "positions from another origin than the host")
    if sc.waypoints != fw.waypoints:
        out.append(f"{src}: [scenario] waypoints differ from [firmware] waypoints: cross-track error is scored "
                   "against a path the firmware does not fly")
    n0, e0 = fw.waypoints[0]
    if math.hypot(sc.start_north_m - n0, sc.start_east_m - e0) > START_OFFSET_WARN_M:
        out.append(f"{src}: [scenario] start ({_fmt(sc.start_north_m)}, {_fmt(sc.start_east_m)}) m is not at the "
                   f"firmware's first waypoint ({_fmt(n0)}, {_fmt(e0)}) m")
    if sc.start_alt_msl_m != fw.h_d_m:
        out.append(f"{src}: [scenario] start_alt_msl_m = {_fmt(sc.start_alt_msl_m)} differs from [firmware] "
                   f"h_d_m = {fw.h_d_m}")
    assert sc.start_alt_msl_m is not None  # load_config fills it from [firmware] h_d_m
    if sc.start_alt_msl_m <= sc.ground_alt_msl_m:
        out.append(f"{src}: [scenario] the start altitude {_fmt(sc.start_alt_msl_m)} m is not above the ground "
                   f"(ground_alt_msl_m = {_fmt(sc.ground_alt_msl_m)} m): the run ends at once with a ground impact")
    elif fw.h_d_m <= sc.ground_alt_msl_m:
        out.append(f"{src}: [firmware] h_d_m = {fw.h_d_m} m is not above the ground ([scenario] ground_alt_msl_m = "
                   f"{_fmt(sc.ground_alt_msl_m)} m): the firmware's set point flies the aircraft into it")
    if cfg.board.kind == "serial" and not cfg.board.io:
        # Without io the host cannot send R: the board keeps its state between runs.
        out.append(f"{src}: [board] io is not set: the host cannot reset the board (R), so a run starts "
                   "from whatever state the last one left (waypoint index, calibration): power-cycle it first")
    if cfg.board.kind == "emulated" and cfg.board.baud != LISTING_UART0_BAUD:
        out.append(f"{src}: [board] baud = {cfg.board.baud}: the listing sets UART0 to {LISTING_UART0_BAUD} baud "
                   "(UBR0 = 3, UMCTL0 = 0x4A from ACLK); the emulated board is taken to be built for the new rate")
    for i in range(len(fw.waypoints) - 1):
        if fw.waypoints[i] == fw.waypoints[i + 1]:
            out.append(f"{src}: [firmware] waypoints {i} and {i + 1} coincide: the firmware divides 0 by 0 on that "
                       "leg (NaN commands)")
    for f in cfg.faults.schedule():
        if f["start_s"] >= sc.duration_s:
            out.append(f"{src}: [[faults.{f['kind']}]] at {_fmt(f['start_s'])} s is after the end of the run "
                       f"({_fmt(sc.duration_s)} s): never injected")
    pilot = cfg.pilot
    for i, w in enumerate(pilot.override):
        if w.start_s >= sc.duration_s:
            out.append(f"{src}: [[pilot.override]] #{i + 1} at {_fmt(w.start_s)} s is after the end of the run "
                       f"({_fmt(sc.duration_s)} s): the switch stays on")
    if pilot.stick and pilot.mode != "script":
        out.append(f'{src}: [[pilot.stick]] entries are flown only with [pilot] mode = "script" (mode is '
                   f'"{pilot.mode}")')
    if cfg.board.kind == "model" and (pilot.override or fw.override_isr):
        out.append(f"{src}: [board] kind = \"model\": the design board has no handler for the remote-pilot line "
                   "(the pilot's sticks still reach the FS-8)")
    if cfg.board.kind == "serial" and firmware_differs_from_listing(cfg):
        out.append(f"{src}: [firmware] differs from the listing; with a serial board it only sets what the host "
                   "expects (the flashed firmware decides)")
    return out


# ----------------------------------------------------------------- TOML and the doc


def _plain(v: Any) -> Any:
    """TOML-shaped data: structs to tables, tuples to arrays, None (a disabled limit) to false."""
    if v is None:
        return False
    if isinstance(v, msgspec.Struct):
        return {name: _plain(getattr(v, name)) for name in v.__struct_fields__}
    if isinstance(v, tuple):
        return [_plain(x) for x in v]
    return v


def _toml_inline(v: Any) -> str:
    """One value as inline TOML (for messages and the doc)."""
    v = _plain(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_inline(x) for x in v) + "]"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (datetime.date, datetime.time)):
        return v.isoformat()
    return repr(v)


def to_toml(cfg: BenchConfig) -> str:
    """The full effective configuration as TOML (every key, derived values resolved).

    ``loads_config(to_toml(cfg)) == cfg``.
    """
    import tomli_w
    return tomli_w.dumps({name: _plain(getattr(cfg, name)) for name in SECTIONS})


def _md(text: str) -> str:
    return " ".join(text.split()).replace("|", "\\|")


def _default_text(k: Key) -> str:
    if k.x("derived"):
        section, name = k.x("derived").split(".")
        return f"[{section}] {name}"
    if k.base == "windows":
        return "none"
    if k.name == "end_s":
        return "end of run"
    if k.required:
        return "required"
    return "`" + _toml_inline(k.default).replace("|", "\\|") + "`"


def _type_text(k: Key, section: str = "faults") -> str:
    b = k.base
    if b == "windows":
        return f"array of `[[{section}.{k.name}]]` tables"
    if b is int and k.choices:
        return "integer"
    if b in (float, int):
        s = "number" if b is float else "integer"
        if k.alternative:
            s = f'"{k.alternative}" or {s}'
        return s + (" or false" if k.x("limit") else "")
    if b is str and k.choices:
        return " or ".join(json.dumps(c) for c in k.choices)
    return {bool: "true or false", str: "string", datetime.date: "date", datetime.time: "time (HH:MM:SS)",
            "points": "array of [north_m, east_m]"}[b]


def _table(cls: type, section: str = "faults") -> list[str]:
    rows = ["| key | type | range | default | unit | meaning |", "|---|---|---|---|---|---|"]
    for k in keys_of(cls).values():
        doc = k.doc
        for target, _ in k.targets:
            if target.startswith("build."):
                doc += f" Build constant `{target[len('build.'):]}`."
        rows.append(f"| `{k.name}` | {_md(_type_text(k, section))} | {_md(range_text(k))} | {_default_text(k)} | "
                    f"{_md(k.unit)} | {_md(doc)} |")
    return rows


def _windows_of(cls: type) -> list[Key]:
    return [k for k in keys_of(cls).values() if k.base == "windows"]


def _ranges() -> list[str]:
    """Every range and why it was chosen, one row per key with a range."""
    rows = ["| key | range | unit | why |", "|---|---|---|---|"]
    for name, cls in SECTIONS.items():
        tables = [(f"[{name}]", cls)] + [(f"[[{name}.{k.name}]]", k.window) for k in _windows_of(cls)]
        for where, c in tables:
            for k in keys_of(c).values():
                rng = range_text(k)
                if rng:
                    rows.append(f"| `{where} {k.name}` | {_md(rng)} | {_md(k.unit)} | {_md(k.x('why', ''))} |")
    return rows


def reference_markdown() -> str:
    """The key reference of docs/configuration.md, generated from the model."""
    out = []
    for name, cls in SECTIONS.items():
        out += [f"### [{name}]", "", _md(cls.__doc__ or ""), ""] + _table(cls, name) + [""]
        for k in _windows_of(cls):
            out += [f"#### [[{name}.{k.name}]]", "", _md(k.window.__doc__ or ""), ""] + _table(k.window, name) + [""]
    out += ["### Ranges", "", "Every range, checked when the file is loaded, and why it is what it is "
            "(a key without a reason has the range its meaning gives it).", ""] + _ranges() + [""]
    return "\n".join(out).rstrip() + "\n"


DOC_BEGIN = "<!-- BEGIN KEY REFERENCE (generated: python -m hil.config --write-doc) -->"
DOC_END = "<!-- END KEY REFERENCE -->"


def _doc_with_reference(doc: str) -> str:
    head, sep, rest = doc.partition(DOC_BEGIN)
    _, sep2, tail = rest.partition(DOC_END)
    if not sep or not sep2:
        raise ValueError(f"markers {DOC_BEGIN!r} and {DOC_END!r} not found")
    return f"{head}{DOC_BEGIN}\n\n{reference_markdown()}\n{DOC_END}{tail}"


def main(argv: list[str]) -> int:
    """``python -m hil.config --write-doc FILE``: refresh the generated key reference."""
    if len(argv) != 2 or argv[0] != "--write-doc":
        print("usage: python -m hil.config --write-doc docs/configuration.md", file=sys.stderr)
        return 2
    path = Path(argv[1])
    path.write_text(_doc_with_reference(path.read_text(encoding="utf-8")), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
