"""Ground-station sessions: a replayed capture, a live radio modem, a bench run.

What the three share is :class:`TelemetryFeed` (decoded items to MAVLink, with the
decoder's resyncs and the plausibility flags as status texts). What differs is the time:
a replay advances one record per second of capture time (paced by :class:`Pacer`), a
live link by the wall clock, a run by simulated time (``RunGroundStation`` is the
``on_epoch`` hook of :func:`hil.runner.run_bench`).

pymavlink is imported by :func:`open_bridge` only.
"""
from __future__ import annotations

import datetime
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hil.groundstation import GroundStationError
from hil.groundstation.attitude import IrCalibration
from hil.groundstation.clock import Clock, Pacer, SystemClock
from hil.telemetry import Calibration, PlausibilityChecker, Record, TelemetryDecoder, SECONDS_PER_DAY

TLOG_NAME = "mavlink.tlog"
"""The tlog of a run directory."""

MAX_REPLAY_GAP_S = 5
"""A replay keeps GPS-time gaps of up to this many seconds between records (lost
records); any other step (no time yet, a jump, a repeat) counts as one second."""

# MAV_SEVERITY values (MAVLink common.xml), so that this module needs no pymavlink.
SEVERITY_CRITICAL, SEVERITY_ERROR, SEVERITY_WARNING, SEVERITY_NOTICE, SEVERITY_INFO = 2, 3, 4, 5, 6


def _utc(text: str) -> datetime.datetime:
    t = datetime.datetime.fromisoformat(str(text).replace("Z", "+00:00"))
    return t.replace(tzinfo=datetime.timezone.utc) if t.tzinfo is None else t.astimezone(datetime.timezone.utc)


@dataclass
class RunContext:
    """What a run directory tells about its flight: where and when.

    Attributes
    ----------
    waypoints_lat_lon : list of (lat_deg, lon_deg)
    h_d_m : float or None
        The firmware's altitude set point (m MSL), the mission's altitude.
    start_utc : datetime or None
        UTC of the first fix.
    name : str or None
        The scenario's name.
    ground_alt_msl_m : float or None
        The ground under the flight (m MSL): the altitude of home.
    switches : list of (t_s, index)
        The waypoint switches: simulated time (s after the first fix) and the waypoint
        reached.
    """

    waypoints_lat_lon: list[tuple[float, float]] = field(default_factory=list)
    h_d_m: float | None = None
    start_utc: datetime.datetime | None = None
    name: str | None = None
    ground_alt_msl_m: float | None = None
    switches: list[tuple[float, int]] = field(default_factory=list)

    @classmethod
    def from_run_dir(cls, run_dir: str | Path) -> "RunContext | None":
        """Read ``summary.json`` (and ``properties.json``, for the ground) of ``run_dir``;
        None when there is none (not a run directory). Malformed entries are left out."""
        from hil.report.properties import read_identity
        try:
            summary = json.loads((Path(run_dir) / "summary.json").read_text())
        except (OSError, ValueError):
            return None
        if not isinstance(summary, dict):
            return None
        ctx = cls(name=str(summary["scenario"]) if summary.get("scenario") else None)
        for p in summary.get("waypoints_lat_lon") or []:
            try:
                lat, lon = float(p[0]), float(p[1])
            except (TypeError, ValueError, IndexError):
                continue
            if abs(lat) <= 90 and abs(lon) <= 180:
                ctx.waypoints_lat_lon.append((lat, lon))
        try:
            ctx.h_d_m = float(summary["h_d_m"])
        except (KeyError, TypeError, ValueError):
            pass
        try:
            ctx.start_utc = _utc(summary["start_utc_iso"])
        except (KeyError, TypeError, ValueError):
            pass
        for w in summary.get("waypoint_switches") or []:
            try:
                ctx.switches.append((float(w["t_s"]), int(w["index"])))
            except (KeyError, TypeError, ValueError):
                continue
        try:
            ctx.ground_alt_msl_m = float(read_identity(Path(run_dir))["ground_alt_msl_m"])
        except (KeyError, TypeError, ValueError):
            pass
        return ctx

    @classmethod
    def from_config(cls, cfg) -> "RunContext":
        """The same, from a bench configuration (as ``summary.json`` will say it)."""
        from hil.earth import LocalFrame
        sc = cfg.scenario
        frame = LocalFrame(sc.origin_lat_deg, sc.origin_lon_deg, 0.0)
        return cls([tuple(frame.ned_to_geodetic(n, e, 0.0)[:2]) for n, e in sc.waypoints],
                   float(cfg.firmware.h_d_m), _utc(f"{sc.start_date}T{sc.start_utc}Z"), sc.name,
                   float(sc.ground_alt_msl_m))

    def mission(self):
        """The waypoints as mission items at the altitude set point (none without one)."""
        from hil.groundstation.mavlink import MissionItem
        if self.h_d_m is None:
            return []
        return [MissionItem(lat, lon, self.h_d_m) for lat, lon in self.waypoints_lat_lon]

    def waypoint_flown_to(self, gps_time_s: float | None) -> int | None:
        """The waypoint the run was flying to at a record's GPS time (s of the UTC day),
        from the run's switches; None without a start time or a GPS time."""
        if self.start_utc is None or gps_time_s is None:
            return None
        start = self.start_utc
        t_s = (gps_time_s - (start.hour * 3600 + start.minute * 60 + start.second
                             + start.microsecond / 1e6)) % SECONDS_PER_DAY
        index = 0
        for t_switch_s, reached in self.switches:
            if t_switch_s <= t_s + 1e-6:
                index = reached
        return index + 1

    @property
    def hemispheres(self) -> tuple[str, str]:
        """(lat, lon) hemisphere of the first waypoint, for the decoder: the board sends
        unsigned degrees. N, W without waypoints (the firmware's origin)."""
        if not self.waypoints_lat_lon:
            return "N", "W"
        lat, lon = self.waypoints_lat_lon[0]
        return ("S" if lat < 0 else "N"), ("E" if lon > 0 else "W")


def telemetry_params(cal: IrCalibration, firmware=None) -> dict[str, float]:
    """The telemetry vehicle's read-only parameters: how its attitude is computed and, in
    a run, the firmware build (``[firmware]`` of the configuration)."""
    params = {"IR_VMAX_V": cal.vmax_v, "IR_VOFF_ROLL_V": cal.roll_voffset_v,
              "IR_VOFF_PITCH_V": cal.pitch_voffset_v}
    if firmware is not None:
        fw = firmware
        params.update({
            "FW_KP_ROLL": fw.kp_roll, "FW_KP_PITCH": fw.kp_pitch, "FW_KI_PITCH": fw.ki_pitch,
            "FW_MAX_BANK_DEG": fw.max_bank_deg, "FW_MAX_PITCH_DEG": fw.max_pitch_deg,
            "FW_H_D_M": fw.h_d_m, "FW_TAU_M": fw.tau_m, "FW_CHI_INF_DEG": fw.chi_inf_deg,
            "FW_VF_EXP": fw.vf_exponent, "FW_SWITCH_THR": fw.switch_threshold,
            "FW_VMAX_V": fw.vmax_v, "FW_VOFFSET_V": fw.voffset_v})
    return {k: float(v) for k, v in params.items()}


def truth_params(cfg) -> dict[str, float]:
    """The truth vehicle's read-only parameters: what the simulation was run with."""
    return {k: float(v) for k, v in {
        "SIM_SEED": cfg.scenario.seed, "SIM_DT_S": cfg.scenario.dt_s, "WIND_N_MPS": cfg.wind.north_mps,
        "WIND_E_MPS": cfg.wind.east_mps, "WIND_D_MPS": cfg.wind.down_mps, "IR_NOISE_V": cfg.ir.noise_v,
        "GPS_NOISE_M": cfg.gps.pos_noise_m}.items()}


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

    After each epoch (called as ``hook(bench, epochs_done)``) it reads the telemetry bytes
    the board sent since the last epoch from the run's ``uart0-tx.bin`` (flushed every
    epoch) and sends what they decode to; the truth at the fix instant (the epoch row); new
    firmware findings and changes of the injected faults as status texts; the waypoint
    being flown to. Then, with ``pace``, it waits on ``clock`` until the epoch's end is due
    at ``pace`` times real time. It only reads: the loop's bytes do not depend on it.

    Parameters
    ----------
    cfg : hil.config.BenchConfig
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
        if pace is not None and cfg.board.kind != "emulated":
            raise GroundStationError("--pace holds an emulated (lock-step) board to the wall clock; "
                                     "a serial board already runs in real time")
        from hil.earth import LocalFrame
        self.cfg, self.run_dir, self.clock = cfg, Path(run_dir), clock
        sc = cfg.scenario
        self.frame = LocalFrame(sc.origin_lat_deg, sc.origin_lon_deg, 0.0)
        self.context = RunContext.from_config(cfg)
        start = self.context.start_utc
        self._start_us = round(start.timestamp() * 1e6) if start is not None else 0
        self._t_s = 0.0
        # Set below when there is a MAVLink address; the hook then sends through them.
        self.bridge: Any = None
        self.feed: Any = None
        self.decoder: Any = None
        self._tx: Any = None
        self._findings_seen = 0
        self._faults = ""
        if address is not None:
            self.run_dir.mkdir(parents=True, exist_ok=True)
            cal = IrCalibration(roll_voffset_v=cfg.ir.roll_voffset_v, pitch_voffset_v=cfg.ir.pitch_voffset_v)
            self.bridge = open_bridge(
                address, self.run_dir / TLOG_NAME, clock=clock,
                stamp_us=lambda: self._start_us + round(self._t_s * 1e6), calibration=cal,
                params=telemetry_params(cal, cfg.firmware), mission=self.context.mission(),
                truth=truth_params(cfg), home_alt_msl_m=self.context.ground_alt_msl_m, sysids=sysids)
            self.feed = TelemetryFeed(self.bridge)
            self.decoder = TelemetryDecoder("auto", *self.context.hemispheres)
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
        if self._tx is None:
            self._tx = open(self.run_dir / "uart0-tx.bin", "rb")
        for item in self.decoder.feed(self._tx.read()):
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
        wps = self.cfg.scenario.waypoints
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
        if self._tx is not None:
            self._tx.close()
            self._tx = None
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
