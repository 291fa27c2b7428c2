"""The model of the windows and events of ``[faults]`` and ``[pilot]``, and both sections."""

from typing import Annotated, Any, ClassVar, Literal

import msgspec

from hil.config.schema import (_LOCAL_WHY, _STRUCT, _VOFFSET_WHY, ANALOG_RAIL_V, LOCAL_AREA_M, MAX_DURATION_S,
                               WIND_CHANGE_MAX_MPS, key)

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


class Window(msgspec.Struct, **_STRUCT):
    #: Keys whose equal values (or "both"/"all") put two windows on the same target, which
    #: must not overlap; None: an event (no window), (): windows of the kind may overlap.
    conflicts_by: ClassVar[tuple | None] = ()


class Span(Window, **_STRUCT):
    """A window from start_s to end_s (left out: to the end of the run); the kind's own
    keys follow these two."""

    start_s: Annotated[float, _START]
    end_s: Annotated[float, _END] | None = None


class GpsDropout(Span, **_STRUCT):
    """No fix for a while: no-fix sentences (quality 0, empty fields) or no bytes at all."""

    mode: Annotated[Literal["no-fix", "silence"], key("", "no-fix: sentences with empty fields; silence: nothing "
                                                      "sent.")] = "no-fix"


class GpsGlitch(Span, **_STRUCT):
    """The reported position jumps by an offset for the window."""

    north_m: Annotated[float, key("m", "Offset north.", ge=-LOCAL_AREA_M, le=LOCAL_AREA_M, why=_LOCAL_WHY)] = 0.0
    east_m: Annotated[float, key("m", "Offset east.", ge=-LOCAL_AREA_M, le=LOCAL_AREA_M, why=_LOCAL_WHY)] = 0.0
    up_m: Annotated[float, key("m", "Offset up.", ge=-10000, le=10000, why="10 km either way")] = 0.0


class GpsLatency(Span, **_STRUCT):
    """Extra age of the reported fix, on top of [gps] latency_s."""

    extra_s: Annotated[float, key("s", "Added latency.", gt=0, lt=1, why="younger than the previous fix; "
                                  "the total of [gps] latency_s and overlapping windows too")] = 0.5


class GpsNoise(Span, **_STRUCT):
    """Extra position/velocity noise, on top of [gps]."""

    pos_m: Annotated[float, key("m", "Standard deviation of the added position noise, per axis.", ge=0, le=1000,
                                why="as [gps] pos_noise_m")] = 0.0
    vel_mps: Annotated[float, key("m/s", "Standard deviation of the added velocity noise, per axis.", ge=0, le=20,
                                  why="as [gps] vel_noise_mps")] = 0.0


class GpsSentenceSet(Span, **_STRUCT):
    """The receiver sends another sentence set (GSA and GSV overwrite the firmware's GGA buffer)."""

    sentences: Annotated[Literal["garmin-default"], key("", "garmin-default: the GPS 15L factory output set "
                                                        "(RMC, GGA, GSA, GSV, PGRME, VTG).")] = "garmin-default"


class GpsTimeDecimals(Span, **_STRUCT):
    """Time of fix written with decimals (hhmmss.ss), as a misconfigured receiver does."""

    decimals: Annotated[int, key("", "Decimals of the seconds.", ge=1, le=3)] = 2


class GpsSatellites(Span, **_STRUCT):
    """Fewer or more satellites for the window: GSA, GSV and GGA change with them; under three, no fix."""

    num_sats: Annotated[int, key("", "Satellites used during the window.", ge=0, le=12)] = 4
    hdop: Annotated[float, key("", "HDOP during the window.", ge=0.5, le=99.9,
                               why="the GGA field's range in the GPS 15L specification (4.2.4)")] = 4.0


class GpsLeapSecond(Window, **_STRUCT):
    """A UTC leap second: the second after the first hh:mm:59 at or after t_s reads hh:mm:60, and
    the receiver's UTC runs a second behind from then on."""

    conflicts_by: ClassVar[tuple | None] = None
    t_s: Annotated[float, _AT]


class GpsTimeJump(Window, **_STRUCT):
    """The receiver's UTC (and date) jumps by jump_s from t_s on (a week-number rollover is
    -619315200 s)."""

    conflicts_by: ClassVar[tuple | None] = None
    t_s: Annotated[float, _AT]
    jump_s: Annotated[float, key("s", "Size of the jump (negative: back in time).", ge=-700_000_000,
                                 le=700_000_000, why="about 22 years either way: a week-number rollover "
                                 "(1024 weeks) fits, and the date stays one RMC can write")] = 3600.0


class UartGarbage(Window, **_STRUCT):
    """A burst of random bytes on the uart0 wire."""

    conflicts_by: ClassVar[tuple | None] = None
    t_s: Annotated[float, _AT]
    nbytes: Annotated[int, key("bytes", "Length of the burst.", ge=1, le=4096,
                               why="about four seconds of the wire at 9600 baud")] = 32
    direction: Annotated[Literal["rx", "tx"], key("", "rx: into the board (with the NMEA); tx: out of the "
                                                  "board.")] = "rx"


class UartCut(Span, **_STRUCT):
    """The uart0 wire is cut: bytes in the window are lost."""

    conflicts_by: ClassVar[tuple | None] = ("direction",)
    direction: Annotated[Literal["rx", "tx", "both"], key("", "rx (into the board), tx (out of the board) or "
                                                          "both.")] = "both"


class IrBias(Span, **_STRUCT):
    """A constant voltage added to one IR pair."""

    conflicts_by: ClassVar[tuple | None] = ("pair",)
    pair: Annotated[_Pair, key("", "IR pair.")] = "roll"
    bias_v: Annotated[float, key("V", "Added voltage.", ge=-ANALOG_RAIL_V, le=ANALOG_RAIL_V,
                                 why="the whole rail either way")] = 0.0


class IrVmax(Span, **_STRUCT):
    """One IR pair has another Vmax than the firmware and copilot assume."""

    conflicts_by: ClassVar[tuple | None] = ("pair",)
    pair: Annotated[_Pair, key("", "IR pair.")] = "roll"
    vmax_v: Annotated[float, key("V", "Vmax of the pair during the window.", gt=0, le=ANALOG_RAIL_V,
                                 why="above the pair's [ir] voffset_v, at most the rail")] = 3.0


class IrNoise(Span, **_STRUCT):
    """Extra noise on the IR pair voltages, on top of [ir] noise_v."""

    conflicts_by: ClassVar[tuple | None] = ("pair",)
    pair: Annotated[Literal["roll", "pitch", "vertical", "all"], key("", "IR pair, or all.")] = "all"
    noise_v: Annotated[float, key("V", "Standard deviation of the added noise.", ge=0, le=1,
                                  why="as [ir] noise_v")] = 0.0


class WindStep(Window, **_STRUCT):
    """From t_s on, the wind changes by this much (and stays)."""

    conflicts_by: ClassVar[tuple | None] = None
    t_s: Annotated[float, _AT]
    north_mps: Annotated[float, _change("Change of the wind towards north.")] = 0.0
    east_mps: Annotated[float, _change("Change of the wind towards east.")] = 0.0
    down_mps: Annotated[float, _change("Change of the wind downwards.")] = 0.0


class WindGust(Span, **_STRUCT):
    """A 1-cosine gust over the window, peaking at its middle with these amplitudes."""

    north_mps: Annotated[float, _change("Peak gust towards north.")] = 0.0
    east_mps: Annotated[float, _change("Peak gust towards east.")] = 0.0
    down_mps: Annotated[float, _change("Peak gust downwards.")] = 0.0


class BoardReset(Window, **_STRUCT):
    """The board is reset: the firmware restarts from main() and recalibrates."""

    conflicts_by: ClassVar[tuple | None] = None
    t_s: Annotated[float, _AT]


_PULSE_WHY = ("what RC receivers put out: nominally 1000 to 2000 us, about 800 to 2200 us with the "
              "transmitter's travel adjust")


def _pulse(doc: str, to: str) -> msgspec.Meta:
    return key("us", doc, ge=800, le=2200, why=_PULSE_WHY, to=to)


class PilotSwitchGlitch(Span, **_STRUCT):
    """A noisy switch channel: in the window, each 20 ms frame's pulse is, with probability
    rate, a short one (width_us) instead of the switch's, as a receiver with a weak signal
    puts out (0: the pulse is missing)."""

    rate: Annotated[float, key("", "Probability that a frame's pulse is a glitch.", ge=0, le=1,
                               why="a probability")] = 0.1
    width_us: Annotated[float, key("us", "Width of a glitched pulse (0: no pulse in the frame).", ge=0, le=2200,
                                   why="from no pulse to the longest a receiver puts out")] = 1000.0


class PilotOverride(Span, **_STRUCT):
    """A time the safety pilot holds the transmitter switch off: the pilot flies (thesis 7.3)."""



_DEMAND_WHY = ("the IR pairs follow eq. 4.1's sine only for modest angles (about +-45 deg, thesis 4.1): the FS-8 "
               "can hold no more")


class PilotStick(Window, **_STRUCT):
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
