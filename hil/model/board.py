"""The design as a board: ``board.kind = "model"``, in-process, behind the board handle.

:class:`ModelBoard` is a :class:`hil.boards.BoardHandle` whose two links are in-memory
pipes; at their far end :class:`ModelFirmware` speaks the io protocol of
docs/io-protocol.md as the emulated board does (hello ``H model 1 lockstep``; ``V``, ``G``,
``T``, ``S``, ``R``, ``I``, ``Q``; answers ``P``, ``D``, ``E``, ``S``, ``X``) and writes its
telemetry records on uart0. The bench therefore runs it exactly as it runs the emulated
firmware: the same NMEA bytes in, DAC7512 frames and records out, at the same barriers.

What happens at a barrier ``S n``: the uart0 bytes up to ``n`` go through the NMEA reader;
at the ``*`` of a VTG sentence following a GGA (the moment the firmware runs
``controller()``) the design computes the fix's commands from the measurements
(:mod:`hil.model.measurements`), writes them as ``actuateBank`` / ``actuatePitch`` would,
and sends a telemetry record. A fix without a valid GGA or VTG repeats the last commands
(zero before the first fix) and sends the record with the fields it has. With
``measurements = "truth"`` the state comes from the world the bench flies
(:meth:`ModelBoard.attach_world`), read when the fix is handled.
"""
from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

from hil.boards import BoardHandle
from hil.earth import LocalFrame
from hil.link import MemoryLink
from hil.link import io_protocol as iop
from hil.model.actuation import P5_IDLE, command_events
from hil.model.downlink import encode_record
from hil.model.measurements import (GgaFix, Measurements, NmeaReader, VtgFix, airspeed_from_pitot, attitude_from_ir,
                                    truth_measurements)
from hil.sensors.gps import ACLK_HZ, KMH_PER_MPS

if TYPE_CHECKING:
    from hil.compose import ModelBoardSetup
    from hil.world import World

#: Name in the hello line.
BOARD_NAME = "model"


class _Links:
    """The board ends of the two links: io lines in, uart0 bytes released up to a
    barrier's count, and what a barrier sends back (uart0 bytes, then io lines, then the
    answer, as the emulated board)."""

    def __init__(self, uart0: MemoryLink, io: MemoryLink):
        self.uart0, self.io = uart0, io
        self.rx_total = 0            # uart0 bytes released to the NMEA reader in all
        self._rx_pending = b""       # received, not yet released
        self._io_partial = b""       # an io line's start, its newline still to come
        self.drop_outputs()

    def drop_outputs(self) -> None:
        """Forget what was queued for the next barrier (a reset)."""
        self._out_lines: list[bytes] = []
        self._tx = bytearray()

    def io_lines(self) -> list[str]:
        """The complete io lines received since the last call, without line ends."""
        data = self.io.read(0.0)
        *lines, self._io_partial = (self._io_partial + data).split(b"\n")
        return [raw.rstrip(b"\r").decode("ascii", "replace") for raw in lines]

    def release_rx(self, total: int) -> bytes:
        """The uart0 bytes that bring the count released to ``total`` (as far as received)."""
        self._rx_pending += self.uart0.read(0.0)
        take = max(0, min(total - self.rx_total, len(self._rx_pending)))
        chunk, self._rx_pending = self._rx_pending[:take], self._rx_pending[take:]
        self.rx_total += take
        return chunk

    def queue_line(self, line: bytes) -> None:
        """An io line (``P``, ``D``, ``E``) for the next barrier's answer."""
        self._out_lines.append(line)

    def queue_tx(self, data: bytes) -> None:
        """uart0 bytes (a telemetry record) for the next barrier."""
        self._tx += data

    def flush(self, answer: bytes) -> None:
        """uart0 first, then the io lines and the answer (as the emulated board)."""
        if self._tx:
            self.uart0.write(bytes(self._tx))
            self._tx.clear()
        lines, self._out_lines = self._out_lines, []
        self.io.write(b"".join(lines) + answer)


@dataclasses.dataclass
class _FixState:
    """The design's state between fixes, from power-on: the NMEA reader, the last GGA
    and VTG read, the last commands (rad; zero before the first fix) and the P5 lines."""

    reader: NmeaReader = dataclasses.field(default_factory=NmeaReader)
    gga: GgaFix | None = None
    vtg: VtgFix | None = None
    commands_rad: tuple[float, float] = (0.0, 0.0)   # (pitch, bank)
    p5out: int = P5_IDLE


class ModelFirmware:
    """The board end: io lines in, io lines and uart0 bytes out (see the module docstring).

    Parameters
    ----------
    setup : hil.compose.ModelBoardSetup
        What the design takes from the configuration (``hil.compose.model_board_setup``).
    uart0, io : MemoryLink
        The board ends of the two links.
    """

    def __init__(self, setup: "ModelBoardSetup", uart0: MemoryLink, io: MemoryLink):
        self.links = _Links(uart0, io)
        self.setup = setup
        self.frame = LocalFrame(setup.origin_lat_deg, setup.origin_lon_deg, 0.0)
        self.world: World | None = None   # the bench's, for measurements = "truth"
        self.digital_inputs: dict[str, int] = {}   # "port.bit" -> level, from G lines
        self.power_on()
        io.on_receive = self._on_io

    # -- power and clock -------------------------------------------------------------------
    def power_on(self) -> None:
        """Start (or restart after ``R``) from the design's initial state."""
        self.computer = self.setup.new_computer()
        self.aclk_ticks = 0
        self.volts = (0.0, self.setup.roll_pair.voffset_v, self.setup.pitch_pair.voffset_v, 0.0)
        self.state = _FixState()
        self.links.drop_outputs()

    def hello(self) -> None:
        """The hello line: board name, io protocol revision, lock-step."""
        self.links.io.write(b"H %s %d lockstep\n" % (BOARD_NAME.encode(), iop.IO_PROTOCOL_VERSION))

    # -- io --------------------------------------------------------------------------------
    def _on_io(self) -> None:
        for line in self.links.io_lines():
            self._handle(line)

    def _handle(self, line: str) -> None:
        kind, _, rest = line.partition(" ")
        try:
            if kind == "V":
                volts = tuple(float(x) for x in rest.split())
                if len(volts) != 4 or not all(math.isfinite(v) for v in volts):
                    raise ValueError("expected four voltages")
                self.volts = volts
            elif kind == "G":
                # A digital input (the remote-pilot line): the design of chapters 5-6 has
                # no handler for it, as the listing has none; the level is only held.
                pin, level = rest.split()
                if pin.count(".") != 1 or level not in ("0", "1"):
                    raise ValueError("expected port.bit and level 0 or 1")
                self.digital_inputs[pin] = int(level)
            elif kind == "T":
                ticks = int(rest)
                if ticks < 0:
                    raise ValueError("ticks must be >= 0")
                self.aclk_ticks += ticks
            elif kind == "S":
                total = int(rest)
                self._read_nmea(self.links.release_rx(total))
                self.links.flush(b"S %d %d\n" % (total, self.aclk_ticks))
            elif kind == "R":
                self.power_on()
                self.hello()
            elif kind == "I":
                self.hello()
            elif kind in ("Q", ""):
                pass
            else:
                raise ValueError("unknown message")
        except ValueError as exc:
            self.links.io.write(("X %s: %r\n" % (exc, line)).encode("ascii", "replace"))

    def _read_nmea(self, chunk: bytes) -> None:
        """Feed released uart0 bytes to the NMEA reader: a finding for each sentence it
        rejects, a fix at a VTG that follows a GGA."""
        state = self.state
        for byte in chunk:
            got = state.reader.feed_byte(byte)
            if got is None:
                continue
            if isinstance(got, str):
                self._finding(got)
            elif isinstance(got, GgaFix):
                state.gga = got
            elif isinstance(got, VtgFix):
                state.vtg = got
                if state.gga is not None:
                    self._fix()

    def _finding(self, text: str) -> None:
        self.links.queue_line(b"E %s\n" % text.replace("\n", " ").encode("ascii", "replace"))

    # -- one fix ---------------------------------------------------------------------------
    def _measurements(self) -> Measurements | None:
        t_s = self.aclk_ticks / ACLK_HZ
        setup = self.setup
        if setup.truth:
            if self.world is None:
                raise RuntimeError("model board: measurements = truth needs the world (attach_world)")
            return dataclasses.replace(truth_measurements(self.world, t_s), thrust_n=setup.thrust_n)
        gga, vtg = self.state.gga, self.state.vtg
        if gga is None or vtg is None or not (gga.valid and vtg.valid):
            return None
        # valid: every field below was parsed (_parse)
        assert gga.lat_deg is not None and gga.lon_deg is not None and gga.alt_msl_m is not None
        assert vtg.course_deg is not None and vtg.speed_kmh is not None
        n, e, _ = self.frame.geodetic_to_ned(gga.lat_deg, gga.lon_deg, 0.0)
        a0, a1, a2, _a3 = self.volts
        phi, theta = attitude_from_ir(a1, a2, setup.roll_pair, setup.pitch_pair)
        ground_speed = vtg.speed_kmh / KMH_PER_MPS
        airspeed = airspeed_from_pitot(a0, self.computer.airframe.params.rho_kg_m3) if setup.pitot else ground_speed
        return Measurements(t_s=t_s, north_m=n, east_m=e, alt_msl_m=gga.alt_msl_m,
                            course_rad=math.radians(vtg.course_deg), ground_speed_mps=ground_speed,
                            phi_rad=phi, theta_rad=theta, airspeed_mps=airspeed, thrust_n=setup.thrust_n)

    def _fix(self) -> None:
        state, setup = self.state, self.setup
        m = self._measurements()
        if m is not None:
            cmd = self.computer.fix(m)
            state.commands_rad = (cmd.pitch_rad, cmd.bank_rad)
        pitch, bank = state.commands_rad
        for ev in command_events(pitch, bank, setup.dac_vmax_v, setup.dac_voffset_v):
            if ev[0] == "P":
                if ev[1] != state.p5out:
                    state.p5out = ev[1]
                    self.links.queue_line(b"P %02x\n" % ev[1])
            else:
                self.links.queue_line(b"D %02x %02x\n" % (ev[1], ev[2]))
        self.links.queue_tx(encode_record(state.gga, state.vtg, self.volts, math.degrees(pitch), math.degrees(bank),
                                          setup.framing))


class ModelBoard(BoardHandle):
    """The design behind the bench's board handle: in-memory links, lock-step.

    Parameters
    ----------
    setup : hil.compose.ModelBoardSetup
        From :func:`hil.compose.model_board_setup`.
    timeout_s, io_log : as :class:`hil.boards.BoardHandle`
    """

    lockstep = True

    def __init__(self, setup: "ModelBoardSetup", timeout_s: float = 10.0, io_log=None):
        uart0_host, uart0_board = MemoryLink.pair("uart0")
        io_host, io_board = MemoryLink.pair("io")
        super().__init__(uart0_host, io_host, timeout_s, io_log)
        self.firmware = ModelFirmware(setup, uart0_board, io_board)
        self.firmware.hello()
        self.wait_hello()

    def attach_world(self, world) -> None:
        """Give the design the true state (``measurements = "truth"``)."""
        self.firmware.world = world
