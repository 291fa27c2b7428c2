"""The epoch recorder: what the run writes as it goes and what it reports at the end.

It owns the states rows (typed, :class:`hil.loop.rows.StateRow`), the epoch rows, the
downlink's tally (telemetry records, calibration packets, the uart0 TX hash), the
firmware's findings, the pattern figures and the :class:`FlightResult`. The loop tells
it what happened (a fix made, bytes from the board, an epoch ended); it never talks to
the board.
"""
from __future__ import annotations

import hashlib
import math
import re
from array import array
from dataclasses import dataclass, field

import numpy as np

from hil.envelope import EnvelopeMonitor
from hil.loop.params import RecorderParams
from hil.loop.rows import StateRow
from hil.report.summary import FlightResult, PatternStats
from hil.report.writer import EpochRow
from hil.telemetry import Calibration, PositionLog, Record, TelemetryDecoder

#: Wall-clock seconds at least between two interim summaries (every 10 epochs otherwise).
INTERIM_SUMMARY_S = 1.0


@dataclass
class EpochState:
    """What one GPS epoch collected, for its epochs.csv row."""
    index: int
    t_s: float
    fix_sent: bool = False
    gps: object = None
    faults: list = field(default_factory=list)
    truth: dict = field(default_factory=dict)


#: `` at FILE:LINE`` ending a finding's text.
_SOURCE_AT = re.compile(r" at (\S+):(\d+)$")


class Findings:
    """The firmware's findings (``E`` lines): once it starts, the firmware repeats the
    same undefined operation at every fix, so one entry per run of fixes in a row, with
    its count and the time of the last."""

    def __init__(self):
        self.entries: list[dict] = []
        self._open: dict = {}
        self.in_epoch = 0           # findings since the last epoch row

    def add(self, t_s: float, text: str) -> None:
        kind, _, where = text.partition(" in ")
        self.in_epoch += 1
        t = round(t_s, 3)
        entry = self._open.get((kind, where))
        if entry is not None and t_s - entry["last_t_s"] <= 1.5:
            entry["count"] += 1
            entry["last_t_s"] = t
            return
        entry = {"t_s": t, "kind": kind, "where": where, "count": 1, "last_t_s": t}
        at = _SOURCE_AT.search(where)
        if at:          # a native board's finding names the C source line (docs/native-board.md)
            entry["file"], entry["line"] = at.group(1), int(at.group(2))
        self.entries.append(entry)
        self._open[(kind, where)] = entry


class Downlink:
    """The board's uart0 TX as the ground station receives it, decoded once for the whole
    run: the epochs' rows, the ground station (:class:`hil.groundstation.session.RunGroundStation`),
    the track of the KML and the summary all take what it decoded, none reads
    ``uart0-tx.bin`` again.

    Parameters
    ----------
    decoder : hil.telemetry.TelemetryDecoder
        :func:`hil.compose.telemetry_decoder`.
    """

    def __init__(self, decoder: TelemetryDecoder):
        self.decoder = decoder
        self.tx_hash = hashlib.sha256()
        self.records = 0
        self.items: list[Record | Calibration] = []      # this epoch's records and calibration packets
        #: The items of the last epoch ended, for the hooks called after it.
        self.last_epoch_items: list[Record | Calibration] = []
        self.calibrations: list[dict] = []
        self.positions = PositionLog()  # every record's, for the KML's telemetry track
        self.silent_fixes = 0           # fixes in a row without a record

    def feed(self, t_s: float, data: bytes) -> list[Record]:
        """Take bytes that arrived at ``t_s``; returns the telemetry records completed."""
        self.tx_hash.update(data)
        items = self.decoder.feed(data)
        self.items.extend(items)
        out = []
        for rec in items:
            if isinstance(rec, Calibration):
                self.calibrations.append({"t_s": round(t_s, 3), "vmax_code": rec.vmax_code})
                continue
            self.positions.add(rec)
            out.append(rec)
        self.records += len(out)
        return out

    def end_epoch(self) -> list[Record]:
        """The records of the epoch ending; its items become :attr:`last_epoch_items`."""
        self.last_epoch_items, self.items = self.items, []
        return [i for i in self.last_epoch_items if isinstance(i, Record)]


class StatesLog:
    """states.csv rows, gathered during an epoch; latitude and longitude are added in
    one vectorised conversion when they are written.

    Parameters
    ----------
    world : hil.world.World
    frame : hil.earth.LocalFrame
    writer : hil.report.writer.RunWriter
    dac_v : (vmax_v, voffset_v)
        The firmware's actuate constants, to read the DAC outputs as commands.
    """

    def __init__(self, world, frame, writer, dac_v: tuple[float, float]):
        self.world, self.frame, self.writer = world, frame, writer
        self.dac_v = dac_v
        self._rows: list[StateRow] = []
        self._down_m: list[float] = []
        self._commands: tuple = (None, None)    # (DAC outputs, the commands they stand for)

    def _commanded_deg(self) -> tuple[float, float]:
        """Pitch and bank commands of the DAC outputs (deg); they hold over stretches of
        many rows, so they are converted again only when the outputs change."""
        outputs = self.world.dac_outputs_v()
        if outputs != self._commands[0]:
            self._commands = outputs, self.world.commanded_angles_deg(*self.dac_v)
        return self._commands[1]

    def add(self, t_s: float) -> None:
        """The row of the state now (at ``t_s``); nothing without the logs (no states.csv
        to read it)."""
        if not self.writer.logs:
            return
        w = self.world
        s = w.state
        out = w.outputs()
        pitch_cmd, roll_cmd = self._commanded_deg()
        deg = math.degrees
        c = w.controls
        self._rows.append(StateRow(
            t_s=t_s, north_m=s[0], east_m=s[1], alt_msl_m=w.alt_msl_m(), phi_deg=deg(s[3]),
            theta_deg=deg(s[4]), psi_deg=deg(s[5]), course_deg=deg(out.course_rad) % 360.0,
            airspeed_mps=out.airspeed_mps, alpha_deg=deg(out.alpha_rad), beta_deg=deg(out.beta_rad),
            p_rad_s=s[9], q_rad_s=s[10], r_rad_s=s[11], aileron_deg=deg(c[0]), elevator_deg=deg(c[1]),
            pitch_cmd_deg=pitch_cmd, roll_cmd_deg=roll_cmd))
        self._down_m.append(s[2])

    def flush(self) -> None:
        rows, down = self._rows, self._down_m
        if not rows:
            return
        self._rows, self._down_m = [], []
        lat, lon, _ = self.frame.flat_earth_to_geodetic(
            np.array([r.north_m for r in rows]), np.array([r.east_m for r in rows]), np.array(down))
        self.writer.state_rows([r.at(la, lo) for r, la, lo in
                                zip(rows, np.atleast_1d(lat).tolist(), np.atleast_1d(lon).tolist())])


def _diff(a, b):
    if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)):
        return None
    return a - b


class EpochRows:
    """The epochs.csv rows: truth at the fix, then what the board answered to it.

    Parameters
    ----------
    world : hil.world.World
    monitor : hil.guidance.WaypointMonitor
    pilot : hil.pilot.session.PilotSession or None
    has_io : bool
        The board has an io link (the DAC commands are known).
    dac_v : (vmax_v, voffset_v)
        The firmware's actuate constants.
    h_d_m : float
        The altitude set point (m MSL).
    """

    def __init__(self, world, monitor, pilot, has_io: bool, dac_v: tuple[float, float], h_d_m: float):
        self.world, self.monitor, self.pilot = world, monitor, pilot
        self.has_io, self.dac_v, self.h_d_m = has_io, dac_v, h_d_m
        # What the pilot's report needs of the epochs (the fixes), kept compact.
        self._fixes = array("d"), array("q")
        self.fix_truth: dict[str, float] = {}     # truth at the last fix beyond the epoch row

    def truth_at_fix(self) -> dict:
        """The epoch row's truth columns, taken at the fix instant."""
        w, mon = self.world, self.monitor
        s = w.state
        out = w.outputs()
        # What the epoch row leaves out, for a ground station's truth vehicle (hil.groundstation).
        self.fix_truth = {"psi_rad": float(s[5]), "p_rad_s": float(s[9]), "q_rad_s": float(s[10]),
                          "r_rad_s": float(s[11]), "airspeed_mps": out.airspeed_mps, "vn_mps": out.vn_mps,
                          "ve_mps": out.ve_mps, "vd_mps": out.vd_mps}
        return {
            "waypoint_index": mon.index,
            "cross_track_m": mon.cross_track_m(s[0], s[1]),
            "path_distance_m": mon.path_distance_m(s[0], s[1]),
            "course_desired_deg": math.degrees(mon.desired_course_rad(s[0], s[1])) % 360.0,
            "alt_desired_m": self.h_d_m,
            "north_m": s[0], "east_m": s[1], "course_deg": math.degrees(out.course_rad) % 360.0,
            "alt_msl_m": w.alt_msl_m(), "phi_deg": math.degrees(s[3]),
            "theta_deg": math.degrees(s[4]),
        }

    def _answer_columns(self, last, pitch_dac, roll_dac) -> dict:
        """The columns from the last telemetry record of the epoch."""
        if last is None:
            return {}
        answer = {
            "pitch_cmd_tlm_deg": last.pitch_cmd_deg, "roll_cmd_tlm_deg": last.roll_cmd_deg,
            "tlm_lat_deg": last.lat_deg, "tlm_lon_deg": last.lon_deg,
            "tlm_alt_msl_m": last.alt_msl_m, "tlm_course_deg": last.course_deg,
            "tlm_ground_speed_kmh": last.ground_speed_kmh, "tlm_ir_roll_code": last.ir_roll_code,
            "tlm_ir_pitch_code": last.ir_pitch_code, "tlm_ir_yaw_code": last.ir_yaw_code,
            "tlm_pressure_code": last.pressure_code, "tlm_gps_time": last.gps_time,
        }
        if self.has_io:
            answer["dac_minus_tlm_pitch_deg"] = _diff(pitch_dac, last.pitch_cmd_deg)
            answer["dac_minus_tlm_roll_deg"] = _diff(roll_dac, last.roll_cmd_deg)
        return answer

    def row(self, epoch, tlm: list, findings: int) -> EpochRow:
        """The row of ``epoch`` (:class:`EpochState`), its records ``tlm`` and
        its count of findings."""
        pitch_dac, roll_dac = self.world.commanded_angles_deg(*self.dac_v)
        g, io, pilot = epoch.gps, self.has_io, self.pilot
        row = EpochRow(
            t_s=epoch.t_s, fix_sent=int(epoch.fix_sent),
            gps_lat_deg=getattr(g, "lat_deg", None), gps_lon_deg=getattr(g, "lon_deg", None),
            gps_alt_msl_m=getattr(g, "alt_msl_m", None), gps_course_deg=getattr(g, "course_deg", None),
            gps_speed_kmh=getattr(g, "speed_kmh", None), **epoch.truth,
            pitch_cmd_dac_deg=pitch_dac if io else None, roll_cmd_dac_deg=roll_dac if io else None,
            tlm_records=len(tlm), faults=";".join(epoch.faults), findings=findings,
            **self._answer_columns(tlm[-1] if tlm else None, pitch_dac, roll_dac),
            **(pilot.epoch_columns(epoch.t_s) if pilot is not None else {}))
        if pilot is not None and row.fix_sent:
            self._fixes[0].append(row.t_s)
            self._fixes[1].append(row.tlm_records)
        return row

    def silence_expected(self, t_s: float) -> bool:
        """While the pilot has the line low, a silent downlink is what thesis 7.3 asks for."""
        return self.pilot is not None and self.pilot.line_low_between(t_s, t_s + 1.0)

    def pilot_override(self) -> dict | None:
        """The safety pilot's report, from the fixes kept for it."""
        if self.pilot is None:
            return None
        fixes = [{"t_s": t, "fix_sent": 1, "tlm_records": n} for t, n in zip(*self._fixes)]
        return self.pilot.summary(fixes)


class Interim:
    """Interim summaries for a reader watching the run, or one that is killed: every 10
    epochs, at most once a wall-clock second (a file replaced costs more than ten
    epochs' logs). None for a run without its logs (``enabled`` False): a run nobody
    keeps has nobody watching it, and the summary written at its start already says
    ``"complete": false`` should it be killed."""

    def __init__(self, clock, writer, enabled: bool = True):
        self.clock, self.writer, self.enabled = clock, writer, enabled
        self._at = -math.inf        # wall clock of the last one

    def maybe(self, epochs_done: int, summary) -> None:
        if self.enabled and epochs_done % 10 == 0:
            now = self.clock.monotonic()
            if now - self._at >= INTERIM_SUMMARY_S:
                self._at = now
                self.writer.write_summary(summary())


class EpochRecorder:
    """Rows, figures and the result of one run.

    Parameters
    ----------
    params : hil.loop.params.RecorderParams
        From :func:`hil.compose.recorder_params`.
    writer : hil.report.writer.RunWriter
    rows : EpochRows
    states : StatesLog
    envelope : hil.envelope.EnvelopeMonitor
        The ground and the airframe model's validity envelope (its figures).
    clock : object with ``monotonic()``
        For the interim summaries' rate.
    """

    def __init__(self, params: RecorderParams, writer, rows: EpochRows, states: StatesLog, envelope: EnvelopeMonitor,
                 clock):
        self.params, self.writer, self.rows, self.states, self.envelope = params, writer, rows, states, envelope
        self.downlink = Downlink(params.decoder)
        self.findings = Findings()
        self.stats = PatternStats(len(rows.monitor.waypoints_ne_m) - 1)
        self.interim = Interim(clock, writer, enabled=params.logs)
        #: The epoch being recorded, None before the first.
        self.epoch: EpochState | None = None
        self.epochs_done = 0
        #: The row of the last epoch ended (for hooks called after each epoch); earlier
        #: rows are in epochs.csv only.
        self.last_epoch_row: EpochRow | None = None
        #: Board start-up (s), for the summary, when whoever started the board says;
        #: the run's wall-clock time (s) once it has ended.
        self.startup_seconds: float | None = None
        self.wall_seconds = 0.0
        self._logs_due = False

    def end_epoch(self, summary) -> EpochRow:
        """Write the row of :attr:`epoch` (``summary``: see :meth:`flush_logs`)."""
        epoch, dl = self.epoch, self.downlink
        assert epoch is not None        # an epoch has begun
        tlm = dl.end_epoch()
        findings, self.findings.in_epoch = self.findings.in_epoch, 0
        if epoch.fix_sent and not tlm and not self.rows.silence_expected(epoch.t_s):
            dl.silent_fixes += 1
        elif tlm:
            dl.silent_fixes = 0
        row = self.rows.row(epoch, tlm, findings)
        self.epochs_done += 1
        self.last_epoch_row = row
        self.stats.add(row, self.rows.monitor.switches)
        self.flush_logs(summary)    # anything the last epoch left (a fix without an answer)
        self.writer.epoch_row(row)
        self.writer.flush()
        self._logs_due = True
        return row

    def flush_logs(self, summary) -> None:
        """Write the states rows logged so far (the costly part of logging: derived
        outputs, geodetic conversion, CSV text) and, now and then, ``summary()`` as the
        interim summary (:class:`Interim`). Runs while the board works on the next fix's
        answer, or at the latest at the next epoch's end; epochs.csv and the captures are
        flushed at each epoch's end."""
        if not self._logs_due:
            return
        self._logs_due = False
        self.states.flush()
        self.writer.flush_states()
        self.interim.maybe(self.epochs_done, summary)

    def waypoints(self) -> tuple[list, list]:
        """The scored path: [north_m, east_m] and [lat_deg, lon_deg] of each waypoint."""
        ne = self.rows.monitor.waypoints_ne_m
        frame = self.states.frame
        return [list(w) for w in ne], [list(frame.ned_to_geodetic(n, e, 0.0)[:2]) for n, e in ne]

    def result(self, complete: bool, **loop) -> FlightResult:
        """The flight so far; ``loop``: the FlightResult fields the loop knows (board,
        clock, error, faults, waypoints, ...)."""
        p, dl, env = self.params, self.downlink, self.envelope
        dec = dl.decoder.counters
        return FlightResult(
            scenario=p.scenario, complete=complete, epochs=self.epochs_done,
            start_utc_iso=p.start_utc_iso, h_d_m=p.h_d_m,
            waypoint_switches=list(self.rows.monitor.switches), stats=self.stats,
            telemetry_records=dl.records, telemetry_errors=dec.rejected_spans,
            telemetry_resyncs=dec.resyncs, calibration_packets=list(dl.calibrations),
            firmware_findings=list(self.findings.entries), uart0_tx_sha256=dl.tx_hash.hexdigest(),
            waypoints=self.waypoints()[0], waypoints_lat_lon=self.waypoints()[1],
            pilot_override=self.rows.pilot_override(), startup_seconds=self.startup_seconds,
            wall_seconds=self.wall_seconds, crashed_at_s=env.crashed_at_s,
            envelope_exceedances=env.exceedances, **loop)
