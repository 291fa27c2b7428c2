"""The states source: a states.csv row every ``1 / output.states_rate_hz`` s."""
from __future__ import annotations

from hil.loop.schedule import EverySource, Stop


class StatesSource(EverySource):
    """states.csv rows (:class:`hil.loop.recorder.StatesLog`); passive: it only reads the state."""

    active = False

    def __init__(self, period_steps: int, states):
        super().__init__(period_steps)
        self.states = states

    def fire(self, stop: Stop) -> None:
        self.states.add(stop.t_s)
