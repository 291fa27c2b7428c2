"""A real serial port, or anything pyserial opens by URL (``loop://``, ``spy://``, a pty path)."""
from __future__ import annotations

import select

import serial

from hil.config import STANDARD_BAUDS as STANDARD_BAUD_RATES
from hil.link.base import Link, LinkClosed, LinkError


class SerialLink(Link):
    """A port opened with :func:`serial.serial_for_url`, 8N1, no flow control."""

    def __init__(self, url: str, baud: int = 9600, name: str = "serial"):
        self.name = f"{name} ({url})"
        try:
            self.port = serial.serial_for_url(url, baudrate=baud, bytesize=8, parity="N",
                                              stopbits=1, timeout=0, write_timeout=None)
        except (serial.SerialException, ValueError, OSError) as exc:
            raise LinkError(f"{self.name}: cannot open: {exc}") from exc
        self.baud = baud

    def fileno(self) -> int | None:
        try:
            return self.port.fileno()
        except Exception:  # loop:// and other URL handlers have no descriptor
            return None

    def write_some(self, data: bytes | memoryview) -> int:
        fd = self.fileno()
        try:
            if fd is None:
                # loop:// and other URL handlers queue in memory: never full.
                return self.port.write(data) or 0
            if not select.select([], [fd], [], 0)[1]:
                return 0        # the driver's buffer is full: the rest waits in the outbox
            # Writable: pyserial's write with a zero timeout hands over what the driver
            # takes now and returns the count.
            self.port.write_timeout = 0
            try:
                return self.port.write(data) or 0
            finally:
                self.port.write_timeout = None
        except (serial.SerialException, OSError) as exc:
            raise LinkClosed(f"{self.name}: {exc}") from exc

    def read(self, timeout_s: float | None = 0.0) -> bytes:
        try:
            self.send_pending()
            waiting = self.port.in_waiting
            if waiting:
                return self.port.read(waiting)
            if timeout_s == 0.0:
                return b""
            self.port.timeout = timeout_s
            try:
                first = self.port.read(1)
            finally:
                self.port.timeout = 0
            if not first:
                return b""
            return first + self.port.read(self.port.in_waiting)
        except (serial.SerialException, OSError) as exc:
            raise LinkClosed(f"{self.name}: {exc}") from exc

    def close(self) -> None:
        self.port.close()
