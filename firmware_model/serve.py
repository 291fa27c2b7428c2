"""The io server of ``firmware-model serve`` (the command itself: :mod:`firmware_model.serve_cli`):
the emulated or native board on serial links (docs/io-protocol.md).

``uart0`` carries the raw GPS / telemetry bytes; ``io`` carries analog inputs, time,
barriers and the SPI side. Two ways to keep time:

* **lock-step** (the default): time moves only when the host says ``T``; nothing here
  reads the wall clock, so the same lines in give the same bytes out at any speed;
* **real time** (``--realtime``): the board's ACLK follows a clock (the wall clock unless
  one is injected), uart0 bytes are handed to the firmware as they arrive, and the io
  link, if anyone uses it, carries only voltages in (``V``) and the SPI side out. The
  board then stands in for a real one: ``hil run --board serial``, ``hil telemetry
  listen`` or any ground-station program can sit on its ptys.

Output is gathered while the host's lines are worked through and written when the board
has nothing more to read (uart0 first, then io): the same bytes as writing each line at
once, in fewer, larger writes.
"""
from __future__ import annotations

import errno
import math
import os
import select
import termios
import tty

from firmware_model.mcu import ACLK_HZ

isfinite = math.isfinite

IO_PROTOCOL_VERSION = 1
#: Longest io line the board accepts (bytes before the LF), as docs/io-protocol.md says.
MAX_LINE_BYTES = 4096
#: Most ACLK ticks one ``T`` line may ask for: one hour of board time (the host splits a
#: longer advance). Bounded so that one line costs the board well under a second.
MAX_TICKS_PER_LINE = 3600 * ACLK_HZ
#: Real time: how often the board looks at the clock when no byte arrives (s). The ADC12
#: converts every 0.1 s; what its interrupt sends goes out within this delay.
REALTIME_POLL_S = 0.01

_QUOTE_CHARS = 60
#: The io lines of P5OUT values, and of SPI bytes by ``p5out << 8 | byte`` as they come.
_P_LINES = tuple(b"P %02x\n" % v for v in range(256))
_D_LINES: dict = {}


class ProtocolError(ValueError):
    """A host line the board cannot act on; ``str()`` is the text of its ``X`` answer."""


class _Fd:
    """A raw descriptor, non-blocking unless ``blocking``.

    ``blocking``: :meth:`read` waits for data (lock-step io: the board has nothing to do
    until the host speaks, and one read per host write is the cheapest way to wait).
    ``drop_when_full``: a write that would block is cut short instead (real time: a UART
    sends whether or not anyone listens, and a pty that nobody reads fills up).
    ``reconnects``: a read error (EIO: no one has the pty's other side open) means "no
    one connected" rather than the end of the link, and what is written meanwhile is
    dropped; a read that succeeds again means someone is there.
    """

    def __init__(self, fd: int, name: str, drop_when_full: bool = False, reconnects: bool = False,
                 blocking: bool = False):
        self.fd, self.name = fd, name
        self.drop_when_full, self.reconnects = drop_when_full, reconnects
        self.connected = not reconnects   # until a read says someone is there
        try:
            tty.setraw(fd)
        except termios.error:
            pass  # not a terminal (a pipe or socket in tests): nothing to configure
        os.set_blocking(fd, blocking)

    def fileno(self) -> int:
        return self.fd

    def read(self) -> bytes | None:
        """The bytes available now (b"" if none, never when blocking); None at the end."""
        try:
            data = os.read(self.fd, 65536)
        except BlockingIOError:
            self.connected = True
            return b""
        except OSError:
            if self.reconnects:
                self.connected = False
                return b""
            return None  # EIO: the other side of the pty closed
        if not data and self.reconnects:
            self.connected = False
            return b""
        self.connected = True
        return data if data else None

    def write(self, data: bytes) -> None:
        if not self.connected:
            return
        view = memoryview(data)
        while view:
            try:
                view = view[os.write(self.fd, view):]
            except BlockingIOError:
                if self.drop_when_full:
                    return
                select.select([], [self.fd], [])
            except OSError as exc:
                if self.reconnects and exc.errno in (errno.EIO, errno.EBADF):
                    return
                raise


def _wait_readable(links: list, timeout_s: float | None) -> list:
    """The links with something to read, waiting up to ``timeout_s`` (None: forever)."""
    ready, _, _ = select.select(links, [], [], timeout_s)
    return ready


def _quote(raw: bytes) -> str:
    """A host line as an ``X`` answer quotes it: ASCII, control bytes as ``\\xNN``, cut."""
    text = "".join(chr(b) if 32 <= b < 127 and b != 39 else f"\\x{b:02x}" for b in raw[:_QUOTE_CHARS])
    return f"'{text}'" + ("..." if len(raw) > _QUOTE_CHARS else "")


_V_FORM = "expected V a0 a1 a2 a3: four finite voltages in V"
_T_FORM = f"expected T n: n ACLK ticks, a whole number 0..{MAX_TICKS_PER_LINE} (one hour)"
_S_FORM = "expected S n: n the total of uart0 bytes the host has sent, a whole number"
_G_FORM = "expected G p.b l: pin P<p>.<b> (port 1 or 2, bit 0..7) and level 0 or 1, e.g. G 2.0 1"


def parse_voltages(fields: list) -> tuple:
    """The four voltages of a ``V`` line, from its fields (bytes, ``b"V"`` first).

    Raises ProtocolError saying which field is wrong. Ten V lines come with every fix:
    a well-formed one takes the short way.
    """
    try:
        _, a0, a1, a2, a3 = fields
        volts = (float(a0), float(a1), float(a2), float(a3))
    except ValueError:
        volts = None
    if (volts is not None and isfinite(volts[0]) and isfinite(volts[1]) and isfinite(volts[2])
            and isfinite(volts[3]) and b"_" not in b"".join(fields)):
        return volts
    if len(fields) != 5:
        raise ProtocolError(f"V needs 4 voltages, got {len(fields) - 1}; {_V_FORM}")
    for k, field in enumerate(fields[1:]):
        try:
            if b"_" in field:      # Python reads 1_0 as 10; the protocol does not
                raise ValueError
            v = float(field)
        except ValueError:
            raise ProtocolError(f"voltage a{k} {_quote(field)} is not a number; {_V_FORM}") from None
        if not isfinite(v):
            raise ProtocolError(f"voltage a{k} {_quote(field)} is not finite; {_V_FORM}")
    raise AssertionError("unreachable: every field was good")


def parse_count(fields: list, what: str, form: str, maximum: int | None = None) -> int:
    """The one whole number of a ``T`` or ``S`` line (``fields[0]`` is its letter)."""
    if len(fields) != 2:
        raise ProtocolError(f"{fields[0].decode()} takes one number, got {len(fields) - 1}; {form}")
    field = fields[1]
    if not field.isdigit():
        raise ProtocolError(f"{what} {_quote(field)} is not a whole number; {form}")
    n = int(field)
    if maximum is not None and n > maximum:
        raise ProtocolError(f"{what} {n} is above the maximum of {maximum} per line; {form}")
    return n


def parse_digital(fields: list) -> tuple[int, int, int]:
    """Port, bit and level of a ``G`` line, from its fields (bytes, ``b"G"`` first)."""
    if len(fields) != 3:
        raise ProtocolError(f"G takes a pin and a level, got {len(fields) - 1} fields; {_G_FORM}")
    port, dot, bit = fields[1].partition(b".")
    if not (dot and port.isdigit() and bit.isdigit()):
        raise ProtocolError(f"pin {_quote(fields[1])} is not port.bit; {_G_FORM}")
    if fields[2] not in (b"0", b"1"):
        raise ProtocolError(f"level {_quote(fields[2])} is not 0 or 1; {_G_FORM}")
    return int(port), int(bit), int(fields[2])


class BoardServer:
    """Runs one :class:`~firmware_model.board.Board` behind a uart0 and an io link.

    Parameters
    ----------
    board : Board
        Powered on already.
    uart0, io : _Fd-like or None
        Objects with ``read() -> bytes | None`` (b"" when nothing is there), ``write``,
        ``fileno`` and ``connected``; ``io`` may be None.
    radio : _Fd-like or None
        Gets a copy of every uart0 byte the board sends (the radio modem's side).
    clock : callable or None
        Real time: seconds from any fixed origin (``time.monotonic``); None: lock-step.
    wait : callable
        ``wait(links, timeout_s)`` -> the links that are readable (tests inject one
        that moves their clock instead of sleeping).
    """

    def __init__(self, board, uart0, io, radio=None, clock=None, wait=_wait_readable, new_board=None):
        self.board, self.uart0, self.io, self.radio = board, uart0, io, radio
        self.clock, self.wait = clock, wait
        self.new_board = new_board  # () -> a board as the process started it, for N
        self.realtime = clock is not None
        self.rx_total = 0          # uart0 bytes handed to the firmware so far
        self._rx_pending = b""     # uart0 bytes received but not yet released by a barrier
        self._io_partial = b""
        self._discarding = False   # inside an over-long line: skip to its LF
        self._tx = bytearray()     # uart0 bytes to send
        self._out: list = []       # io lines to send
        self._t0_s = clock() if clock is not None else 0.0

    # -- output ------------------------------------------------------------------
    def _route(self) -> None:
        """Take the firmware's observable actions into the outgoing uart0 and io data."""
        events = self.board.take_events()
        if not events:
            return
        if events[0][0] == "TX0":
            # A main-loop pass gives only uart0 bytes (the 98-byte record): those in one sweep.
            tx = [ev[1] for ev in events if ev[0] == "TX0"]
            self._tx += bytes(tx)
            if len(tx) == len(events):
                return
        else:
            tx = None
        out, uart0_out = self._out, self._tx
        for ev in events:
            kind = ev[0]
            if kind == "SPI":
                key = ev[1] << 8 | ev[2]
                line = _D_LINES.get(key)
                if line is None:
                    line = _D_LINES[key] = b"D %02x %02x\n" % (ev[1], ev[2])
                out.append(line)
            elif kind == "P5":
                out.append(_P_LINES[ev[1]])
            elif kind == "TX0":
                if tx is None:     # not taken in the sweep above
                    uart0_out.append(ev[1])
            else:
                out.append(("E %s\n" % str(ev[1]).replace("\n", " ")).encode("ascii", "replace"))

    def _answer(self, line: bytes) -> None:
        """An io line of the board's own, after everything the firmware did before it."""
        self._route()
        self._out.append(line)

    def flush(self) -> None:
        """Send what has been gathered: uart0 bytes first, then the io lines."""
        self._route()
        if self._tx:
            data = bytes(self._tx)
            self._tx.clear()
            self.uart0.write(data)
            if self.radio is not None:
                self.radio.write(data)
        if self._out:
            data = b"".join(self._out)
            self._out.clear()
            if self.io is not None:
                self.io.write(data)

    def hello(self) -> None:
        """The hello line, ahead of what the firmware has done since the last line was
        handled (at start and after ``R``: its power-on)."""
        mode = b"realtime" if self.realtime else b"lockstep"
        name = getattr(self.board, "name", "firmware-model").encode("ascii")
        self._out.append(b"H %s %d %s\n" % (name, IO_PROTOCOL_VERSION, mode))

    # -- input -------------------------------------------------------------------
    def _lines(self, data: bytes) -> list:
        """The io lines (without their LF) that ``data`` completes.

        A line that grows past MAX_LINE_BYTES without its LF is returned at once, cut
        (for :meth:`handle_line` to answer), and the rest of it is skipped up to its LF.
        """
        *lines, partial = (self._io_partial + data).split(b"\n")
        if self._discarding and lines:
            lines.pop(0)           # the end of a line already answered
            self._discarding = False
        if self._discarding:
            partial = b""
        elif len(partial) > MAX_LINE_BYTES:
            lines.append(partial[:MAX_LINE_BYTES + 1])
            self._discarding = True
            partial = b""
        self._io_partial = partial
        return lines

    def handle_lines(self, lines: list) -> bool:
        """Act on io lines (no LF) in order; False when the board should stop (the lines
        after the one that stopped it are not acted on).

        The lines of a lock-step run are almost all well-formed ``T``, ``V`` and ``S``:
        those take a short way here, with the same effect as :meth:`handle_line`, which
        gets every other line (and answers the malformed ones).
        """
        board = self.board
        if self.realtime:
            for line in lines:
                if not self.handle_line(line):
                    return False
            return True
        advance, set_analog_inputs = board.advance, board.set_analog_inputs
        for line in lines:
            fields = line.split()
            n = len(fields)
            if n == 2 and len(line) <= MAX_LINE_BYTES:
                kind, count = fields
                if count.isdigit():
                    if kind == b"T":
                        ticks = int(count)
                        if ticks <= MAX_TICKS_PER_LINE:
                            advance(ticks)
                            continue
                    elif kind == b"S":
                        if not self._barrier(int(count)):
                            return False
                        continue
            elif n == 5 and fields[0] == b"V" and len(line) <= MAX_LINE_BYTES:
                try:
                    volts = parse_voltages(fields)
                except ProtocolError:
                    pass           # handle_line answers it
                else:
                    set_analog_inputs(*volts)
                    continue
            if not self.handle_line(line):
                return False
        return True

    def _barrier(self, total: int) -> bool:
        """Lock-step ``S total``: take uart0 up to ``total`` bytes, run one main-loop pass
        and answer; False when the board should stop meanwhile."""
        if not self._release_rx(total):
            return False
        self.board.main_pass()
        self._answer(b"S %d %d\n" % (total, self.board.aclk_ticks))
        return True

    def handle_line(self, line: bytes) -> bool:
        """Act on one io line (no LF); False when the board should stop."""
        if len(line) > MAX_LINE_BYTES:
            self._answer(("X %s: line longer than %d bytes, skipped up to its LF; expected at "
                          "most %d bytes before LF\n" % (_quote(line), MAX_LINE_BYTES, MAX_LINE_BYTES))
                         .encode("ascii"))
            return True
        fields = line.split()      # white space, a CR before the LF included
        if not fields:
            return True            # an empty line says nothing
        kind = fields[0]
        try:
            if kind == b"T":
                ticks = parse_count(fields, "tick count", _T_FORM, MAX_TICKS_PER_LINE)
                if not self.realtime:
                    self.board.advance(ticks)
            elif kind == b"V":
                self.board.set_analog_inputs(*parse_voltages(fields))
            elif kind == b"G":
                pin = parse_digital(fields)
                try:
                    self.board.set_digital_input(*pin)    # an enabled port interrupt runs now
                except ValueError as exc:
                    raise ProtocolError(f"{exc}; {_G_FORM}") from None
            elif kind == b"S":
                total = parse_count(fields, "byte count", _S_FORM)
                if not self.realtime and not self._barrier(total):
                    return False
            elif kind in (b"R", b"I", b"Q", b"N"):
                if len(fields) > 1:
                    raise ProtocolError(f"{kind.decode()} takes no arguments")
                if kind == b"Q":
                    return False
                if kind == b"N":
                    self._renew()
                    return True
                self._route()
                if kind == b"R":
                    self.board.power_on()
                    if self.realtime:
                        self._t0_s = self.clock()
                self.hello()
            else:
                raise ProtocolError(f"unknown message {_quote(kind)}; expected V, G, T, S, R, I, N or Q")
        except ProtocolError as exc:
            self._answer(("X %s: %s\n" % (_quote(line.rstrip(b"\r")), exc)).encode("ascii", "replace"))
        return True

    def _renew(self) -> None:
        """``N``: this process becomes the board it was when it started (a new board for
        another run, without a new process): what the old one did goes out, uart0 bytes
        it never took are dropped, the counts start again and a new hello follows."""
        if self.realtime or self.new_board is None:
            raise ProtocolError("N needs a lock-step board started by firmware-model serve")
        self.flush()
        while self.uart0.read():
            pass
        self.board = self.new_board()
        self.rx_total = 0
        self._rx_pending = b""
        self.hello()

    def _release_rx(self, total: int) -> bool:
        """Feed the firmware uart0 bytes until ``total`` have been consumed; False to stop.

        While it waits for bytes that have not come, a ``Q`` on io still ends the board.
        """
        while self.rx_total < total:
            if not self._rx_pending:
                data = self.uart0.read()
                if data == b"":
                    self.flush()
                    if self._quit_waiting():
                        return False
                    continue
                if data is None:
                    return False
                self._rx_pending = data
            take = min(total - self.rx_total, len(self._rx_pending))
            chunk, self._rx_pending = self._rx_pending[:take], self._rx_pending[take:]
            self.board.rx(chunk)
            self.rx_total += take
        return True

    def _quit_waiting(self) -> bool:
        """Wait for uart0 or io; True if the host quit (``Q``) or closed io meanwhile."""
        links = [self.uart0] if self.io is None else [self.uart0, self.io]
        if self.io in self.wait(links, None):
            data = self.io.read()
            if data is None:
                return True
            self._io_partial += data
            *complete, _ = self._io_partial.split(b"\n")
            return any(line.rstrip(b"\r") == b"Q" for line in complete)
        return False

    # -- the loops ---------------------------------------------------------------
    def start(self) -> None:
        """Say hello, as :meth:`serve` does first; for a server driven by :meth:`feed`."""
        self.hello()
        self.flush()

    def feed(self, data: bytes) -> bool:
        """Act on io bytes as they came in one read, and send what they gave; False when
        the board should stop (``Q``, or uart0 closed while a barrier waited).

        The lock-step serve loop calls this for each read; a host that runs the board in
        its own process calls it for each of its io writes (the same bytes in, the same
        bytes out).
        """
        go = self.handle_lines(self._lines(data))
        # Lines that came while a barrier waited for its uart0 bytes (_quit_waiting) are
        # acted on now, not at the host's next write: the host may be waiting for their
        # answers, and write nothing until it has them.
        while go and b"\n" in self._io_partial:
            go = self.handle_lines(self._lines(b""))
        self.flush()
        return go

    def serve(self) -> int:
        """Loop until a link closes, ``Q`` arrives or a signal stops us; return 0."""
        self.hello()
        self.flush()
        if self.realtime:
            return self._serve_realtime()
        if self.io is None:
            # No io link and no clock: each byte runs as it comes, time stands still.
            while True:
                data = self.uart0.read()
                if data == b"":
                    self.wait([self.uart0], None)
                    continue
                if data is None:
                    return 0
                self.board.rx(data)
                self.board.main_pass()
                self.flush()
        io = self.io
        while True:
            data = io.read()      # (a blocking read on a real descriptor)
            if data == b"":
                self.wait([io], None)
                continue
            if data is None or not self.feed(data):
                return 0

    def now_ticks(self) -> int:
        """Real time: ACLK ticks since power-on by the clock."""
        return math.floor((self.clock() - self._t0_s) * ACLK_HZ)

    def _catch_up(self) -> None:
        """Real time: let the board's clock reach the wall clock."""
        due = self.now_ticks() - self.board.aclk_ticks
        while due > 0:
            step = min(due, MAX_TICKS_PER_LINE)
            self.board.advance(step)
            due -= step

    def step_realtime(self) -> bool:
        """Real time: one pass over the links at the clock's present; False to stop."""
        self._catch_up()
        if self.radio is not None:
            self.radio.read()     # only to see whether someone listens; the modem sends nothing
        for link in (self.uart0, self.io):
            if link is None:
                continue
            data = link.read()
            if data is None:
                self.flush()
                return False
            if not data:
                continue
            if link is self.uart0:
                self.board.rx(data)
                self.board.main_pass()     # the record of a fix goes out at once
            elif not self.handle_lines(self._lines(data)):
                self.flush()
                return False
        self.flush()
        return True

    def _serve_realtime(self) -> int:
        while self.step_realtime():
            links = [x for x in (self.uart0, self.io) if x is not None and x.connected]
            self.wait(links, REALTIME_POLL_S)
        return 0


def build_from_json(text: str):
    """The firmware build a ``--build-json`` object describes (SystemExit with a one-line
    message for a bad one)."""
    import dataclasses
    import json

    from firmware_model.build import LISTING_BUILD
    try:
        changes = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SystemExit(f"firmware-model serve: --build-json: not JSON: {exc}")
    if not isinstance(changes, dict):
        raise SystemExit("firmware-model serve: --build-json: expected a JSON object")
    names = {f.name for f in dataclasses.fields(LISTING_BUILD)}
    unknown = sorted(set(changes) - names)
    if unknown:
        raise SystemExit(f"firmware-model serve: --build-json: unknown build constant(s) "
                         f"{', '.join(unknown)}; known: {', '.join(sorted(names))}")
    for key, value in changes.items():
        if isinstance(value, list):  # JSON has no tuples; builds are frozen and hashable
            changes[key] = tuple(tuple(v) if isinstance(v, list) else v for v in value)
    try:
        return dataclasses.replace(LISTING_BUILD, **changes)
    except (TypeError, ValueError) as exc:   # a value the 16-bit build cannot hold
        raise SystemExit(f"firmware-model serve: --build-json: {exc}")
