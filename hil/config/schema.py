"""The configuration model: constants, key metadata and the section structs.

Every field's annotation carries a :func:`key` (unit, range, doc text and, where a
component takes the value, the parameter it sets), and its default is the key's default.
The fault and pilot windows are in :mod:`hil.config.windows`; the whole configuration,
:class:`~hil.config.sections.BenchConfig`, in :mod:`hil.config.sections`.
"""

import datetime
import typing
from typing import Annotated, Any, Literal

import msgspec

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
