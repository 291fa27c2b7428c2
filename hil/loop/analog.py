"""The analog source: the voltages on the board's ADC inputs (IR pairs, pressure) as
``V`` lines, every ``1 / ir.update_hz`` s."""
from __future__ import annotations

from hil.link import io_protocol as iop
from hil.loop.schedule import EverySource, Stop


class AnalogSource(EverySource):
    """``V`` updates; passive: it only reads the state."""

    active = False

    def __init__(self, period_steps: int, world):
        super().__init__(period_steps)
        self.world = world

    def fire(self, stop: Stop) -> None:
        stop.add_lines(stop.tick, [iop.voltages_line(*self.world.adc_voltages())])
