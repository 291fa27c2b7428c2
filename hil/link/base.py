"""The one interface every serial link of the bench implements.

A link is a full-duplex byte pipe: a pty, a real port (or any pyserial URL), or an
in-memory pair. The bench never cares which: it writes bytes, and it reads what has
arrived, waiting at most a wall-clock timeout so that a dead board is noticed. The
timeout is a watchdog, never simulated time.

Writing never waits. A lock-step board takes uart0 bytes only at its barriers, so a
host that waited for a full pty buffer to drain before sending the barrier would wait
forever (docs/robustness.md). What the far end does not take at once is kept in the
link's outbox and goes out at the next read, or while :func:`read_sending` waits.
"""
from __future__ import annotations

import abc
import select
import time


class LinkError(Exception):
    """A link could not be opened or failed while in use."""


class LinkClosed(LinkError):
    """The far end of the link went away (process exited, port unplugged, pty closed)."""


class Link(abc.ABC):
    """A byte pipe to the board.

    Subclasses implement :meth:`write_some`, :meth:`read` and :meth:`close`; ``name`` is
    what error messages call the link (``uart0 (/dev/pts/4)``).
    """

    name: str = "link"
    #: Bytes written but not yet taken by the far end, oldest first.
    _outbox: bytearray | None = None

    def write(self, data: bytes) -> None:
        """Send ``data`` without waiting: what the far end does not take now is queued
        and goes, in order, before anything written later. Raise :class:`LinkClosed` if
        the far end is gone."""
        if not data:
            return
        if self._outbox:
            self._outbox += data
            self.send_pending()
            return
        n = self.write_some(data)
        if n < len(data):
            self._outbox = bytearray(memoryview(data)[n:])

    def send_pending(self) -> None:
        """Send as much of the outbox as the far end takes now (never waits)."""
        while self._outbox:
            with memoryview(self._outbox) as view:   # no copy of a long outbox per write
                n = self.write_some(view)
            if n == 0:
                return
            del self._outbox[:n]

    @property
    def pending_out(self) -> int:
        """Bytes written but not yet taken by the far end."""
        return len(self._outbox) if self._outbox else 0

    def drop_pending(self) -> int:
        """Forget the bytes not yet sent (a renewed board must not get the old run's);
        returns how many."""
        n = self.pending_out
        self._outbox = None
        return n

    @abc.abstractmethod
    def write_some(self, data: bytes | memoryview) -> int:
        """Send what the far end takes now of ``data`` without waiting; return the count.

        Raises
        ------
        LinkClosed
            The far end is gone.
        """

    @abc.abstractmethod
    def read(self, timeout_s: float | None = 0.0) -> bytes:
        """Return the bytes that have arrived, waiting up to ``timeout_s`` for the first.

        Parameters
        ----------
        timeout_s : float or None
            Wall-clock seconds to wait when nothing is pending; 0 polls, None waits
            forever. Returns ``b""`` on timeout.
        """

    @abc.abstractmethod
    def close(self) -> None:
        """Release the link; further use raises :class:`LinkClosed`."""

    def fileno(self) -> int | None:
        """File descriptor for ``select``, or None if the link has none."""
        return None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name}>"


def read_sending(link: Link, timeout_s: float, also: tuple = (), clock=time) -> bytes:
    """``link.read(timeout_s)`` that meanwhile sends the outboxes of ``link`` and of the
    links in ``also`` as their far ends take them.

    This is how a lock-step host delivers a uart0 run longer than the pty buffer: the
    board drains uart0 while it works on the barrier, and the rest follows.

    Parameters
    ----------
    link : Link
        The link to read.
    timeout_s : float
        Wall-clock seconds to wait at most for the first byte on ``link``.
    also : tuple of Link
        Other links whose queued bytes should go out while waiting.
    clock : object with ``monotonic()``
    """
    deadline = clock.monotonic() + timeout_s
    while True:
        for other in (link, *also):
            other.send_pending()
        senders = [w for x in (link, *also) if x.pending_out and (w := x.fileno()) is not None]
        fd = link.fileno()
        remaining = deadline - clock.monotonic()
        if not senders or fd is None or remaining <= 0:
            return link.read(max(remaining, 0.0))
        readable, _, _ = select.select([fd], senders, [], remaining)
        if readable:
            return link.read(0.0)
