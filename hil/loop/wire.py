"""The uart0 wire into the board: bytes on their way, each with its arrival tick."""
from __future__ import annotations

import bisect

from hil.sensors.gps import ACLK_HZ, byte_schedule


class Wire:
    """The uart0 bytes on their way to the board, each with its arrival tick.

    Parameters
    ----------
    baud : int
        The line rate: byte ``k`` of a burst that starts at tick ``b`` has arrived at
        :func:`hil.sensors.gps.byte_schedule`'s tick.
    """

    def __init__(self, baud: int):
        self.baud = baud
        self.data = b""
        self.ticks: list[int] = []
        self.pos = 0            # first byte not yet handed over
        self._sorted = True     # arrival ticks non-decreasing from pos on (bisect works)
        # next_run_tick() until the queue changes: most stops come before it, and then
        # due_runs() need not look (a stop has no run to hand before that tick).
        self._next_run: int | None = None

    def add(self, data: bytes, start_tick: int, ticks: list | None = None) -> None:
        """Queue a fix's bytes, the first starting at ``start_tick``, or arriving at
        ``ticks`` if given (what is still pending stays in front)."""
        if ticks is None:
            ticks = byte_schedule(data, baud=self.baud, start_tick=start_tick, aclk_hz=ACLK_HZ)
        pending = self.ticks[self.pos:]
        # Bursts overlap only at rates too slow for a fix a second; then stay with the
        # scan until the queue has emptied.
        self._sorted = (self._sorted or not pending) and not (pending and ticks and pending[-1] > ticks[0])
        self.data = self.data[self.pos:] + data
        self.ticks = pending + ticks
        self.pos = 0
        self._next_run = self._find_next_run()

    def _arrived(self, now_tick: int) -> int:
        """End of the bytes from ``pos`` on that have arrived by ``now_tick`` (in order)."""
        if self._sorted:
            return bisect.bisect_right(self.ticks, now_tick, self.pos)
        end, ticks = self.pos, self.ticks
        while end < len(ticks) and ticks[end] <= now_tick:
            end += 1
        return end

    def due_runs(self, now_tick: int) -> list:
        """Runs of bytes to hand a lock-step board at ``now_tick``: [(start, end)].

        Bytes go over in runs that end just after a ``*`` (where an NMEA sentence's data
        ends, and where the firmware acts on it) or at the end of the burst, each at the
        arrival tick of its last byte. The board's ADC conversions thus fall between the
        same bytes as on the wire, to the tick, at a few barriers per fix.
        """
        if self._next_run is None or now_tick < self._next_run:
            return []       # the next run's last byte has not arrived: nothing to hand
        end = self._arrived(now_tick)
        start = self.pos
        if end == start:
            return []
        runs = []
        data = self.data
        star = data.find(b"*", start, end)
        while star >= 0:
            runs.append((start, star + 1))
            start = star + 1
            star = data.find(b"*", start, end)
        n = len(self.ticks)
        if end == n and start < n:
            runs.append((start, n))
        if runs:
            self.pos = runs[-1][1]
            self._next_run = self._find_next_run()
        return runs

    def due_bytes(self, now_tick: int) -> list:
        """All bytes that have arrived by ``now_tick``, as one run (a real board)."""
        end = self._arrived(now_tick)
        runs = [(self.pos, end)] if end > self.pos else []
        self.pos = end
        self._next_run = self._find_next_run()
        return runs

    def completes_fix(self, end: int) -> bool:
        """True if the run ending at ``end`` ends the last sentence queued (its ``*``)."""
        return self.data[end - 1] == 0x2A and self.data.find(b"*", end) < 0

    def next_run_tick(self) -> int | None:
        """Arrival tick of the end of the next run :meth:`due_runs` will give."""
        return self._next_run

    def run_end_ticks(self) -> list[int] | None:
        """Arrival ticks of the ends of every run :meth:`due_runs` will give, in order,
        or None while bursts overlap (a run is then due only once the bytes before it
        have arrived: only the next one is known, :meth:`next_run_tick`)."""
        if not self._sorted:
            return None
        data, ticks, n = self.data, self.ticks, len(self.ticks)
        out = []
        star = data.find(b"*", self.pos)
        while star >= 0:
            out.append(ticks[star])
            star = data.find(b"*", star + 1)
        if self.pos < n and data[n - 1] != 0x2A:
            out.append(ticks[n - 1])
        return out

    def fix_end_tick(self) -> int | None:
        """Arrival tick of the queue's last ``*``: the end of the run that completes a
        fix (:meth:`completes_fix`), None if it has been handed over."""
        star = self.data.rfind(b"*", self.pos)
        return self.ticks[star] if star >= 0 else None

    def _find_next_run(self) -> int | None:
        if self.pos >= len(self.ticks):
            return None
        star = self.data.find(b"*", self.pos)
        return self.ticks[star] if star >= 0 else self.ticks[-1]
