"""The pilot source: the F2012's line edges (hil/pilot) at their own ticks, between the
uart0 runs before and after them; the pilot moves the sticks and the override window's
figures are sampled at every boundary the loop stops at."""
from __future__ import annotations

from hil.link import io_protocol as iop
from hil.loop.schedule import AtTick, Source, StepClock, Stop
from hil.loop.uart import UartSource
from hil.pilot import PILOT_PIN


class PilotSource(Source):
    """Due at the session's next edge, switch change or RC frame.

    Parameters
    ----------
    session : hil.pilot.session.PilotSession
    world : hil.world.World
    uart : UartSource
        The runs due before an edge go first.
    clock : hil.loop.schedule.StepClock
    """

    def __init__(self, session, world, uart: UartSource, clock: StepClock):
        self.session, self.world, self.uart = session, world, uart
        sps = clock.steps_per_s
        self.when = AtTick(lambda k: session.next_tick(clock.tick(k), k / sps), clock)

    def boot_lines(self) -> list:
        """The line's level before the first fix, for the board at boot."""
        return [iop.digital_line(*PILOT_PIN, self.session.boot_level())]

    def stops_every(self) -> bool:
        return True

    def fire(self, stop: Stop) -> None:
        for edge in self.session.hand_over(stop.tick, stop.t_s, self.world):
            self.uart.hand_until(stop, edge.tick - 1)
            # The board's answer to the edge (the override's DAC writes) acts from the
            # next boundary, as a fix's does: the loop waits for the last barrier sent.
            stop.add_lines(edge.tick, [iop.digital_line(*PILOT_PIN, edge.level)], awaited=True)
