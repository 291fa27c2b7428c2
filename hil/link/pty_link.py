"""A pseudo-terminal pair: the host keeps the master, the board opens the slave path."""
from __future__ import annotations

import errno
import os
import select
import tty

from hil.link.base import Link, LinkClosed, read_sending


def _reason(exc: OSError) -> str:
    """The C library's text for the error (an OSError of os.read/os.write has an errno)."""
    return os.strerror(exc.errno) if exc.errno is not None else str(exc)


def make_raw(fd: int) -> None:
    """Put a terminal in raw mode: no echo, no line editing, no CR/LF translation."""
    tty.setraw(fd)


class PtyLink(Link):
    """The master side of a fresh pty pair.

    The slave stays open here until :meth:`release_slave` is called, because reading a
    master whose slave has never been opened fails with EIO on Linux; once the board has
    opened the slave (it said hello), release it so that the board's exit shows as
    :class:`LinkClosed`.
    """

    def __init__(self, name: str = "pty"):
        self.master_fd, slave_fd = os.openpty()
        self._slave_fd: int | None = slave_fd   # None once released
        make_raw(slave_fd)
        self.slave_path = os.ttyname(slave_fd)
        os.set_blocking(self.master_fd, False)
        self.name = f"{name} ({self.slave_path})"
        self._closed = False

    def release_slave(self) -> None:
        """Close the host's copy of the slave side."""
        if self._slave_fd is not None:
            os.close(self._slave_fd)
            self._slave_fd = None

    def fileno(self) -> int:
        return self.master_fd

    def write_some(self, data: bytes | memoryview) -> int:
        if self._closed:
            raise LinkClosed(f"{self.name}: closed")
        try:
            return os.write(self.master_fd, data)
        except BlockingIOError:
            return 0        # the pty buffer is full: the rest waits in the outbox
        except OSError as exc:
            raise LinkClosed(f"{self.name}: {_reason(exc)}") from exc

    def read(self, timeout_s: float | None = 0.0) -> bytes:
        if self._closed:
            raise LinkClosed(f"{self.name}: closed")
        self.send_pending()
        try:
            return os.read(self.master_fd, 65536)
        except BlockingIOError:
            pass
        except OSError as exc:
            raise LinkClosed(f"{self.name}: the board side closed ({_reason(exc)})") from exc
        if timeout_s == 0.0:
            return b""
        if self.pending_out and timeout_s is not None:
            return read_sending(self, timeout_s)    # the outbox goes out while we wait
        ready, _, _ = select.select([self.master_fd], [], [], timeout_s)
        if not ready:
            return b""
        try:
            return os.read(self.master_fd, 65536)
        except BlockingIOError:
            return b""
        except OSError as exc:
            if exc.errno in (errno.EIO, errno.EBADF):
                raise LinkClosed(f"{self.name}: the board side closed") from exc
            raise LinkClosed(f"{self.name}: {_reason(exc)}") from exc

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self.release_slave()
            os.close(self.master_fd)
