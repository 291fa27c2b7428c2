"""The host end of the ``io`` link protocol (docs/io-protocol.md is the contract).

ASCII lines ending in LF. Host to board: ``V``, ``G``, ``T``, ``S``, ``R``, ``I``, ``Q``.
Board to host: ``H``, ``P``, ``D``, ``E``, ``S``, ``X``. The board end lives in
``firmware_model.serve``; the two are written separately on purpose, so that the bytes
on the wire are the only thing they share.
"""
from __future__ import annotations

from dataclasses import dataclass

from hil.link.base import LinkError

#: Protocol revision announced in the hello line.
IO_PROTOCOL_VERSION = 1


def voltages_line(a0_v: float, a1_v: float, a2_v: float, a3_v: float) -> bytes:
    """``V`` line: the four analog pin voltages (V), held until the next one."""
    return b"V %.5f %.5f %.5f %.5f\n" % (a0_v, a1_v, a2_v, a3_v)


def digital_line(port: int, bit: int, level: int) -> bytes:
    """``G`` line: drive pin P``port``.``bit`` to ``level`` (0 or 1), held until the next one."""
    return b"G %d.%d %d\n" % (port, bit, level)


def ticks_line(aclk_ticks: int) -> bytes:
    """``T`` line: advance the board's time by this many ACLK ticks."""
    return b"T %d\n" % aclk_ticks


def sync_line(uart0_bytes_total: int) -> bytes:
    """``S`` line: barrier after the board has consumed this many uart0 bytes in all."""
    return b"S %d\n" % uart0_bytes_total


RESET_LINE = b"R\n"
QUIT_LINE = b"Q\n"
IDENTIFY_LINE = b"I\n"
#: ``N``: the emulator becomes a new board for another run (docs/io-protocol.md).
NEW_BOARD_LINE = b"N\n"


@dataclass(frozen=True)
class Hello:
    """``H <board> <version> <mode>``: sent at start and after each reset."""
    board: str
    version: int
    lockstep: bool


@dataclass(frozen=True)
class PortChange:
    """``P pp``: P5OUT took a new value."""
    p5out: int


@dataclass(frozen=True)
class SpiByte:
    """``D pp hh``: a byte written to TXBUF1 while P5OUT was ``pp``."""
    p5out: int
    byte: int


@dataclass(frozen=True)
class BoardFinding:
    """``E <text>``: undefined behaviour the emulator saw in the firmware."""
    text: str


@dataclass(frozen=True)
class SyncAck:
    """``S n t``: barrier ``n`` done; the board's clock reads ``aclk_ticks``."""
    uart0_bytes_total: int
    aclk_ticks: int


@dataclass(frozen=True)
class BoardError:
    """``X <text>``: the board could not understand a host line."""
    text: str


def parse_board_line(line: str) -> object:
    """Turn one line from the board into a message object.

    Raises
    ------
    LinkError
        If the line is not one of the board's messages (quoted in the message).
    """
    kind, _, rest = line.partition(" ")
    try:
        if kind == "D":
            p5, byte = rest.split()
            return SpiByte(int(p5, 16), int(byte, 16))
        if kind == "P":
            return PortChange(int(rest, 16))
        if kind == "S":
            n, ticks = rest.split()
            return SyncAck(int(n), int(ticks))
        if kind == "E":
            return BoardFinding(rest)
        if kind == "H":
            board, version, mode = rest.split()
            return Hello(board, int(version), mode == "lockstep")
        if kind == "X":
            return BoardError(rest)
    except ValueError:
        pass
    raise LinkError(f"io: unexpected line from the board: {line!r} "
                    "(expected H, P, D, E, S or X as in docs/io-protocol.md)")


class LineBuffer:
    """Split a byte stream into text lines; keeps a partial line for the next feed."""

    def __init__(self, max_line_bytes: int = 4096):
        self._pending = b""
        self.max_line_bytes = max_line_bytes

    def feed(self, data: bytes) -> list[str]:
        """Return the complete lines (without CR/LF) that ``data`` finishes."""
        return [ln.decode("ascii", "replace") for ln in self._split(data)]

    def feed_lines(self, data: bytes) -> list[bytes]:
        """Like :meth:`feed`, as bytes, and without the empty lines."""
        lines = self._split(data)
        return lines if all(lines) else [ln for ln in lines if ln]

    def _split(self, data: bytes) -> list[bytes]:
        buf = self._pending + data if self._pending else data
        *lines, self._pending = buf.split(b"\n")
        if len(self._pending) > self.max_line_bytes:
            raise LinkError(f"io: a line from the board exceeds {self.max_line_bytes} bytes "
                            f"without a newline: {self._pending[:40]!r}...")
        if b"\r" in buf:
            lines = [ln.rstrip(b"\r") for ln in lines]
        return lines
