"""The GPS source: once a second, a fix from the receiver model (with its faults) or a
burst of a recorded log, as the bytes that go onto the uart0 wire."""
from __future__ import annotations

from hil.loop.schedule import EverySource, Stop


class GpsSource(EverySource):
    """The run's GPS: due on each whole second (:func:`hil.compose.gps_source`).

    Parameters
    ----------
    receiver : hil.sensors.gps.GpsReceiver or hil.faults.FaultyReceiver
        The receiver model, in its faults.
    capture : hil.sensors.capture.CapturePlayer or None
        A recorded NMEA log played in place of the receiver model.
    observes : bool
        The receiver needs the truth of every step (its fix is older than its epoch).
    steps_per_s : int
    """

    def __init__(self, receiver, capture, observes: bool, steps_per_s: int):
        super().__init__(steps_per_s)
        self.receiver, self.capture, self.observes = receiver, capture, observes

    def fix(self, second: int, b: int, t_s: float, world) -> tuple:
        """The fix of ``second`` (at tick ``b``, ``t_s``) from the truth of ``world``:
        (its :class:`hil.sensors.gps.GpsEpoch`, its bytes, their arrival ticks or None
        for the baud rate's from ``b``)."""
        if self.capture is not None:
            # A recorded log's burst of this second (open loop), at its own ticks.
            burst, ticks = self.capture.burst(second, b)
            return self.capture.epoch(t_s, burst), b"" if burst is None else burst.payload, ticks
        s, out = world.state, world.outputs()
        gps_epoch = self.receiver.epoch(t_s, s[0], s[1], s[2], out.vn_mps, out.ve_mps, out.vd_mps)
        return gps_epoch, "".join(gps_epoch.sentences).encode("ascii"), None

    def observe(self, t_s: float, world) -> None:
        """The truth at ``t_s``, for a receiver whose fixes are older than their epoch."""
        s, out = world.state, world.outputs()
        self.receiver.observe(t_s, s[0], s[1], s[2], out.vn_mps, out.ve_mps, out.vd_mps)

    def attach(self, world, writer, recorder, pacing) -> None:
        """What the fix is made from and goes to: the world's truth, the NMEA log, the
        epoch's row, the wire (:meth:`hil.loop.pacing.LockStep.fix_made`)."""
        self.world, self.writer, self.recorder, self.pacing = world, writer, recorder, pacing

    def fire(self, stop: Stop) -> None:
        """Make the fix of this second and queue its bytes on the wire from the boundary."""
        world, rec = self.world, self.recorder
        epoch = rec.epoch
        gps_epoch, data, ticks = self.fix(stop.k // self.period_steps, stop.tick, stop.t_s, world)
        epoch.gps = gps_epoch
        epoch.fix_sent = bool(gps_epoch.sentences) and gps_epoch.fix_valid
        for sentence in gps_epoch.sentences:
            self.writer.nmea(sentence)
        s = world.state
        rec.rows.monitor.update(stop.t_s, s[0], s[1])
        epoch.truth = rec.rows.truth_at_fix()
        self.pacing.fix_made(data, stop.tick, ticks)
