"""Ground-station sessions: a replayed capture, a live radio modem, a bench run.

What the three share is :class:`TelemetryFeed` (decoded items to MAVLink, with the
decoder's resyncs and the plausibility flags as status texts). What differs is the time:
a replay advances one record per second of capture time (paced by :class:`Pacer`), a
live link by the wall clock, a run by simulated time (``RunGroundStation`` is the
``on_epoch`` hook of :func:`hil.runner.run_bench`).

pymavlink is imported by :func:`open_bridge` only.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from hil.groundstation import GroundStationError
from hil.groundstation.attitude import IrCalibration
from hil.groundstation.clock import Clock, Pacer, SystemClock
from hil.groundstation.context import RunContext, RunSetup
from hil.telemetry import Calibration, PlausibilityChecker, Record, SECONDS_PER_DAY

TLOG_NAME = "mavlink.tlog"
"""The tlog of a run directory."""

MAX_REPLAY_GAP_S = 5
"""A replay keeps GPS-time gaps of up to this many seconds between records (lost
records); any other step (no time yet, a jump, a repeat) counts as one second."""

# MAV_SEVERITY values (MAVLink common.xml), so that this module needs no pymavlink.
SEVERITY_CRITICAL, SEVERITY_ERROR, SEVERITY_WARNING, SEVERITY_NOTICE, SEVERITY_INFO = 2, 3, 4, 5, 6


def telemetry_params(cal: IrCalibration, firmware_params: dict[str, float] | None = None) -> dict[str, float]:
    """The telemetry vehicle's read-only parameters: how its attitude is computed and, in
    a run, the firmware build (:attr:`RunSetup.firmware_params`)."""
    params = {"IR_VMAX_V": cal.vmax_v, "IR_VOFF_ROLL_V": cal.roll_voffset_v,
              "IR_VOFF_PITCH_V": cal.pitch_voffset_v, **(firmware_params or {})}
    return {k: float(v) for k, v in params.items()}


def open_bridge(address: str, tlog_path: Path, *, clock: Clock, stamp_us, calibration: IrCalibration,
                params: dict[str, float], mission=(), truth: dict[str, float] | None = None,
                home_alt_msl_m: float | None = None, sysids: tuple[int, int] | None = None):
    """Open the MAVLink link (imports pymavlink) and the vehicles on it (system ids
    ``sysids``, telemetry and truth; default 1 and 2).

    Raises
    ------
    GroundStationError
        Bad address, a port that cannot be opened, an unwritable tlog.
    """
    from hil.groundstation.mavlink import TELEMETRY_SYSID, TRUTH_SYSID, MavlinkBridge, MavlinkLink
    sysids = sysids or (TELEMETRY_SYSID, TRUTH_SYSID)
    link = MavlinkLink(address, tlog_path, stamp_us, sysids[0])
    return MavlinkBridge(link, clock, calibration, params, list(mission), truth, home_alt_msl_m, sysids)


class ReplayTime:
    """Session time of the items of a capture being replayed: one second per record,
    or the GPS-time step between records when it is 1..MAX_REPLAY_GAP_S seconds."""

    def __init__(self):
        self.t_s = 0.0
        self._last: Record | None = None

    def of(self, item) -> float:
        if isinstance(item, Record):
            prev, self._last = self._last, item
            if prev is not None:
                step = 1
                if prev.gps_time_s is not None and item.gps_time_s is not None:
                    dt = (item.gps_time_s - prev.gps_time_s) % SECONDS_PER_DAY
                    step = dt if 1 <= dt <= MAX_REPLAY_GAP_S else 1
                self.t_s += step
        return self.t_s


class TelemetryFeed:
    """Decoded items to a :class:`~hil.groundstation.mavlink.MavlinkBridge`.

    Besides each record and the calibration, the ground station's message log gets the
    bytes the decoder skipped before an item and the plausibility flags of a record. With
    a run's ``context`` (a capture in its run directory), the waypoint flown to at each
    record's time goes out as the mission's progress.
    """

    def __init__(self, bridge, context: RunContext | None = None):
        self.bridge = bridge
        self.context = context
        self.checker = PlausibilityChecker()
        self._end = 0     # stream offset just past the last item

    def item(self, item: Record | Calibration, t_s: float, flags: tuple[str, ...] | None = None) -> None:
        gap = item.offset - self._end
        if gap > 0:
            self.bridge.statustext(f"telemetry: {gap} bytes rejected before byte {item.offset}",
                                   SEVERITY_WARNING)
        self._end = max(self._end, item.offset + len(item.raw))
        if isinstance(item, Calibration):
            self.bridge.calibration_packet(item, t_s)
            return
        if flags is None:
            flags = self.checker.check(item)
        self.bridge.record(item, t_s)
        if self.context is not None:
            flown_to = self.context.waypoint_flown_to(item.gps_time_s)
            if flown_to is not None:
                self.bridge.mission_progress(flown_to)
        if flags:
            self.bridge.statustext(f"record at byte {item.offset} implausible: {', '.join(flags)}",
                                   SEVERITY_NOTICE)


class RunGroundStation:
    """``hil run``'s ``on_epoch`` hook: MAVLink of every epoch and pacing for watching.

    After each epoch (called as ``hook(bench, epochs_done)``) it sends what the loop's
    downlink decoded in that epoch (``bench.recorder.downlink``, the run's one decoding of
    the board's uart0 TX: records and calibration packets, with the bytes rejected
    between them); the truth at the fix instant (the epoch row); new firmware findings and
    changes of the injected faults as status texts; the waypoint being flown to. Then,
    with ``pace``, it waits on ``clock`` until the epoch's end is due at ``pace`` times
    real time. It only reads: the loop's bytes do not depend on it.

    Parameters
    ----------
    cfg : hil.config.BenchConfig
        Turned into a :class:`RunSetup` by :func:`hil.compose.ground_station`.
    run_dir : Path
    address : str or None
        pymavlink address for MAVLink out (None: pacing only); the tlog is
        ``run_dir/mavlink.tlog``.
    pace : float or None
        Real-time factor to hold the run to (1 = real time); None: as fast as it goes.
    clock : Clock
    sysids : (int, int) or None
        System ids of the telemetry and the truth vehicle (default 1, 2).
    """

    def __init__(self, cfg, run_dir: str | Path, address: str | None = None, pace: float | None = None,
                 clock: Clock = SystemClock(), sysids: tuple[int, int] | None = None):
        from hil import compose
        setup: RunSetup = compose.ground_station(cfg)
        if pace is not None and not setup.paced:
            raise GroundStationError("--pace holds an emulated (lock-step) board to the wall clock; "
                                     "a serial board already runs in real time")
        from hil.earth import LocalFrame
        self.run_dir, self.clock = Path(run_dir), clock
        self.waypoints_ne_m = setup.waypoints_ne_m
        self.frame = LocalFrame(*setup.origin_lat_lon_deg, 0.0)
        self.context = setup.context
        start = self.context.start_utc
        self._start_us = round(start.timestamp() * 1e6) if start is not None else 0
        self._t_s = 0.0
        # Set below when there is a MAVLink address; the hook then sends through them.
        self.bridge: Any = None
        self.feed: Any = None
        self._findings_seen = 0
        self._faults = ""
        if address is not None:
            self.run_dir.mkdir(parents=True, exist_ok=True)
            cal = setup.calibration
            self.bridge = open_bridge(
                address, self.run_dir / TLOG_NAME, clock=clock,
                stamp_us=lambda: self._start_us + round(self._t_s * 1e6), calibration=cal,
                params=telemetry_params(cal, setup.firmware_params), mission=self.context.mission(),
                truth=setup.truth_params, home_alt_msl_m=self.context.ground_alt_msl_m, sysids=sysids)
            self.feed = TelemetryFeed(self.bridge)
        self.pacer = Pacer(pace, clock, idle=self._service) if pace is not None else None

    def _service(self) -> None:
        if self.bridge is not None:
            self.bridge.service(self._t_s)

    def __call__(self, bench, epochs_done: int) -> None:
        if self.bridge is not None:
            self._send_epoch(bench)
        if self.pacer is not None:
            self.pacer.wait_until(float(epochs_done))

    def _send_epoch(self, bench) -> None:
        row = bench.last_epoch_row
        row = row._asdict() if hasattr(row, "_asdict") else row
        self._t_s = t_s = float(row["t_s"])
        for item in bench.recorder.downlink.last_epoch_items:
            self.feed.item(item, t_s)
        self._send_truth(row, bench.fix_truth)
        self._send_nav(row)
        for f in bench.findings[self._findings_seen:]:
            self.bridge.statustext(f"firmware: {f['kind']} in {f['where']} at t = {f['t_s']:g} s",
                                   SEVERITY_WARNING)
        self._findings_seen = len(bench.findings)
        faults = row.get("faults") or ""
        if faults != self._faults:
            self.bridge.statustext(f"faults now: {faults.replace(';', ', ')}" if faults else "faults: none now",
                                   SEVERITY_NOTICE)
            self._faults = faults
        if row.get("waypoint_index") is not None:
            # waypoint_index is the leg being flown: its end is the waypoint flown to.
            self.bridge.mission_progress(row["waypoint_index"] + 1)
        self.bridge.service(t_s)

    def _send_truth(self, row: dict, fix: dict) -> None:
        """The truth vehicle at the fix instant: the epoch row's position and attitude, the
        bench's ``fix_truth`` (heading, airspeed, body rates, velocity) for the rest."""
        lat, lon, _ = self.frame.flat_earth_to_geodetic(row["north_m"], row["east_m"], 0.0)
        self.bridge.truth(row["t_s"], lat, lon, row["alt_msl_m"], fix["vn_mps"], fix["ve_mps"], fix["vd_mps"],
                          math.radians(row["phi_deg"]), math.radians(row["theta_deg"]), fix["psi_rad"],
                          fix["airspeed_mps"], (fix["p_rad_s"], fix["q_rad_s"], fix["r_rad_s"]))

    def _send_nav(self, row: dict) -> None:
        """NAV_CONTROLLER_OUTPUT: the firmware's last commands (telemetry), the bench's
        waypoint monitor for the rest (desired course, waypoint, cross-track to the leg)."""
        index = row.get("waypoint_index")
        if index is None:
            return
        wps = self.waypoints_ne_m
        n, e = wps[min(int(index) + 1, len(wps) - 1)]
        dn, de = n - row["north_m"], e - row["east_m"]

        def value(key: str) -> float:
            v = row.get(key)
            return math.nan if v is None else float(v)
        self.bridge.nav_controller(value("roll_cmd_tlm_deg"), value("pitch_cmd_tlm_deg"),
                                   value("course_desired_deg"), math.degrees(math.atan2(de, dn)),
                                   math.hypot(dn, de), value("alt_desired_m") - row["alt_msl_m"],
                                   value("cross_track_m"))

    def close(self, result=None) -> None:
        """End of the run: its outcome as a status text, the link and the tlog closed.

        ``result`` is the :class:`~hil.runner.RunResult`, or a string (interrupted)."""
        if self.bridge is None:
            return
        if isinstance(result, str) or result is None:
            text, severity = f"run ended: {result or 'interrupted'}", SEVERITY_WARNING
        elif result.error:
            text, severity = f"run failed: {result.error.splitlines()[0]}", SEVERITY_CRITICAL
        else:
            passed = result.summary.get("passed")
            text, severity = f"run complete: {'PASSED' if passed else 'FAILED'}", \
                SEVERITY_INFO if passed else SEVERITY_ERROR
        self.bridge.close(text, severity)
        self.bridge = None
