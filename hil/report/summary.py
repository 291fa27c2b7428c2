"""Figures of merit and pass/fail criteria of one run (summary.json).

The loop hands over a :class:`FlightResult` (what the flight produced, finished or not)
and :func:`build_summary` turns it into the summary; the figures over the epochs are
accumulated as the rows are written (:class:`PatternStats`), so nothing here grows with
the length of the flight.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

from hil.sensors.gps import ACLK_HZ

#: Seconds ignored at the start of a run for the statistics: the loop closes only after
#: the first fix has been parsed and the DACs written.
SETTLE_S = 2.0


class _Rms:
    """Root mean square of the finite values added, in the order they come."""

    __slots__ = ("sum_sq", "n")

    def __init__(self):
        self.sum_sq, self.n = 0.0, 0

    def add(self, v) -> None:
        if v is not None and math.isfinite(v):
            self.sum_sq += v * v
            self.n += 1

    @property
    def value(self) -> float | None:
        return math.sqrt(self.sum_sq / self.n) if self.n else None


class _MaxAbs:
    """Largest absolute value of the finite values added."""

    __slots__ = ("value",)

    def __init__(self):
        self.value: float | None = None

    def add(self, v) -> None:
        if v is not None and math.isfinite(v):
            a = abs(v)
            if self.value is None or a > self.value:
                self.value = a


class PatternStats:
    """The figures of merit over the epochs of the waypoint pattern: from
    :data:`SETTLE_S` up to the switch onto the last leg's end (after that the listing
    has no waypoints left).

    Parameters
    ----------
    n_legs : int
        Legs of the pattern (waypoints - 1).
    """

    def __init__(self, n_legs: int):
        self.n_legs = n_legs
        # Judged on the distance from the planned path, which does not jump at a
        # waypoint switch as the distance to the new leg's line does (docs/bench.md).
        self._path_rms, self._path_max = _Rms(), _MaxAbs()
        self._alt_rms = _Rms()
        self._dac_vs_tlm = _MaxAbs()
        # The scoring window: the first and last epoch taken, how many, and the switch
        # that closed it (None: still open, the run ended first).
        self.first_t_s: float | None = None
        self.last_t_s: float | None = None
        self.scored_epochs = 0
        self.closed_at_s: float | None = None

    def add(self, row, switches: list) -> None:
        """Take one epochs.csv row (:class:`hil.report.writer.EpochRow`), given the
        waypoint switches so far. Rows come in time order, so a row at or after the
        switch onto the last leg's end is the first of those left out, for good."""
        if row.t_s < SETTLE_S:
            return
        n = self.n_legs
        if n > 0 and len(switches) >= n and row.t_s >= switches[n - 1]["t_s"]:
            self.closed_at_s = switches[n - 1]["t_s"]
            return
        if self.first_t_s is None:
            self.first_t_s = row.t_s
        self.last_t_s = row.t_s
        self.scored_epochs += 1
        self._path_rms.add(row.path_distance_m)
        self._path_max.add(row.path_distance_m)
        self._alt_rms.add(row.alt_msl_m - row.alt_desired_m)
        self._dac_vs_tlm.add(row.dac_minus_tlm_pitch_deg)
        self._dac_vs_tlm.add(row.dac_minus_tlm_roll_deg)

    def window(self) -> dict:
        """``scoring_window`` of summary.json: the epochs the figures of merit are taken
        over (``from_s``, ``to_s``: first and last scored fix, s; ``epochs``), from
        ``settle_s`` to ``ends_at_s``, the switch onto the last waypoint (None: the run
        ended before it)."""
        return {"from_s": self.first_t_s, "to_s": self.last_t_s, "epochs": self.scored_epochs,
                "settle_s": SETTLE_S, "ends_at_s": self.closed_at_s}

    def figures(self) -> dict:
        """``cross_track_rms_m``, ``cross_track_max_m``, ``altitude_rms_m``,
        ``dac_vs_telemetry_max_deg`` (None where nothing was measured)."""
        return {"cross_track_rms_m": self._path_rms.value, "cross_track_max_m": self._path_max.value,
                "altitude_rms_m": self._alt_rms.value, "dac_vs_telemetry_max_deg": self._dac_vs_tlm.value}


@dataclass
class FlightResult:
    """What one flight produced, finished or not: everything the summary says.

    Built by :meth:`hil.bench.Bench.result`; ``sim_ticks`` is the loop's clock (ACLK
    ticks) when it was taken.
    """
    scenario: str
    complete: bool
    error: str | None
    board: dict                     # kind, lockstep, command_source, pid
    sim_ticks: int
    wall_seconds: float
    epochs: int
    start_utc_iso: str
    waypoints: list
    waypoints_lat_lon: list
    h_d_m: float
    waypoint_switches: list
    stats: PatternStats
    telemetry_records: int
    telemetry_errors: int
    telemetry_resyncs: int
    calibration_packets: list
    firmware_findings: list
    faults_injected: list
    uart0_tx_sha256: str
    lateness_s: Sequence[float] = ()                 # real-time boards: per step, s
    startup_seconds: float | None = None             # board start-up, if known
    capture: dict | None = None                      # a recorded log's playback (hil.sensors.capture)
    pilot_override: dict | None = None               # the safety pilot's report (hil.pilot)
    crashed_at_s: float | None = None                # the ground impact that ended the flight
    envelope_exceedances: list = field(default_factory=list)   # hil.envelope, one entry per kind

    @property
    def sim_seconds(self) -> float:
        return self.sim_ticks / ACLK_HZ


@dataclass(frozen=True)
class Criterion:
    """One pass/fail check: a figure against its limit from ``[criteria]``."""
    name: str
    limit: float
    value: float | None
    passed: bool

    def as_dict(self) -> dict:
        return {"name": self.name, "limit": self.limit, "value": self.value, "passed": self.passed}


def criteria(limits, figures: dict, n_switches: int) -> list[Criterion]:
    """Evaluate the ``[criteria]`` limits that are set (``limits``: the config section)."""
    out = []

    def check(name, limit, value, at_least=False):
        if limit is None or limit is False:
            return
        passed = value is not None and (value >= limit if at_least else value <= limit)
        out.append(Criterion(name, limit, value, bool(passed)))

    check("min_waypoint_switches", limits.min_waypoint_switches, n_switches, True)
    check("cross_track_rms_max_m", limits.cross_track_rms_max_m, figures["cross_track_rms_m"])
    check("cross_track_max_m", limits.cross_track_max_m, figures["cross_track_max_m"])
    check("altitude_rms_max_m", limits.altitude_rms_max_m, figures["altitude_rms_m"])
    check("max_telemetry_errors", limits.max_telemetry_errors, figures["telemetry_errors"])
    if figures["dac_vs_telemetry_max_deg"] is not None:
        # Only measurable with an io link (DAC frames) and records to compare them with.
        check("dac_vs_telemetry_max_deg", limits.dac_vs_telemetry_max_deg, figures["dac_vs_telemetry_max_deg"])
    if limits.no_ground_impact:
        check("no_ground_impact", 0, figures["ground_impacts"])
    check("max_envelope_exceedances", limits.max_envelope_exceedances, figures["envelope_exceedances"])
    return out


def _timing(lateness_s) -> dict:
    late = sorted(lateness_s)
    return {"steps": len(late), "lateness_max_ms": round(late[-1] * 1e3, 3),
            "lateness_p99_ms": round(late[int(0.99 * (len(late) - 1))] * 1e3, 3),
            "lateness_mean_ms": round(sum(late) / len(late) * 1e3, 3)}


def build_summary(result: FlightResult, limits) -> dict:
    """Everything summary.json holds about a run, finished or not.

    Parameters
    ----------
    result : FlightResult
    limits : hil.config section ``[criteria]``
    """
    stats = result.stats.figures()
    figures = {
        "cross_track_rms_m": stats["cross_track_rms_m"],
        "cross_track_max_m": stats["cross_track_max_m"],
        "altitude_rms_m": stats["altitude_rms_m"],
        "telemetry_records": result.telemetry_records,
        "telemetry_errors": result.telemetry_errors,
        "dac_vs_telemetry_max_deg": stats["dac_vs_telemetry_max_deg"],
    }
    sim_seconds = result.sim_seconds
    wall = result.wall_seconds
    # Counts judged by criteria but not figures of their own: summary.json has the lists.
    counts = {"ground_impacts": 0 if result.crashed_at_s is None else 1,
              "envelope_exceedances": len(result.envelope_exceedances)}
    crit = criteria(limits, {**figures, **counts}, len(result.waypoint_switches))
    summary = {
        "scenario": result.scenario,
        "complete": result.complete,
        "error": result.error,
        "board": dict(result.board),
        "sim_seconds": round(sim_seconds, 4),
        "wall_seconds": round(wall, 4),
        "real_time_factor": round(sim_seconds / wall, 1) if wall > 0 else None,
        "epochs": result.epochs,
        "start_utc_iso": result.start_utc_iso,
        "waypoints": result.waypoints,
        "waypoints_lat_lon": result.waypoints_lat_lon,
        "h_d_m": result.h_d_m,
        "waypoint_switches": list(result.waypoint_switches),
        "scoring_window": result.stats.window(),
        **figures,
        "crashed_at_s": None if result.crashed_at_s is None else round(result.crashed_at_s, 3),
        "envelope_exceedances": list(result.envelope_exceedances),
        "telemetry_resyncs": result.telemetry_resyncs,
        "calibration_packets": result.calibration_packets,
        "firmware_findings": result.firmware_findings,
        "faults_injected": result.faults_injected,
        "criteria": [c.as_dict() for c in crit],
        "passed": result.complete and all(c.passed for c in crit),
        "uart0_tx_sha256": result.uart0_tx_sha256,
    }
    if result.capture is not None:
        summary["capture"] = result.capture
    if result.pilot_override is not None:
        summary["pilot_override"] = result.pilot_override
    if result.lateness_s:
        summary["timing"] = _timing(result.lateness_s)
    if result.startup_seconds is not None:
        summary["startup_seconds"] = round(result.startup_seconds, 3)
    return summary
