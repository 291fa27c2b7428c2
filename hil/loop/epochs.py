"""The epoch source: on each whole second the last epoch's row is written and a new
epoch begins, with the faults acting in it named and the IR pairs' faults set."""
from __future__ import annotations

from typing import Callable

from hil.boards import BoardFailure
from hil.loop.recorder import EpochRecorder, EpochState
from hil.loop.schedule import EverySource, Stop


class EpochSource(EverySource):
    """GPS epochs' rows (epochs.csv), one a second.

    Parameters
    ----------
    steps_per_s : int
    recorder : hil.loop.recorder.EpochRecorder
    faults : hil.faults.FaultPlan
    world : hil.world.World
    summary : callable
        The interim summary.json (written now and then as epochs end).
    silent_limit : int
        Fixes in a row without a telemetry record that end the run (a silent board).
    on_end : callable
        ``on_end(epochs_done)`` after each epoch's row.
    """

    def __init__(self, steps_per_s: int, recorder: EpochRecorder, faults, world, summary: Callable[[], dict],
                 silent_limit: int, on_end: Callable[[int], None]):
        super().__init__(steps_per_s)
        self.recorder, self.faults, self.world = recorder, faults, world
        self.summary, self.silent_limit, self.on_end = summary, silent_limit, on_end

    def fire(self, stop: Stop) -> None:
        """End the last epoch's row, begin this one, name its faults, set the IR pairs'."""
        rec = self.recorder
        if rec.epoch is not None:
            self.end()
        rec.epoch = EpochState(rec.epochs_done, stop.t_s)
        rec.epoch.faults.extend(self.faults.begin_epoch(stop.t_s, self.world))

    def end(self) -> None:
        """The epoch's row; a board silent for too many fixes ends the run."""
        assert self.recorder.epoch is not None     # an epoch has begun
        index = self.recorder.epoch.index
        self.recorder.end_epoch(self.summary)
        silent = self.recorder.downlink.silent_fixes
        if silent >= self.silent_limit:
            raise BoardFailure(f"no telemetry record for {silent} fixes in a row")
        self.on_end(index + 1)
