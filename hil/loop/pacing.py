"""How time and bytes reach the board: two strategies of equal standing.

:class:`LockStep` moves the board's clock with ``T`` lines and waits on ``S`` barriers
(through :class:`hil.loop.exchange.BoardExchange`), so nothing depends on the wall
clock and steps with nothing due between them may be integrated in one call.
:class:`RealTime` lets the board keep its own clock: bytes go when they arrive, and
after each step the loop waits for that step's wall-clock end and reads what came.

Each keeps the uart0 wire (:class:`hil.loop.wire.Wire`: the bytes on their way, with
their arrival ticks). The loop speaks to either through the same calls (:meth:`boot`,
:meth:`fix_made`, :meth:`due_runs`, :meth:`hand_run`, :meth:`hand_lines`, :meth:`send`,
:meth:`answer`, :meth:`finish`), each of which does something in both.
"""
from __future__ import annotations

from array import array

from hil.boards import BoardHandle, Collected
from hil.link import io_protocol as iop
from hil.loop.exchange import BoardExchange
from hil.loop.wire import Wire
from hil.sensors.gps import ACLK_HZ


class LockStep:
    """A board whose clock is the host's.

    Parameters
    ----------
    board : BoardHandle
    write_ahead : bool
        See :class:`hil.loop.exchange.BoardExchange`.
    """

    #: Several physics steps may run in one call.
    batch = True
    #: No wall-clock figures: the board's time is what the loop says it is.
    lateness_s: tuple | array = ()

    def __init__(self, board: BoardHandle, baud: int, write_ahead: bool = True):
        self.board = board
        self.wire = Wire(baud)
        self.exchange = BoardExchange(board, write_ahead)

    def boot(self, voltages_v: tuple, boot_s: float) -> Collected | None:
        """Power the board on on the bench, level and still, for ``boot_s``: its start-up
        calibration is done before the first fix."""
        if boot_s <= 0:
            return None
        ex = self.exchange
        # Before t = 0: the board's clock stays that far ahead of the loop's ticks.
        lines = [iop.voltages_line(*voltages_v), iop.ticks_line(round(boot_s * ACLK_HZ))]
        ordinal = ex.barrier(lines)
        ex.send(lines, hold=False)
        return ex.answer(ordinal)

    def due_runs(self, until_tick: int) -> list:
        """The runs of uart0 bytes due by ``until_tick``: each ends at a ``*``."""
        return self.wire.due_runs(until_tick)

    def fix_made(self, data: bytes, start_tick: int, ticks: list | None) -> None:
        """A fix's bytes onto the wire from ``start_tick`` (or at ``ticks``), and written
        ahead to the board."""
        self.wire.add(data, start_tick, ticks)
        self.exchange.fix_made(data)

    def hand_run(self, data: bytes, end_tick: int, lines: list) -> int:
        """Hand over a run of uart0 bytes that has arrived at ``end_tick``; returns its
        barrier's ordinal."""
        ex = self.exchange
        ex.release(data)
        ex.clock_to(end_tick, lines)
        return ex.barrier(lines)

    def hand_lines(self, tick: int, lines: list, new: list, barrier: bool = False) -> int | None:
        """io lines ``new`` that act at ``tick``, with a barrier after them if asked."""
        ex = self.exchange
        ex.clock_to(tick, lines)
        lines.extend(new)
        return ex.barrier(lines) if barrier else None

    def send(self, lines: list, urgent: bool) -> None:
        """io lines; those that need no answer wait for the next write (docs/bench.md)."""
        self.exchange.send(lines, hold=not urgent)

    def answer(self, ordinal: int | None, idle, end_s: float) -> Collected | None:
        """The board's answer to barrier ``ordinal`` (``idle`` runs while it works), or
        None when the step set no barrier to wait for (the step ends at ``end_s``: the
        board's time is what the loop says it is)."""
        if ordinal is None:
            return None
        return self.exchange.answer(ordinal, idle)

    def finish(self, end_tick: int) -> Collected:
        """Bring the board to the end time and collect whatever it still had to say."""
        return self.exchange.finish(end_tick)


class RealTime:
    """A board with its own clock.

    Parameters
    ----------
    board : BoardHandle
    clock : object with ``monotonic()`` and ``sleep(s)``
    wall_start : float
        ``clock.monotonic()`` at t = 0.
    """

    batch = False

    def __init__(self, board: BoardHandle, baud: int, clock, wall_start: float):
        self.board, self.clock, self.wall_start = board, clock, wall_start
        self.wire = Wire(baud)
        #: How late each step boundary was reached (s); compact, for the timing figures.
        self.lateness_s = array("d")

    def boot(self, voltages_v: tuple, boot_s: float) -> Collected:
        """A real board says what it has (its calibration packet, if it just started)."""
        return self.board.collect()

    def due_runs(self, until_tick: int) -> list:
        """All uart0 bytes that have arrived by ``until_tick``, as one run."""
        return self.wire.due_bytes(until_tick)

    def fix_made(self, data: bytes, start_tick: int, ticks: list | None) -> None:
        """A fix's bytes onto the wire, each to be written when it arrives."""
        self.wire.add(data, start_tick, ticks)

    def hand_run(self, data: bytes, end_tick: int, lines: list) -> None:
        """uart0 bytes go onto the wire as they arrive."""
        self.board.send_uart0(data)

    def hand_lines(self, tick: int, lines: list, new: list, barrier: bool = False) -> None:
        """io lines act when they come: no clock to move, no barrier to set."""
        lines.extend(new)

    def send(self, lines: list, urgent: bool) -> None:
        self.board.send_io_lines(lines)

    def answer(self, ordinal: int | None, idle, end_s: float) -> Collected:
        """What the board sent by the step's end ``end_s``: the loop sleeps to its
        wall-clock time (noting how late it got there), then reads."""
        delay = self.wall_start + end_s - self.clock.monotonic()
        if delay > 0:
            self.clock.sleep(delay)
        self.lateness_s.append(max(0.0, -delay))
        return self.board.collect()

    def finish(self, end_tick: int) -> Collected:
        """What the board sent after the last step."""
        return self.board.collect()
