"""The uart0 source: the GPS bytes that have arrived at the board's RX pin, handed over
in runs that end at a ``*`` (:class:`hil.loop.wire.Wire`), each with its barrier."""
from __future__ import annotations

from hil.loop.schedule import AtTick, Source, StepClock, Stop


class UartSource(Source):
    """uart0 bytes into the board, due when the wire's next run has arrived; active only
    at the run that completes a fix (the loop awaits the board's answer to it: the
    other runs' barriers are acknowledged in passing, so the airframe is integrated
    through them), and at every run while bursts overlap.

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

    active = False

    def __init__(self, pacing, clock: StepClock, wire_faults, writer):
        self.pacing, self.wire_faults, self.writer, self.clock = pacing, wire_faults, writer, clock
        self.when = AtTick(lambda k: pacing.wire.next_run_tick(), clock)

    def next_active(self, k: int) -> int | None:
        wire = self.pacing.wire
        if wire.run_end_ticks() is None:
            return self.when.next_step(k)
        tick = wire.fix_end_tick()
        return None if tick is None else max(k + 1, self.clock.first_step_at(tick))

    def passive_steps(self, k: int, end: int) -> list[int]:
        """The boundaries of the runs before ``end`` (the fix's last run's or later)."""
        first_step_at = self.clock.first_step_at
        steps = (max(k + 1, first_step_at(tick)) for tick in self.pacing.wire.run_end_ticks() or ())
        return [step for step in steps if step < end]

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
