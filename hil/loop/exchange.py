"""The board exchange: the one place that moves a lock-step board's clock (``T``) and
sets its barriers (``S``), and the only one that knows which barrier is which.

On the wire a barrier ``S n`` names the uart0 byte count the board must have taken, so
two barriers with no uart0 bytes between them (a pilot line edge after a run, a run a
fault emptied) carry the same number. The board answers barriers in the order it gets
them, one ack each, so the exchange numbers them by that order: :meth:`barrier` returns
the barrier's ordinal, and :meth:`answer` waits for the ack with that ordinal. The wire
stays revision 1 of docs/io-protocol.md (which a real bridge speaks, and whose lines
io.log records): the ordinal needs nothing from the board.
"""
from __future__ import annotations

from collections import deque

from hil.boards import BoardHandle, Collected
from hil.link import io_protocol as iop


class BoardExchange:
    """T and S for one run of a lock-step board.

    Parameters
    ----------
    board : BoardHandle
    write_ahead : bool
        uart0 bytes go onto the wire as soon as a fix is made (the board takes them only
        up to a barrier's count); False when a fault alters them on the way, so each run
        is written as it is handed over.
    """

    def __init__(self, board: BoardHandle, write_ahead: bool = True):
        self.board = board
        self.write_ahead = write_ahead
        self.board_tick = 0       # the board's clock, as far as T lines have moved it
        self.released = 0         # uart0 bytes handed over (what S counts)
        self._sent = 0            # barriers sent; the next one's ordinal
        self._pending: deque[tuple[int, int]] = deque()   # (ordinal, count) not yet acked

    def clock_to(self, tick: int, lines: list) -> None:
        """Add the ``T`` line that brings the board's clock to ``tick`` (if it is behind)."""
        if tick > self.board_tick:
            lines.append(iop.ticks_line(tick - self.board_tick))
            self.board_tick = tick

    def barrier(self, lines: list) -> int:
        """Add an ``S`` barrier after the uart0 bytes handed over so far; its ordinal."""
        lines.append(iop.sync_line(self.released))
        ordinal = self._sent
        self._pending.append((ordinal, self.released))
        self._sent += 1
        return ordinal

    def fix_made(self, data: bytes) -> None:
        """A fix's bytes, as they are made: written ahead in one write (when allowed). The
        last second's held lines share that write; a second without bytes sends them
        now, so that they never pile up over a silence."""
        if not data:
            self.board.send_io_lines([])
        elif self.write_ahead:
            self.board.send_uart0(data)

    def release(self, data: bytes) -> None:
        """Hand over a run of uart0 bytes (written now unless written ahead)."""
        if not self.write_ahead:
            self.board.send_uart0(data)
        self.released += len(data)

    def send(self, lines: list, hold: bool) -> None:
        """io lines; ``hold``: they need no answer and may share the next write."""
        self.board.send_io_lines(lines, hold=hold)

    def answer(self, ordinal: int, idle=None, log: bool = True) -> Collected:
        """The board's lines up to the ack of barrier ``ordinal`` (``idle`` runs while it
        works); the acks of earlier barriers are taken in passing."""
        acks = ordinal - self._pending[0][0] + 1
        got = self.board.collect(acks=acks, idle=idle, log=log)
        for _ in range(acks):
            self._pending.popleft()
        return got

    def finish(self, end_tick: int) -> Collected:
        """Bring the board to ``end_tick`` and collect what it still had to say: up to the
        first barrier after which it had taken every uart0 byte (as revision 1's ``S n``
        names it). The acks still owed after that are taken unlogged, so that a board
        renewed for another run starts with none."""
        lines: list = []
        self.clock_to(end_tick, lines)
        last = self.barrier(lines)
        self.send(lines, hold=False)
        covering = next(o for o, count in self._pending if count >= self.released)
        got = self.answer(covering)
        if self._pending:
            self.answer(last, log=False)
        return got
