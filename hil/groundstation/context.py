"""What a ground station knows of a run besides its telemetry: where and when it flew.

:class:`RunContext` is read from a run directory (``hil telemetry decode`` of a run's
capture, the KML of a run) or made from the configuration by
:func:`hil.compose.run_context`; :class:`RunSetup` is the rest of what ``hil run``'s ground
station is built from (:func:`hil.compose.ground_station`).
"""
from __future__ import annotations

import datetime
import json
from dataclasses import dataclass, field
from pathlib import Path

from hil.groundstation.attitude import IrCalibration
from hil.telemetry import SECONDS_PER_DAY, hemispheres


def utc_of(text: str) -> datetime.datetime:
    """An ISO 8601 time (``Z`` or an offset; naive: UTC) as an aware UTC datetime."""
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
            ctx.start_utc = utc_of(summary["start_utc_iso"])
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
        return hemispheres(*self.waypoints_lat_lon[0])


@dataclass(frozen=True)
class RunSetup:
    """What ``hil run``'s ground station is built from (:func:`hil.compose.ground_station`).

    Attributes
    ----------
    context : RunContext
        The mission, the start time, the ground.
    calibration : IrCalibration
        The IR pairs' assumed neutral outputs (``[ir]``).
    firmware_params : dict
        The firmware build as read-only parameters of the telemetry vehicle (``FW_...``).
    truth_params : dict
        What the simulation ran with, as the truth vehicle's parameters (``SIM_...``).
    origin_lat_lon_deg : (float, float)
        The flat-Earth origin of the run's north/east positions.
    waypoints_ne_m : tuple of (north_m, east_m)
        The scored path.
    paced : bool
        The board runs in lock-step and can be held to the wall clock (``--pace``).
    """

    context: RunContext
    calibration: IrCalibration
    firmware_params: dict[str, float]
    truth_params: dict[str, float]
    origin_lat_lon_deg: tuple[float, float]
    waypoints_ne_m: tuple[tuple[float, float], ...]
    paced: bool
