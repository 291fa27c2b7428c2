"""An in-process link pair: host and board in one process (``board.link = "memory"``,
hil/link/inprocess.py, and tests)."""
from __future__ import annotations

import collections
from typing import Callable

from hil.link.base import Link, LinkClosed


class MemoryLink(Link):
    """One end of an in-memory pipe; make both ends with :meth:`pair`.

    Reads never block: with no thread on the other side there is nothing to wait for,
    so a read that would wait returns ``b""`` and the caller's watchdog decides.
    """

    def __init__(self, name: str = "memory"):
        self.name = name
        self._inbox: collections.deque[bytes] = collections.deque()
        self.peer: MemoryLink | None = None
        self.closed = False
        #: Optional callable run when bytes arrive, so a board model can react at once.
        self.on_receive: Callable[[], None] | None = None

    @classmethod
    def pair(cls, name: str = "memory") -> tuple["MemoryLink", "MemoryLink"]:
        """Return (host end, board end)."""
        a, b = cls(f"{name} host end"), cls(f"{name} board end")
        a.peer, b.peer = b, a
        return a, b

    def write_some(self, data: bytes | memoryview) -> int:
        """Deliver all of ``data`` at once (an in-memory pipe is never full)."""
        if self.closed or self.peer is None or self.peer.closed:
            raise LinkClosed(f"{self.name}: the other end is closed")
        if data:
            self.peer._inbox.append(bytes(data))
            if self.peer.on_receive is not None:
                self.peer.on_receive()
        return len(data)

    def read(self, timeout_s: float | None = 0.0) -> bytes:
        if self.closed:
            raise LinkClosed(f"{self.name}: closed")
        if not self._inbox:
            if self.peer is None or self.peer.closed:
                raise LinkClosed(f"{self.name}: the other end is closed")
            return b""
        data = b"".join(self._inbox)
        self._inbox.clear()
        return data

    def close(self) -> None:
        self.closed = True
