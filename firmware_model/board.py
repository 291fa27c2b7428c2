"""The emulated flight computer: the firmware wired to its MSP430F149 peripherals.

Every call is one thing that happens to the board (power on, a byte on UART0, an ADC
sequence, time passing, a pass of the main loop); observable results accumulate in
order and are drained with :meth:`Board.take_events`:

* ``("TX0", byte)`` - a byte written to TXBUF0 (UART0 to the ground station);
* ``("SPI", p5out, byte)`` - a byte written to TXBUF1 while P5OUT was ``p5out``;
* ``("P5", value)`` - P5OUT took a new value;
* ``("FINDING", Finding)`` - undefined behaviour, see :class:`Finding`.

A digital input (:meth:`set_digital_input`, the io ``G`` line) sets a P1/P2 pin; a port
interrupt it flags runs the firmware's vector for that port if the build has one (the
listing has none; ``override_isr`` has P2, firmware_model/override.py).

An event call runs the interrupt service routine it names directly, as the replay
format defines, whatever the interrupt enables. Before :meth:`power_on` the statics are
in their C start-up state and the registers at their reset values, so such calls run on
a board whose ``main`` has not started. If the firmware enters a loop that cannot end
(a parse loop over a buffer with no comma), the board is stuck in that interrupt: it
reports ``endless-loop`` and ignores everything but time until the next power-on.
"""
from __future__ import annotations

import math
from math import isfinite
from types import SimpleNamespace

from firmware_model.build import LISTING_BUILD, FirmwareBuild
from firmware_model.listing import Finding, Hang
from firmware_model.mcu import SpecialFunctions
from firmware_model.mcu.adc12 import Adc12
from firmware_model.mcu.ports import Port1, Port2, Port3, Port5, Port6
from firmware_model.override import firmware_class
from firmware_model.mcu.spi import Usart1Spi
from firmware_model.mcu.timer_a import TimerA
from firmware_model.mcu.usart import Usart0

__all__ = ["Board", "Finding"]

#: Port interrupts in a row after which a flag that is never cleared counts as a hang.
_PORT_ISR_LIMIT = 64


def check_voltages(volts: tuple) -> tuple[float, float, float, float]:
    """A0..A3 as floats (V), or ValueError naming the input that is not a finite voltage."""
    for k, v in enumerate(volts):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"A{k}: expected a finite voltage, got {v!r}")
    a0, a1, a2, a3 = (float(v) for v in volts)
    return a0, a1, a2, a3


def check_pin(port: int, bit: int, level: int) -> None:
    """ValueError unless P``port``.``bit`` = ``level`` is a digital input the board takes
    (P1 or P2, the ports with interrupt capability; bit 0..7; level 0 or 1)."""
    if port not in (1, 2):
        raise ValueError(f"port: expected 1 or 2 (P1, P2 take digital inputs), got {port!r}")
    if isinstance(bit, bool) or bit not in range(8):
        raise ValueError(f"bit: expected 0..7, got {bit!r}")
    if level not in (0, 1) or isinstance(level, bool):
        raise ValueError(f"level: expected 0 or 1, got {level!r}")


class Board:
    """An MSP430F149 flight computer running the Appendix C firmware.

    Parameters
    ----------
    build : FirmwareBuild
        The firmware build (default: the listing as printed).
    """

    def __init__(self, build: FirmwareBuild = LISTING_BUILD) -> None:
        self.build = build
        self._events: list = []
        p5 = Port5(self._events)
        self.mcu = SimpleNamespace(
            SFR=SpecialFunctions(), P1=Port1(), P2=Port2(), P3=Port3(), P5=p5, P6=Port6(),
            U0=Usart0(self._events), U1=Usart1Spi(self._events, p5), ADC=Adc12(), TA=TimerA())
        self.firmware = firmware_class(build)(build, self.mcu, self._events)
        # (port, ISR) of each port vector the build has, P1 first (the higher priority).
        self._port_isrs = [(getattr(self.mcu, f"P{n}"), getattr(self.firmware, name))
                           for n, name in sorted(getattr(self.firmware, "PORT_VECTORS", {}).items())]
        self.aclk_ticks = 0
        self.hung = False
        self._analog_v = (0.0, 0.0, 0.0, 0.0)

    # ---- running the firmware ------------------------------------------------------------
    def _run(self, entry) -> None:
        """Run one firmware entry point; a Hang leaves the board stuck."""
        try:
            entry()
        except Hang as hang:
            self._hang(hang)
        self.firmware.end_entry()
        if self._port_isrs:
            self._service_ports()

    def _service_ports(self) -> None:
        """Run the port interrupts that are flagged and enabled, until none is.

        Only a pin change or the firmware's own writes set a port flag, and the UART0 RX
        path writes no P2 register, so the ports are looked at after each other entry
        and after a pin change. An ISR that never clears its flag would run forever: the
        board reports it as hung.
        """
        sfr = self.mcu.SFR
        name = ""
        for _ in range(_PORT_ISR_LIMIT):
            isr = next((isr for port, isr in self._port_isrs if port.pending()), None)
            if isr is None or not sfr.GIE or self.hung:
                return
            name = isr.__name__
            try:
                isr()
            except Hang as hang:
                self._hang(hang)
            self.firmware.end_entry()
        self.hung = True
        self._events.append(("FINDING", Finding(
            "endless-loop", name, "PxIFG & PxIE", "the port interrupt never clears its flag")))

    def _hang(self, hang: Hang) -> None:
        self.hung = True
        self._events.append(("FINDING", Finding(
            "endless-loop", "parseGPS", f"while (ch1!=',') over {hang.args[0]}",
            "no ',' in the buffer: the board hangs until reset")))

    def power_on(self) -> None:
        """Reset (registers to PUC values, statics zeroed) and run ``main``'s initialisation."""
        for unit in vars(self.mcu).values():
            unit.reset()
        self.firmware.zero_statics()
        self.aclk_ticks = 0
        self.hung = False
        self._run(self.firmware.main)

    def rx(self, data: bytes) -> None:
        """Bytes on UART0 RX: each goes into RXBUF0, then the RX interrupt runs.

        The bytes the interrupt only stores (most of a sentence) are taken in one go by
        ``Firmware.usart0_rx_stored``, with the state one interrupt per byte leaves;
        the others run the interrupt itself.
        """
        u0, fw = self.mcu.U0, self.firmware
        isr, stored = fw.usart0_rx, fw.usart0_rx_stored
        data = bytes(data)
        i, n = 0, len(data)
        while i < n:   # the per-byte hot path: _run() inlined
            if self.hung:
                return
            j = stored(data, i)
            if j > i:
                i = j
                continue
            u0.RXBUF0 = data[i]
            i += 1
            try:
                isr()
            except Hang as hang:
                self._hang(hang)
            if fw._repeats:
                fw.end_entry()

    def adc(self, m0: int, m1: int, m2: int, m3: int) -> None:
        """Load ADC12MEM0..3 with conversion codes (0..0xFFFF), then run the ADC12 interrupt once."""
        codes = (m0, m1, m2, m3)
        for k, code in enumerate(codes):
            if isinstance(code, bool) or not isinstance(code, int) or not 0 <= code <= 0xFFFF:
                raise ValueError(f"ADC12MEM{k}: expected an int 0..65535, got {code!r}")
        if self.hung:
            return
        adc = self.mcu.ADC
        adc.ADC12MEM0, adc.ADC12MEM1, adc.ADC12MEM2, adc.ADC12MEM3 = codes
        self._run(self.firmware.ADC12ISR)

    def set_analog_inputs(self, a0_v: float, a1_v: float, a2_v: float, a3_v: float) -> None:
        """Voltages on A0..A3 (V), held until changed; converted at each ADC12 trigger."""
        volts = (a0_v, a1_v, a2_v, a3_v)
        if (type(a0_v) is float and type(a1_v) is float and type(a2_v) is float and type(a3_v) is float
                and isfinite(a0_v) and isfinite(a1_v) and isfinite(a2_v) and isfinite(a3_v)):
            self._analog_v = volts     # the bench's ten a second: no more checks needed
            return
        self._analog_v = check_voltages(volts)

    def set_digital_input(self, port: int, bit: int, level: int) -> None:
        """Drive pin P``port``.``bit`` from outside to ``level`` (0 or 1), held until
        changed; a flagged, enabled port interrupt runs at once.

        Only P1 and P2 (the ports with interrupt capability) take inputs in the model.
        """
        check_pin(port, bit, level)
        getattr(self.mcu, f"P{port}").drive(bit, level)
        if self._port_isrs:
            self._service_ports()

    def advance(self, aclk_ticks: int) -> None:
        """Let ``aclk_ticks`` ACLK ticks (32768 Hz) pass.

        Timer A counts as the firmware configured it; at each rising edge of its OUT1 the
        ADC12 converts the held voltages (if the firmware armed it) and its interrupt runs.
        """
        if (type(aclk_ticks) is not int and (isinstance(aclk_ticks, bool) or not isinstance(aclk_ticks, int))
                or aclk_ticks < 0):
            raise ValueError(f"aclk_ticks: expected a non-negative int, got {aclk_ticks!r}")
        start = self.aclk_ticks
        rises = self.mcu.TA.advance(aclk_ticks)
        if rises:
            adc, sfr = self.mcu.ADC, self.mcu.SFR
            for offset in rises:
                self.aclk_ticks = start + offset
                if adc.trigger_source == 1 and adc.trigger(self._analog_v):
                    if sfr.GIE and not self.hung:
                        self._run(self.firmware.ADC12ISR)
                        adc.ADC12IFG = 0   # the ISR's ADC12MEMx reads clear the flags
        self.aclk_ticks = start + aclk_ticks

    def main_pass(self) -> None:
        """One pass of the body of ``while(1)`` in ``main``."""
        if not self.hung:
            self._run(self.firmware.main_loop_pass)

    def take_events(self) -> list:
        """Drain the observable events, in the order the firmware caused them."""
        events = self._events
        if not events:
            return []
        taken = events[:]
        events.clear()
        return taken

    # ---- inspection ----------------------------------------------------------------------
    def dump(self) -> list[str]:
        """A readable snapshot of the firmware state (one ``name=value`` per line)."""
        fw = self.firmware

        def f(x: float) -> str:
            return repr(x)

        cur, enu, cmd = fw.current, fw.localENU, fw.toFMA
        return [
            f"aclk_ticks={self.aclk_ticks} hung={int(self.hung)} P5OUT=0x{self.mcu.P5.P5OUT:02x}",
            f"check={chr(fw.check)!r} it={fw.it} count={fw.count} GPSreceive={fw.GPSreceive}"
            f" firstRun={fw.firstRun} jk={fw.jk} currWpt={fw.currWpt}",
            f"sentenceType={bytes(fw.sentenceType)!r}",
            f"GGAsentence={bytes(fw.GGAsentence)!r}",
            f"VTGsentence={bytes(fw.VTGsentence)!r}",
            f"c_chars={bytes(fw.c_chars)!r}",
            f"current.latitude={f(cur.latitude)} current.longitude={f(cur.longitude)}"
            f" current.heightAMSL={f(cur.heightAMSL)} current.trueCourse={f(cur.trueCourse)}",
            f"localENU.e={f(enu.e)} localENU.n={f(enu.n)} localENU.u={f(enu.u)}",
            f"altError={f(fw.altError)} altErrorIntegral={f(fw.altErrorIntegral)}"
            f" toFMA.pitch={f(cmd.pitch)} toFMA.roll={f(cmd.roll)}",
            f"rollADC={fw.rollADC} pitchADC={fw.pitchADC} zAxisADC={fw.zAxisADC}"
            f" pressureAlt={fw.pressureAlt} calibrationZaxis={fw.calibrationZaxis}",
            f"output={bytes(fw.output)!r}",
        ]
