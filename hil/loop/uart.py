"""The uart0 source: the GPS bytes that have arrived at the board's RX pin, handed over
in runs that end at a ``*`` (:class:`hil.loop.wire.Wire`), each with its barrier."""
from __future__ import annotations

from hil.loop.schedule import AtTick, Source, StepClock, Stop


class UartSource(Source):
    """uart0 bytes into the board, due when the wire's next run has arrived.

    Parameters
    ----------
    pacing : hil.loop.pacing.LockStep or hil.loop.pacing.RealTime
        Keeps the wire.
    clock : hil.loop.schedule.StepClock
    wire_faults : hil.faults.WireFaults or None
        What the bytes meet on their way.
    writer : hil.report.writer.RunWriter
        uart0-rx.bin gets the bytes as the board gets them.
    """

    def __init__(self, pacing, clock: StepClock, wire_faults, writer):
        self.pacing, self.wire_faults, self.writer = pacing, wire_faults, writer
        self.when = AtTick(lambda k: pacing.wire.next_run_tick(), clock)

    def hand_until(self, stop: Stop, until_tick: int) -> None:
        """Hand over the runs due by ``until_tick`` (a pilot edge's tick comes between)."""
        wire = self.pacing.wire
        for start, end in self.pacing.due_runs(until_tick):
            data = wire.data[start:end]
            if self.wire_faults is not None:
                data = self.wire_faults.to_board(stop.t_s, data)
            self.writer.uart0_rx(data)
            # The fix's last sentence complete: the loop waits for what the board makes of it.
            stop.run(data, wire.ticks[end - 1], wire.data[end - 1] == 0x2A, wire.completes_fix(end))

    def fire(self, stop: Stop) -> None:
        self.hand_until(stop, stop.tick)
