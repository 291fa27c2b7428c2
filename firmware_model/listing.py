"""The Appendix C flight-computer firmware, mirrored statement by statement.

Read it beside the thesis listing: globals and functions keep their C names and order.
Target semantics come from :mod:`firmware_model.ctypes16` (docs/fidelity.md says why):

* every float value is a binary32 held in a Python float; ``F(...)`` rounds once per C
  operator, in C's evaluation order (left to right, int -> float where C converts);
* ``int`` values are kept in 16-bit range; char arrays are ``bytearray`` (plain char is
  unsigned on IAR EW430);
* ``struct gpsChars`` is one 51-byte record (``c_chars``) addressed by member offset, so
  an overrun of one member runs into the next as on the target;
* an access outside a global array, a NaN or out-of-range float -> int conversion, a
  division by zero and a signed overflow are undefined in C: each is reported as a
  :class:`Finding` and the model goes on (writes are dropped, reads give 0, see
  ``docs/firmware-model.md``).

One idiom for C's unchecked operations, the same everywhere:

* an array index that is not a constant or the counter of a loop with constant bounds
  is read with :meth:`Firmware._at` and written with :meth:`Firmware._put`, which check
  it against the array's own length;
* every ``+`` on an ``int`` (``count++``, ``5+count``, ``it+1``, ``i++``, ``j = j+1``,
  ``jk=jk+1``, ``currWpt+1``, the calibration sum) is :meth:`Firmware._add`, which
  wraps to 16 bits and reports a signed overflow (``unsigned`` arithmetic, defined modulo
  2**16, stays plain: ``itoa``'s ``n % 10 + '0'`` is at most 57);
* the counter of a loop with constant bounds (the ``for`` loops, the ``while`` of
  ``sendOutput2Ground``) is a Python ``range``: it stays inside its array and cannot
  overflow.

Python spellings: ``lambda`` (a keyword) is ``lambda_``; ``x++`` is spelt out; a
``while (!(IFG1 & UTXIFG0));`` wait and the empty delay loops have no observable effect
and appear as comments (the global ``i`` that a delay loop leaves at 0 is still set).
"""
from __future__ import annotations

from dataclasses import dataclass

from firmware_model.build import FirmwareBuild
from firmware_model.ctypes16 import (
    atof, atoi, atol, c_atan2, c_cos, c_pow, c_sin, c_sqrt, cdiv, f32 as F, fdiv,
    float_to_int16, int16, literal as L, snprintf_f, uint16,
)
from firmware_model.mcu import URXE0, URXIE0, USPIE1, UTXE0, WDTHOLD, WDTPW
from firmware_model.mcu.adc12 import (
    ADC12ON, CONSEQ_1, ENC, EOS, INCH_0, INCH_1, INCH_2, INCH_3, MSC, REF2_5V, REFON,
    SHP, SHS_1, SHT0_8, SREF_1,
)
from firmware_model.mcu.timer_a import MC_1, OUTMOD_4, TASSEL_1
from firmware_model.mcu.usart import CHAR, CKPL, MM, SSEL0, SSEL1, STC, SWRST, SYNC

SIZECHARS = 6  # 6 for at least one decimal digit, including neg. numbers

# struct gpsChars: member offsets in the 51-byte record (all char, no padding).
chLatDeg = 0        # char chLatDeg[3]
chLongDeg = 3       # char chLongDeg[4]
chLongMin = 7       # char chLongMin[8]
chLatMin = 15       # char chLatMin[8]
chTime = 23         # char chTime[7]
latDir = 30         # char latDir
longDir = 31        # char longDir
chTrueCourse = 32   # char chTrueCourse[4]
chGrdSpeed = 36     # char chGrdSpeed[7]
chHeightAMSL = 43   # char chHeightAMSL[8]
SIZEOF_GPSCHARS = 51
_MEMBER_NAMES = {chHeightAMSL: "c_chars.chHeightAMSL", chTrueCourse: "c_chars.chTrueCourse",
                 chGrdSpeed: "c_chars.chGrdSpeed"}

COMMA = b","[0]
# Floating literals of the listing that binary32 cannot hold exactly, rounded once.
# (Literals such as 0.5, 60.0, 180.0 and 6378137.0 are exact and written as they are.)
LIT_02 = L(".02")
LIT_3_3 = L("3.3")
LIT_0_01 = L("0.01")
LIT_298_257223563 = L("298.257223563")
LIT_3_1415 = L("3.1415")


@dataclass(frozen=True)
class Finding:
    """Undefined behaviour the firmware ran into.

    Attributes
    ----------
    kind : str
        ``out-of-bounds-write``, ``out-of-bounds-read``, ``nan-to-int``,
        ``float-to-int-range``, ``zero-division``, ``int-overflow`` or ``endless-loop``.
    function : str
        C function in which it happened.
    variable : str
        The C lvalue or expression involved, e.g. ``GGAsentence[68]``.
    value : str
        The value written, read or converted (and a repeat count, if any).
    """

    kind: str
    function: str
    variable: str
    value: str

    def __str__(self) -> str:
        return f"{self.kind} in {self.function}: {self.variable} = {self.value}"


class Hang(Exception):
    """The firmware entered a loop that can never end (the board is stuck in it)."""


# ---- struct types ---------------------------------------------------------------------
class gpsData:
    __slots__ = ("latitudeDeg", "longitudeDeg", "latitudeMin", "longitudeMin", "latitude",
                 "longitude", "trueCourse", "grdSpeed", "heightAMSL", "gpsTime")

    def __init__(self) -> None:
        self.latitudeDeg = 0        # int
        self.longitudeDeg = 0       # int
        self.latitudeMin = 0.0
        self.longitudeMin = 0.0
        self.latitude = 0.0
        self.longitude = 0.0
        self.trueCourse = 0.0
        self.grdSpeed = 0.0
        self.heightAMSL = 0.0
        self.gpsTime = 0            # unsigned long int


class geodecticCoord:
    __slots__ = ("altitude", "lambda_", "phi")

    def __init__(self) -> None:
        self.altitude = 0.0  # meters
        self.lambda_ = 0.0   # RADIANS !!!
        self.phi = 0.0       # RADIANS!!!


class ECEFr:
    __slots__ = ("Norm", "x", "y", "z")

    def __init__(self) -> None:
        self.Norm = 0.0
        self.x = 0.0
        self.y = 0.0
        self.z = 0.0


class enu:
    __slots__ = ("e", "n", "u")

    def __init__(self) -> None:
        self.e = 0.0
        self.n = 0.0
        self.u = 0.0


class attCommand:
    __slots__ = ("pitch", "roll")

    def __init__(self) -> None:
        self.pitch = 0.0
        self.roll = 0.0


class northEastWaypoint:
    __slots__ = ("north", "east")

    def __init__(self) -> None:
        self.north = 0.0
        self.east = 0.0


_ZERO_WAYPOINT = northEastWaypoint()


class Firmware:
    """Globals and functions of the listing, on the peripherals of one board.

    Parameters
    ----------
    build : FirmwareBuild
        Constants of this build (origin, waypoints, gains, framing, ...).
    mcu : object
        Peripherals with attributes ``SFR, P1, P3, P5, P6, U0, U1, ADC, TA``.
    events : list
        Shared observable-event list; findings are appended as ``("FINDING", Finding)``.
    """

    def __init__(self, build: FirmwareBuild, mcu, events: list) -> None:
        self.build = build
        self.SFR, self.P1, self.P3, self.P5, self.P6 = mcu.SFR, mcu.P1, mcu.P3, mcu.P5, mcu.P6
        self.U0, self.U1, self.ADC, self.TA = mcu.U0, mcu.U1, mcu.ADC, mcu.TA
        self._events = events
        self._repeats: dict = {}
        # Literals of this build, rounded once to binary32 as the compiler does.
        self._kProll = L(build.kProll)
        self._kPpitch = L(build.kPpitch)
        self._kIpitch = L(build.kIpitch)
        self._switch = L(build.switch_threshold)
        self._Vmax = L(build.Vmax)
        self._Voffset = L(build.Voffset)
        self._lat0 = L(build.origin_lat_deg)
        self._lon0 = L(build.origin_lon_deg)
        self._waypoints = [(L(n), L(e)) for n, e in build.waypoints]
        self._output_init = build.output_initialiser()
        self.zero_statics()

    # ---- undefined behaviour -----------------------------------------------------------
    def _finding(self, kind: str, function: str, name: str, variable, value) -> None:
        """Record a finding; within one firmware entry a repeat only bumps a count."""
        key = (kind, function, name)
        seen = self._repeats.get(key)
        if seen is not None:
            seen[1] += 1
            return
        finding = Finding(kind, function, str(variable), str(value))
        self._repeats[key] = [len(self._events), 1, finding]
        self._events.append(("FINDING", finding))

    def end_entry(self) -> None:
        """Close one firmware entry (ISR or main pass): add repeat counts to its findings."""
        if not self._repeats:
            return
        for pos, count, finding in self._repeats.values():
            if count > 1 and pos < len(self._events) and self._events[pos][1] is finding:
                self._events[pos] = ("FINDING", Finding(
                    finding.kind, finding.function, finding.variable,
                    f"{finding.value} (x{count} in this call)"))
        self._repeats.clear()

    # Every index C does not check goes through _at / _put, and every int "+" through
    # _add: the bounds are the array's own length, the result C's 16-bit int.
    def _at(self, arr, name: str, idx: int, function: str, outside=0):
        """``name[idx]`` read from ``arr``; outside ``arr`` it reads ``outside`` (0)."""
        if 0 <= idx < len(arr):
            return arr[idx]
        self._finding("out-of-bounds-read", function, name, f"{name}[{idx}]", 0)
        return outside

    def _put(self, arr, name: str, idx: int, value: int, function: str, base: int = 0) -> None:
        """``name[idx] = value`` into ``arr[base + idx]``; outside ``arr`` it is dropped.

        ``base`` is a struct member's offset in its record (``c_chars``), so an index past
        the member writes the next member, as on the target.
        """
        k = base + idx
        if 0 <= k < len(arr):
            arr[k] = value
        else:
            shown = f"0x{value:02x}" if isinstance(arr, bytearray) else value
            self._finding("out-of-bounds-write", function, name, f"{name}[{idx}]", shown)

    def _add(self, a: int, b: int, function: str, expr: str) -> int:
        """C ``a + b`` on 16-bit ``int``: a signed overflow wraps, and is reported."""
        n = a + b
        if -0x8000 <= n <= 0x7FFF:
            return n
        wrapped = int16(n)
        self._finding("int-overflow", function, expr, expr, f"{a} + {b} (wraps to {wrapped})")
        return wrapped

    def _to_int(self, x: float, function: str, variable: str) -> int:
        """C float -> int; NaN and out-of-range values give the documented result."""
        value, problem = float_to_int16(x)
        if problem is not None:
            self._finding(problem, function, variable, variable, f"{x!r} (converted to {value})")
        return value

    def _div(self, a: float, b: float, function: str, variable: str) -> float:
        """Binary32 ``a / b`` where the divisor may be 0."""
        if b == 0.0:
            self._finding("zero-division", function, variable, variable, f"{a!r}/{b!r}")
        return fdiv(a, b)

    # ---- globals -------------------------------------------------------------------------
    def zero_statics(self) -> None:
        """The C start-up: statics zeroed, initialisers applied (before ``main``)."""
        self.numWypts = 0                       # int
        self.q = 0                              # unsigned int
        self.i = 0                              # int
        self.c = 0                              # char
        self.firstRun = 0                       # int
        self.output = bytearray(self._output_init)   # char output[98]
        self.chPitchDeg = bytearray(SIZECHARS)  # char chPitchDeg[SIZECHARS]
        self.chRollDeg = bytearray(SIZECHARS)   # char chRollDeg[SIZECHARS]
        self.GPSreceive = 0                     # int
        self.sentenceType = bytearray(5)        # char sentenceType[5]
        self.check = b"F"[0]                    # char check = 'F'
        self.GGAsentence = bytearray(68)        # char GGAsentence[68]
        self.VTGsentence = bytearray(68)        # char VTGsentence[68]
        self.count = 0                          # int count = 0
        self.it = 0                             # int
        self.rollADC = 15678                    # int rollADC=15678
        self.pitchADC = 333                     # int pitchADC=333
        self.zAxisADC = 1                       # int zAxisADC=1
        self.pressureAlt = 0                    # int
        self.s = bytearray(5)                   # char s[5]
        self.jk = 0                             # int jk=0
        self.analogReady = 0                    # int
        self.calibrationZaxis = 0               # int
        self.calibrationZarray = [0] * 5        # int calibrationZarray[5]
        self.airspeedTest = bytearray(b"12.345\0")  # static char airspeedTest[]={"12.345"}
        self.c_chars = bytearray(SIZEOF_GPSCHARS)   # struct gpsChars c_chars
        self.current = gpsData()
        self.NEwaypoint = [northEastWaypoint() for _ in range(15)]
        self.currWpt = 0                        # int currWpt=0
        self.geodecOrigin = geodecticCoord()
        self.geodecCurrent = geodecticCoord()
        self.toFMA = attCommand()
        self.originECEFr = ECEFr()
        self.currentECEFr = ECEFr()
        self.localENU = enu()
        self.PI = LIT_3_1415                   # float PI=3.1415
        self.altErrorIntegral = 0.0
        self.lastAltError = 0.0
        self.altError = 0.0

    # ---- void main(void): initialisation ---------------------------------------------
    def main(self) -> None:
        """``main`` up to ``while(1)``; the loop body is :meth:`main_loop_pass`."""
        self.SFR.WDTCTL = WDTPW + WDTHOLD  # Stop watchdog
        # volatile unsigned int i;  (a local that shadows the global i)
        self.geodecOrigin.altitude = 0.0
        self.geodecOrigin.lambda_ = F(F(self._lat0 * self.PI) / 180.0)  # Hardcode
        self.geodecOrigin.phi = F(F(self._lon0 * self.PI) / 180.0)  # Hardcode
        self.initWaypoints()
        self.geodecOrigin2originECEFr()
        self.firstRun = 1  # enable first run boolean
        self.GPSreceive = 0
        self.analogReady = 0
        self.P1.P1OUT = 0x03  # P1.0 setup for LED output,
        self.P1.P1DIR |= 0x03  # Enable P1.0, P1.1 high
        self.P1.P1OUT = 0x01  # Drop P1.1 low for slave reset
        # for (i = 0xAFF; i > 0; i--);  (local i: a delay only)
        self.P1.P1OUT = 0x03  # Raise P1.1 back high to enable slave
        self.configUART()  # Setup UART for debugging purposes
        self.configADCwithTimerA()
        self.SFR.GIE = 1  # _EINT();
        self.SFR.IE1 |= URXIE0  # enable GPS receiving
        self.configSPI1()

    def main_loop_pass(self) -> None:
        """One pass of the body of ``while(1)`` in ``main``."""
        if self.GPSreceive == 1:
            self.sendOutput2Ground()  # TransmitGPS sentence
            self.GPSreceive = 0  # reset boolean

    # ---- #pragma vector=UART0RX_VECTOR ---------------------------------------------------
    def usart0_rx(self) -> None:
        """UART Rx interrupt (GPS): one byte in RXBUF0."""
        RXBUF0 = self.U0.RXBUF0
        if RXBUF0 == b"$"[0]:
            self.check = b"T"[0]
            self.count = 0
            self.it = 0
        elif self.check == b"T"[0]:
            sentenceType = self.sentenceType
            if self.it < 5:  # Finish filling in sentenceType
                self._put(sentenceType, "sentenceType", self.it, RXBUF0, "usart0_rx")
                self.it = self._add(self.it, 1, "usart0_rx", "it+1")
            elif (sentenceType[2] == b"G"[0]) | (sentenceType[3] == b"G"[0]) | (sentenceType[4] == b"A"[0]):
                # GGAsentence[5+count++] = RXBUF0;
                count = self.count
                index = self._add(5, count, "usart0_rx", "5+count")
                self.count = self._add(count, 1, "usart0_rx", "count++")
                self._put(self.GGAsentence, "GGAsentence", index, RXBUF0, "usart0_rx")
                if RXBUF0 == b"*"[0]:
                    self.check = b"F"[0]
                    # _BIS_SR(LPM3_EXIT);  (the CPU never sleeps: main polls)
            elif (sentenceType[2] == b"V"[0]) | (sentenceType[3] == b"T"[0]) | (sentenceType[4] == b"G"[0]):
                # VTGsentence[5+count++] = RXBUF0;
                count = self.count
                index = self._add(5, count, "usart0_rx", "5+count")
                self.count = self._add(count, 1, "usart0_rx", "count++")
                self._put(self.VTGsentence, "VTGsentence", index, RXBUF0, "usart0_rx")
                if RXBUF0 == b"*"[0]:
                    self.it = 0
                    self.P1.P1OUT = 0x00  # Turn LED on
                    self.parseGPS()
                    self.constructOutput()
                    self.addADCtoOutput()
                    self.controller()
                    self.GPSreceive = 1
                    self.P1.P1OUT = 0x01  # Turn LED off

    def usart0_rx_stored(self, data: bytes, start: int) -> int:
        """:meth:`usart0_rx` once for each byte of ``data`` from ``start`` on, as far as
        the interrupt only stores or ignores them; returns the end of the bytes taken
        (``start``: the next byte needs the interrupt itself).

        Not part of the listing: a shortcut with the same result. The stretch ends before
        the next ``$`` or ``*`` (the bytes that change ``check``, ``it`` or run the
        parser); with ``check`` other than ``'T'`` its bytes are ignored; with
        ``sentenceType`` still filling (``it < 5``) none is taken; otherwise they go to
        ``GGAsentence[5+count++]`` or ``VTGsentence[5+count++]`` as far as that index is
        inside the array (no ``out-of-bounds-write``, no ``int-overflow``: an index past
        the end, or a negative one, is left to the interrupt). RXBUF0 ends holding the
        last byte taken. An ISR that replaces this one for ``*`` only (the override
        build's) takes the same bytes.
        """
        end = len(data)
        for special in (b"$"[0], b"*"[0]):
            k = data.find(special, start, end)
            if k >= 0:
                end = k
        if end == start:
            return start
        if self.check == b"T"[0]:
            if self.it < 5:
                return start
            sentenceType = self.sentenceType
            if (sentenceType[2] == b"G"[0]) | (sentenceType[3] == b"G"[0]) | (sentenceType[4] == b"A"[0]):
                buf = self.GGAsentence
            elif (sentenceType[2] == b"V"[0]) | (sentenceType[3] == b"T"[0]) | (sentenceType[4] == b"G"[0]):
                buf = self.VTGsentence
            else:
                buf = None
            if buf is not None:
                index = 5 + self.count
                end = min(end, start + len(buf) - index)
                if index < 0 or end <= start:
                    return start
                buf[index:index + end - start] = data[start:end]
                self.count += end - start
        self.U0.RXBUF0 = data[end - 1]
        return end

    def addADCtoOutput(self) -> None:
        output, s = self.output, self.s
        # char o;  (loops 0..4: the same with a signed or unsigned char)
        self.itoa(self.rollADC, s)
        for o in range(5):
            output[55 - o] = s[o]
        self.itoa(self.pitchADC, s)
        for o in range(5):
            output[61 - o] = s[o]
        self.itoa(self.zAxisADC, s)
        for o in range(5):
            output[67 - o] = s[o]
        self.itoa(self.pressureAlt, s)
        for o in range(5):
            output[94 - o] = s[o]

    def configUART(self) -> None:
        U0, SFR = self.U0, self.SFR
        U0.UCTL0 |= SWRST
        self.P3.P3SEL |= 0x30  # = USART0 TXD/RXD
        SFR.ME1 |= URXE0 + UTXE0  # Enable USART1 RXD/TXD
        U0.UCTL0 |= CHAR  # 8-bit character
        U0.UTCTL0 |= SSEL0  # UCLK = ACLK
        U0.UBR00 = 0x03  # 32k/9600 - 3.41
        U0.UBR10 = 0x00
        U0.UMCTL0 = 0x4A  # Modulation
        U0.UCTL0 &= ~SWRST  # Set

    def resetSlave(self) -> None:
        self.P1.P1OUT &= ~0x02
        # for (i = 0xFF; i > 0; i--);
        self.P1.P1OUT |= 0x02

    def constructOutput(self) -> None:
        output, c_chars = self.output, self.c_chars
        # Construct Output for GPS data TX to Grd Station
        for o in range(2):
            output[o + 2] = c_chars[chLatDeg + o]
        for o in range(7):
            output[o + 5] = c_chars[chLatMin + o]
        for o in range(3):
            output[o + 13] = c_chars[chLongDeg + o]
        for o in range(7):
            output[17 + o] = c_chars[chLongMin + o]
        for o in range(7):
            output[25 + o] = c_chars[chHeightAMSL + o]
        for o in range(6):
            output[33 + o] = self.airspeedTest[o]
        for o in range(3):
            output[40 + o] = c_chars[chTrueCourse + o]
        for o in range(6):
            output[44 + o] = c_chars[chGrdSpeed + o]
        for o in range(6):
            output[69 + o] = c_chars[chTime + o]

    # The two kinds of loop of parseGPS over a sentence buffer, in the listing's order below.
    # With no ',' in the buffer (reads outside it give 0) such a loop can never end.
    def _skip(self, arr: bytearray, name: str, i: int, ch1: int) -> tuple[int, int]:
        """``while (ch1!=',') { ch1 = arr[i++]; }`` with the global int i; -> (ch1, i)."""
        if ch1 != COMMA and COMMA not in arr:
            raise Hang(name)
        while ch1 != COMMA:
            ch1 = self._at(arr, name, i, "parseGPS")
            i = self._add(i, 1, "parseGPS", "i++")
        return ch1, i

    def _collect(self, arr: bytearray, name: str, i: int, ch1: int, member: int | None) -> tuple[int, int, int]:
        """``j=0``-based ``while(ch1!=',') { member[j] = ch1; ch1=arr[i++]; j = j+1; }``.

        ``member`` is the member's offset in ``c_chars``; None: the loop without the store
        (knots). Returns (ch1, i, j).
        """
        if ch1 != COMMA and COMMA not in arr:
            raise Hang(name)
        c_chars = self.c_chars
        member_name = "" if member is None else _MEMBER_NAMES[member]
        j = 0
        while ch1 != COMMA:
            if member is not None:
                self._put(c_chars, member_name, j, ch1, "parseGPS", base=member)
            ch1 = self._at(arr, name, i, "parseGPS")
            i = self._add(i, 1, "parseGPS", "i++")
            j = self._add(j, 1, "parseGPS", "j+1")
        return ch1, i, j

    def parseGPS(self) -> None:
        GGAsentence, VTGsentence, c_chars, current = self.GGAsentence, self.VTGsentence, self.c_chars, self.current
        # int j; char ch1;  (i is the global int i)
        for i in range(3):
            c_chars[chLatDeg + i] = GGAsentence[13 + i]
        for i in range(4):
            c_chars[chLongDeg + i] = GGAsentence[25 + i]
        for i in range(8):
            c_chars[chLongMin + i] = GGAsentence[28 + i]
            c_chars[chLatMin + i] = GGAsentence[15 + i]
        for i in range(6):
            c_chars[chTime + i] = GGAsentence[6 + i]
        i = 43  # Beginning of dilution of precision
        ch1 = self._at(GGAsentence, "GGAsentence", i, "parseGPS")
        ch1, i = self._skip(GGAsentence, "GGAsentence", i, ch1)  # Go through Dilution of Precision
        ch1 = self._at(GGAsentence, "GGAsentence", i, "parseGPS")
        i = self._add(i, 1, "parseGPS", "i++")
        # j=0; while(ch1!=',') { c_chars.chHeightAMSL[j] = ch1; ch1=GGAsentence[i++]; j = j+1; }
        ch1, i, j = self._collect(GGAsentence, "GGAsentence", i, ch1, chHeightAMSL)  # Collect True Course
        ch1 = self._at(VTGsentence, "VTGsentence", i, "parseGPS")  # Skip Comma
        i = self._add(i, 1, "parseGPS", "i++")
        i = 0
        j = 0
        ch1 = self._at(VTGsentence, "VTGsentence", i, "parseGPS")
        ch1, i = self._skip(VTGsentence, "VTGsentence", i, ch1)  # Go through $GPVTG
        ch1 = self._at(VTGsentence, "VTGsentence", i, "parseGPS")  # Skip Comma
        i = self._add(i, 1, "parseGPS", "i++")
        ch1, i, j = self._collect(VTGsentence, "VTGsentence", i, ch1, chTrueCourse)  # Collect True Course
        ch1 = self._at(VTGsentence, "VTGsentence", i, "parseGPS")  # Skip Comma
        i = self._add(i, 1, "parseGPS", "i++")
        ch1, i = self._skip(VTGsentence, "VTGsentence", i, ch1)  # Go through T
        ch1 = self._at(VTGsentence, "VTGsentence", i, "parseGPS")  # Skip Comma
        i = self._add(i, 1, "parseGPS", "i++")
        ch1, i = self._skip(VTGsentence, "VTGsentence", i, ch1)  # Collect Magnetic Heading
        ch1 = self._at(VTGsentence, "VTGsentence", i, "parseGPS")  # Skip Comma
        i = self._add(i, 1, "parseGPS", "i++")
        ch1, i = self._skip(VTGsentence, "VTGsentence", i, ch1)  # Go through M
        ch1 = self._at(VTGsentence, "VTGsentence", i, "parseGPS")  # Skip Comma
        i = self._add(i, 1, "parseGPS", "i++")
        ch1, i, j = self._collect(VTGsentence, "VTGsentence", i, ch1, None)  # Collect groundspeed (knots)
        ch1 = self._at(VTGsentence, "VTGsentence", i, "parseGPS")  # Skip Comma
        i = self._add(i, 1, "parseGPS", "i++")
        ch1, i = self._skip(VTGsentence, "VTGsentence", i, ch1)  # Go through N
        ch1 = self._at(VTGsentence, "VTGsentence", i, "parseGPS")  # Skip Comma
        i = self._add(i, 1, "parseGPS", "i++")
        ch1, i, j = self._collect(VTGsentence, "VTGsentence", i, ch1, chGrdSpeed)  # Collect groundspeed (km/h)
        self.i = i
        # Add \0 char to signal end of string
        c_chars[chLatDeg + 2] = 0
        c_chars[chLongDeg + 3] = 0
        c_chars[chLatMin + 7] = 0
        c_chars[chLongMin + 7] = 0
        c_chars[chTime + 6] = 0
        c_chars[chTrueCourse + 3] = 0
        c_chars[chGrdSpeed + 6] = 0
        c_chars[chHeightAMSL + 7] = 0
        current.latitudeDeg = atoi(c_chars, chLatDeg)
        current.longitudeDeg = atoi(c_chars, chLongDeg)
        current.latitudeMin = atof(c_chars, chLatMin)
        current.longitudeMin = atof(c_chars, chLongMin)
        current.gpsTime = atol(c_chars, chTime) & 0xFFFFFFFF  # unsigned long
        current.trueCourse = atof(c_chars, chTrueCourse)
        current.grdSpeed = atof(c_chars, chGrdSpeed)
        current.heightAMSL = atof(c_chars, chHeightAMSL)
        current.latitude = F(current.latitudeDeg + F(current.latitudeMin / 60.0))
        current.longitude = F(current.longitudeDeg + F(current.longitudeMin / 60.0))
        # geodecCurrent.altitude = current.altitude;
        self.geodecCurrent.lambda_ = self.deg2rad(current.latitude)
        self.geodecCurrent.phi = self.deg2rad(current.longitude)

    def sendOutput2Ground(self) -> None:
        output, U0 = self.output, self.U0
        # int outCounter=0; while (outCounter<sizeof output) { ...; outCounter=outCounter+1; }
        for outCounter in range(len(output)):
            # while (!(IFG1 & UTXIFG0));
            # for (i = 2; i > 0; i--);  Short Delay, on the global i
            self.i = 0
            U0.TXBUF0 = output[outCounter]

    def deg2rad(self, degrees: float) -> float:
        # In Progress...
        # Will convert deg to radians
        radians = F(F(degrees * self.PI) / 180)
        return radians

    def rad2deg(self, radians: float) -> float:
        return F(F(radians * 180) / self.PI)

    def itoa(self, n: int, st: bytearray) -> None:
        # Convert int to string for Tx; n is an unsigned int parameter
        n = uint16(n)
        self.clearStr(st)
        i = 0
        while True:  # generate digits in reverse order
            self._put(st, "s", i, n % 10 + b"0"[0], "itoa")  # get next digit (st[i++])
            i = self._add(i, 1, "itoa", "i++")
            n //= 10
            if not n > 0:  # delete it
                break

    def clearStr(self, st: bytearray) -> None:
        for i in range(5):
            st[i] = b" "[0]

    def convertFloat2String(self, value: float, s: bytearray) -> None:
        # Convert float to string: result = snprintf(s, SIZECHARS, "%f", value);
        text = snprintf_f(value, SIZECHARS)
        s[: len(text)] = text

    # ---- #pragma vector=ADC12_VECTOR -----------------------------------------------------
    def ADC12ISR(self) -> None:
        ADC = self.ADC
        # ADC Interrupt Service Routine
        if self.firstRun == 1:
            calibrationZarray = self.calibrationZarray
            self._put(calibrationZarray, "calibrationZarray", self.jk, int16(ADC.ADC12MEM3), "ADC12ISR")
            self.jk = self._add(self.jk, 1, "ADC12ISR", "jk+1")
            if self.jk == 4:
                # (calibrationZarray[0]+calibrationZarray[1]+calibrationZarray[2]+calibrationZarray[3])/4
                total = calibrationZarray[0]
                for k in (1, 2, 3):
                    total = self._add(total, calibrationZarray[k], "ADC12ISR",
                                      "calibrationZarray[0]+...+calibrationZarray[3]")
                self.calibrationZaxis = cdiv(total, 4)
                s = self.s
                self.itoa(self.calibrationZaxis, s)
                U0 = self.U0
                # Tx Cal. packet to Ground (each byte after while (!(IFG1 & UTXIFG0));)
                U0.TXBUF0 = b"C"[0]
                U0.TXBUF0 = b","[0]
                U0.TXBUF0 = s[4]
                U0.TXBUF0 = s[3]
                U0.TXBUF0 = s[2]
                U0.TXBUF0 = s[1]
                U0.TXBUF0 = s[0]
                U0.TXBUF0 = b"*"[0]
                U0.TXBUF0 = b"\r"[0]
                U0.TXBUF0 = b"\n"[0]
                self.jk = 0  # reset counter
                self.firstRun = 0  # disable calibration run
            ADC.ADC12CTL0 &= ~ENC  # Toggle ENC bit to allow for next
            ADC.ADC12CTL0 |= ENC  # sample (see Users Manual)
        else:
            self.pressureAlt = int16(ADC.ADC12MEM0)
            self.rollADC = int16(ADC.ADC12MEM1)
            self.pitchADC = int16(ADC.ADC12MEM2)
            self.zAxisADC = int16(ADC.ADC12MEM3)
            self.jk = self._add(self.jk, 1, "ADC12ISR", "jk+1")
            if self.jk == 10:
                # P1OUT^=0x01; // For debugging, to check frequency
                self.jk = 0
            ADC.ADC12CTL0 &= ~ENC  # Toggle ENC bit to allow for next
            ADC.ADC12CTL0 |= ENC  # sample (see Users Manual)

    def configADCwithTimerA(self) -> None:
        ADC, TA = self.ADC, self.TA
        self.P6.P6SEL |= 0xF
        ADC.ADC12CTL1 = SHS_1 + SHP + CONSEQ_1  # TA trig., single seq. conv.
        ADC.ADC12MCTL0 = SREF_1 + INCH_0  # Channel A0, Vref+
        ADC.ADC12MCTL1 = INCH_1  # Channel A1, 3.3V pos. ref
        ADC.ADC12MCTL2 = INCH_2  # Channel A2, 3.3V pos. ref
        ADC.ADC12MCTL3 = INCH_3 + EOS  # Channel A3, 3.3V pos. ref, end sequence
        ADC.ADC12IE = 0x08  # Enable ADC12IFG.3
        ADC.ADC12CTL0 = SHT0_8 + REF2_5V + REFON + ADC12ON + MSC + ENC  # Config ADC12
        TA.TACCTL1 = OUTMOD_4  # Toggle on EQU1 (TAR = 0)
        TA.TACCR0 = 1638  # 1/2 of sampling rate (in ACLK ticks)
        TA.TACTL = TASSEL_1 + MC_1  # ACLK, up-mode

    def controller(self) -> None:
        build, current, toFMA = self.build, self.current, self.toFMA
        kProll = self._kProll            # float kProll = 3*0.5;
        kPpitch = self._kPpitch          # float kPpitch = 0.025;//0.005;
        kIpitch = self._kIpitch          # float kIpitch = 0.003;
        maxBank = build.maxBank          # int maxBank = 45;
        maxPitch = build.maxPitch        # int maxPitch = 10;
        self.geodecCurrent2currentECEFr()
        self.currentECEFr2localENU()
        h_d = build.h_d                  # int h_d = 992;
        current.trueCourse = self.deg2rad(current.trueCourse)
        chi_d = self.vectorField()
        headingError = F(chi_d - current.trueCourse)
        PI = self.PI
        if headingError < -PI:
            headingError = F(headingError + F(2 * PI))
        elif headingError > PI:
            headingError = F(headingError - F(2 * PI))
        self.altError = F(h_d - current.heightAMSL)
        self.altErrorIntegral = F(self.altErrorIntegral + self.lastAltError)
        self.altErrorIntegral = F(self.altErrorIntegral + F(F(self.altError - self.lastAltError) * 0.5))
        # Save last value in global lastAltError
        # for next integral approximation
        self.lastAltError = self.altError
        toFMA.roll = F(kProll * headingError)  # Radians
        toFMA.pitch = F(F(kPpitch * self.altError) + F(kIpitch * self.altErrorIntegral))  # Radians
        toFMA.roll = self.saturate(toFMA.roll, self.deg2rad(maxBank))
        toFMA.pitch = self.saturate(toFMA.pitch, self.deg2rad(maxPitch))
        self.actuateBank(toFMA.roll)
        self.actuatePitch(toFMA.pitch)
        self.convertFloat2String(self.rad2deg(toFMA.pitch), self.chPitchDeg)
        self.convertFloat2String(self.rad2deg(toFMA.roll), self.chRollDeg)
        self.addCommandstoOutput()

    def saturate(self, num: float, max: float) -> float:  # noqa: A002 - the C name
        if num > max:
            num = max
        elif num < -max:
            num = -max
        return num

    def addCommandstoOutput(self) -> None:
        output = self.output
        for o in range(6):
            output[76 + o] = self.chPitchDeg[o]
        for o in range(6):
            output[83 + o] = self.chRollDeg[o]

    def configSPI1(self) -> None:
        U1, P5 = self.U1, self.P5
        P5.P5SEL |= 0x0E  # P5.1,2,3 SPI option select
        P5.P5OUT |= 0xF0
        P5.P5DIR |= 0xF0  # Hook pin 5.4 to SSelect
        U1.U1CTL = CHAR + SYNC + MM + SWRST  # 8-bit, SPI, Master
        U1.U1TCTL = CKPL + SSEL1 + STC  # Polarity, SMCLK, 3-wire
        U1.U1BR0 = 0x02  # SPICLK = SMCLK/2
        U1.U1BR1 = 0x00
        U1.U1MCTL = 0x00
        self.SFR.ME2 |= USPIE1  # Module enable
        U1.U1CTL &= ~SWRST  # SPI enable

    def voltageOut(self, q: float, channel: int) -> None:
        P5, U1 = self.P5, self.U1
        # Acutate DAC for voltage out
        P5.P5OUT = ~0x00
        if channel == 4:
            P5.P5OUT = ~0x10
        elif channel == 5:
            P5.P5OUT = ~0x20
        elif channel == 6:
            P5.P5OUT = ~0x40
        elif channel == 7:
            P5.P5OUT = ~0x80
        q = F(q + LIT_02)  # q=q+.02;
        vOut = self._to_int(F(F(q / LIT_3_3) * 4095), "voltageOut", "vOut")
        MSBout = vOut >> 8
        U1.TXBUF1 = MSBout
        # BUF1 = 0xFFF-(MSBout<<8);
        self.delay(8)
        U1.TXBUF1 = vOut
        self.delay(4)
        P5.P5OUT = ~0x00

    def delay(self, q: int) -> None:
        # for (q = 3; q > 0; q--);  (ignores its argument; no observable effect)
        pass

    def actuatePitch(self, pitch: float) -> None:
        # Pitch: Positive-4, Negative - 6
        Vmax = self._Vmax                # float Vmax=3.0;
        Voffset = self._Voffset          # float Voffset = 1.65;
        VDAC = F(F(Vmax - Voffset) * c_sin(pitch))
        if VDAC < 0:
            self.voltageOut(0, 4)
            self.voltageOut(-VDAC, 6)
        else:
            self.voltageOut(0, 6)
            self.voltageOut(VDAC, 4)

    def actuateBank(self, bank: float) -> None:
        Vmax = self._Vmax
        Voffset = self._Voffset
        # Bank: Positive-5, Negative - 7
        VDAC = F(F(Vmax - Voffset) * c_sin(bank))
        if VDAC < 0:
            self.voltageOut(0, 5)
            self.voltageOut(-VDAC, 7)
        else:
            self.voltageOut(0, 7)
            self.voltageOut(VDAC, 5)

    def geodecCurrent2currentECEFr(self) -> None:
        g, h, r = self.geodecCurrent, self.current.heightAMSL, self.currentECEFr
        a = 6378137.0  # earth semimajor axis in meters
        f = F(1 / LIT_298_257223563)  # reciprocal flattening
        e2 = F(F(2 * f) - F(f * f))  # eccentricity squared
        chi = c_sqrt(F(1 - F(F(e2 * c_sin(g.lambda_)) * c_sin(g.lambda_))))
        r.x = F(F(F(self._div(a, chi, "geodecCurrent2currentECEFr", "a/chi") + h) * c_cos(g.lambda_)) * c_cos(-g.phi))
        r.y = F(F(F(self._div(a, chi, "geodecCurrent2currentECEFr", "a/chi") + h) * c_cos(g.lambda_)) * c_sin(-g.phi))
        r.z = F(F(self._div(F(a * F(1 - e2)), chi, "geodecCurrent2currentECEFr", "a*(1-e2)/chi") + h) * c_sin(g.lambda_))

    def currentECEFr2localENU(self) -> None:
        o, c, out = self.originECEFr, self.currentECEFr, self.localENU
        phiP = c_atan2(o.z, c_sqrt(F(F(o.x * o.x) + F(o.y * o.y))))
        lambda_ = c_atan2(o.y, o.x)
        out.e = F(F(-c_sin(lambda_) * F(c.x - o.x)) + F(c_cos(lambda_) * F(c.y - o.y)))
        out.n = F(F(F(F(-c_sin(phiP) * c_cos(lambda_)) * F(c.x - o.x))
                    - F(F(c_sin(phiP) * c_sin(lambda_)) * F(c.y - o.y)))
                  + F(c_cos(phiP) * F(c.z - o.z)))
        out.u = F(F(F(F(c_cos(phiP) * c_cos(lambda_)) * F(c.x - o.x))
                    + F(F(c_cos(phiP) * c_sin(lambda_)) * F(c.y - o.y)))
                  + F(c_sin(phiP) * F(c.z - o.z)))

    def geodecOrigin2originECEFr(self) -> None:
        g, h, r = self.geodecOrigin, self.geodecOrigin.altitude, self.originECEFr
        a = 6378137.0  # earth semimajor axis in meters
        f = F(1 / LIT_298_257223563)  # reciprocal flattening
        e2 = F(F(2 * f) - F(f * f))  # eccentricity squared
        chi = c_sqrt(F(1 - F(F(e2 * c_sin(g.lambda_)) * c_sin(g.lambda_))))
        r.x = F(F(F(self._div(a, chi, "geodecOrigin2originECEFr", "a/chi") + h) * c_cos(g.lambda_)) * c_cos(-g.phi))
        r.y = F(F(F(self._div(a, chi, "geodecOrigin2originECEFr", "a/chi") + h) * c_cos(g.lambda_)) * c_sin(-g.phi))
        r.z = F(F(self._div(F(a * F(1 - e2)), chi, "geodecOrigin2originECEFr", "a*(1-e2)/chi") + h) * c_sin(g.lambda_))

    def vectorField(self) -> float:
        # Path Following Subroutine
        n, e, PI = self.localENU.n, self.localENU.e, self.PI
        tau = self.build.tau                              # int tau = 20;
        xe = F(F(self.build.xe_deg * PI) / 180)           # float xe = 45*PI/180;
        kp = self.build.kp                                # int kp = 5;
        NEwaypoint = self.NEwaypoint
        w1x = self._at(NEwaypoint, "NEwaypoint", self.currWpt, "vectorField", outside=_ZERO_WAYPOINT).north
        w1y = self._at(NEwaypoint, "NEwaypoint", self.currWpt, "vectorField", outside=_ZERO_WAYPOINT).east
        w2x = self._at(NEwaypoint, "NEwaypoint", self._add(self.currWpt, 1, "vectorField", "currWpt+1"),
                       "vectorField", outside=_ZERO_WAYPOINT).north
        w2y = self._at(NEwaypoint, "NEwaypoint", self._add(self.currWpt, 1, "vectorField", "currWpt+1"),
                       "vectorField", outside=_ZERO_WAYPOINT).east
        # Check to see if waypoint passed
        sprime = self._div(F(F(F(n - w1x) * F(w2x - w1x)) + F(F(e - w1y) * F(w2y - w1y))),
                           F(F(F(w2x - w1x) * F(w2x - w1x)) + F(F(w2y - w1y) * F(w2y - w1y))),
                           "vectorField", "sprime")
        if sprime > self._switch:
            # while(sprime>1.0) { ... }  (commented out: one switch per fix)
            self.currWpt = self._add(self.currWpt, 1, "vectorField", "currWpt+1")
            w1x = self._at(NEwaypoint, "NEwaypoint", self.currWpt, "vectorField", outside=_ZERO_WAYPOINT).north
            w1y = self._at(NEwaypoint, "NEwaypoint", self.currWpt, "vectorField", outside=_ZERO_WAYPOINT).east
            w2x = self._at(NEwaypoint, "NEwaypoint", self._add(self.currWpt, 1, "vectorField", "currWpt+1"),
                           "vectorField", outside=_ZERO_WAYPOINT).north
            w2y = self._at(NEwaypoint, "NEwaypoint", self._add(self.currWpt, 1, "vectorField", "currWpt+1"),
                           "vectorField", outside=_ZERO_WAYPOINT).east
            sprime = self._div(F(F(F(n - w1x) * F(w2x - w1x)) + F(F(e - w1y) * F(w2y - w1y))),
                               F(F(F(w2x - w1x) * F(w2x - w1x)) + F(F(w2y - w1y) * F(w2y - w1y))),
                               "vectorField", "sprime")
        xf = c_atan2(F(w2y - w1y), F(w2x - w1x))
        dn = F(F(n - F(sprime * F(w2x - w1x))) - w1x)
        de = F(F(e - F(sprime * F(w2y - w1y))) - w1y)
        epsilon = c_sqrt(F(F(dn * dn) + F(de * de)))
        # Obtain sign of cross product
        crossProduct = F(F(F(w2x - w1x) * F(e - w1y)) - F(F(w2y - w1y) * F(n - w1x)))
        if crossProduct >= LIT_0_01:
            p = 1.0
        else:
            p = -1.0
        if (epsilon > tau) or (epsilon < -tau):  # Outside Transition Zone
            xd = F(xf - F(p * xe))
            dif = F(xd - self.current.trueCourse)
            if dif < -PI:
                dif = F(dif + F(2 * PI))
            elif dif > PI:
                dif = F(dif - F(2 * PI))
        else:  # Inside transition zone
            xd = F(xf - F(F(p * xe) * c_pow(self._div(epsilon, tau, "vectorField", "epsilon/tau"), kp)))
            dif = F(xd - self.current.trueCourse)
            if dif < -PI:
                dif = F(dif + F(2 * PI))
            if dif > PI:
                dif = F(dif - F(2 * PI))
        return xd

    def initWaypoints(self) -> None:
        # Square Pattern (the build's list; NEwaypoint[9..14] stay 0 in the listing)
        for k, (north, east) in enumerate(self._waypoints):
            self.NEwaypoint[k].north = north
            self.NEwaypoint[k].east = east
        self.numWypts = 3
