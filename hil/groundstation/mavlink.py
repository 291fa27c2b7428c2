"""MAVLink out: the board's telemetry, and the bench's truth, as vehicles a ground station shows.

Importing this module imports pymavlink (the MAVLink 2 ``common`` dialect for the messages,
``mavutil`` for the connection forms); the rest of ``hil`` imports it only when MAVLink
output is asked for.

Two systems: :data:`TELEMETRY_SYSID` is what the radio-modem records say, one set of
messages per record; :data:`TRUTH_SYSID` (``hil run`` only) is where the simulated aircraft
really is (both ids can be set). Each is a fixed-wing vehicle in ArduPlane's AUTO mode
(the custom-mode convention MAVProxy and QGroundControl both name), armed while its data
flows, disarmed (standby) when it stops. The endpoint answers what a ground
station asks on connecting: heartbeats, the parameter list (a few read-only values that
say how the telemetry is read), the mission (the waypoint list, when known), the
autopilot version and the home position. Nothing it receives reaches the loop: parameter
writes, mission uploads and commands are refused. docs/ground-station.md lists every
message and field.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

from pymavlink.dialects.v20 import common as mav

from hil.groundstation import GroundStationError
from hil.groundstation.address import parse_address
from hil.groundstation.attitude import IrCalibration, attitude_rad
from hil.groundstation.clock import Clock
from hil.groundstation.tlog import TlogWriter
from hil.telemetry import Calibration, Record

TELEMETRY_SYSID = 1
"""System id of the vehicle the telemetry records describe."""

TRUTH_SYSID = 2
"""System id of the simulated aircraft's truth (``hil run``)."""

COMPID = mav.MAV_COMP_ID_AUTOPILOT1

FLOWING_S = 3.0
"""A vehicle is armed/active while its last data is at most this old (s of session time):
one record per second, so two lost records in a row do not yet disarm it."""

HEARTBEAT_S = 1.0
"""Heartbeats go at least this often (wall clock) while the endpoint is serviced."""

STATUSTEXT_CHARS = 50
UNKNOWN_U16 = 65535          # "unknown" in GPS_RAW_INT eph/epv/vel/cog, GLOBAL_POSITION_INT hdg
UNKNOWN_SATELLITES = 255
INT16_MAX, INT32_MAX = 32767, 2**31 - 1

# The mode as ArduPlane reports AUTO (GCS_Plane::base_mode): the custom mode says which
# mode, the base-mode bits what it does. A generic autopilot has no mode name that both
# MAVProxy (pymavlink's mode_string_v10) and QGroundControl (its ArduPilot plugin) show:
# docs/ground-station.md, "Mode".
AUTOPILOT = mav.MAV_AUTOPILOT_ARDUPILOTMEGA
_STANDBY_MODE = (mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mav.MAV_MODE_FLAG_STABILIZE_ENABLED
                 | mav.MAV_MODE_FLAG_GUIDED_ENABLED | mav.MAV_MODE_FLAG_AUTO_ENABLED)
_ACTIVE_MODE = _STANDBY_MODE | mav.MAV_MODE_FLAG_SAFETY_ARMED
_CAPABILITIES = (mav.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT | mav.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
                 | mav.MAV_PROTOCOL_CAPABILITY_MISSION_INT | mav.MAV_PROTOCOL_CAPABILITY_MAVLINK2)
_REFUSED_MISSION_WRITES = ("MISSION_COUNT", "MISSION_ITEM", "MISSION_ITEM_INT", "MISSION_CLEAR_ALL",
                           "MISSION_WRITE_PARTIAL_LIST")


@dataclass(frozen=True)
class MissionItem:
    """A waypoint: geodetic latitude and longitude (deg), altitude MSL (m)."""

    lat_deg: float
    lon_deg: float
    alt_msl_m: float


def _within(value: float | None, limit: int) -> int | None:
    """``round(value)`` if it fits a signed field of magnitude ``limit``, else None."""
    if value is None or not math.isfinite(value):
        return None
    v = round(value)
    return v if -limit <= v <= limit else None


def _clamp16(value: float) -> int:
    return max(-INT16_MAX, min(INT16_MAX, round(value))) if math.isfinite(value) else 0


def _deg16(deg: float) -> int:
    """A bearing as NAV_CONTROLLER_OUTPUT's int16 degrees, -180..180 (0 when unknown)."""
    return round((deg + 180.0) % 360.0 - 180.0) if math.isfinite(deg) else 0


def _wrap_pi(rad: float) -> float:
    return math.atan2(math.sin(rad), math.cos(rad))


class MavlinkLink:
    """A pymavlink connection; every packet written is also logged to a tlog.

    Parameters
    ----------
    address : str
        pymavlink connection string (:func:`hil.groundstation.address.parse_address`).
    tlog_path : Path
    stamp_us : callable
        The tlog time of a packet being written (microseconds since the Unix epoch).
    """

    def __init__(self, address: str, tlog_path: str | Path, stamp_us: Callable[[], int],
                 sysid: int = TELEMETRY_SYSID):
        try:
            device, baud = parse_address(address)
        except ValueError as exc:
            raise GroundStationError(str(exc)) from None
        from pymavlink import mavutil   # 0.3-0.4 s of start-up: only here
        try:
            self.conn = mavutil.mavlink_connection(device, baud=baud or 57600, source_system=sysid,
                                                   source_component=COMPID, retries=1)
        except (OSError, ValueError) as exc:
            raise GroundStationError(f"cannot open MAVLink address {address}: {exc}") from None
        try:
            self.tlog = TlogWriter(tlog_path)
        except OSError as exc:
            self.conn.close()
            raise GroundStationError(f"cannot write {tlog_path}: {exc.strerror or exc}") from None
        self.address = address
        self.stamp_us = stamp_us
        self.send_error: str | None = None

    def write(self, packet: bytes) -> None:
        """Send one packet and log it. A send that fails (a TCP peer gone) is remembered
        in ``send_error``; the tlog still gets the packet."""
        try:
            self.conn.write(packet)
        except OSError as exc:
            self.send_error = self.send_error or f"sending to {self.address}: {exc}"
        self.tlog.write(self.stamp_us(), packet)

    def read(self, max_reads: int = 64) -> bytes:
        """Whatever has arrived (never waits)."""
        out = bytearray()
        for _ in range(max_reads):
            try:
                data = self.conn.recv()
            except OSError:
                break
            if not data:
                break
            out += data if isinstance(data, (bytes, bytearray)) else data.encode("latin-1")
        return bytes(out)

    def close(self) -> None:
        self.tlog.close()
        try:
            self.conn.close()
        except OSError:
            pass


@dataclass
class Vehicle:
    """One MAVLink system: its encoder (own sequence numbers), parameters and mission."""

    sysid: int
    link: MavlinkLink
    params: dict[str, float] = field(default_factory=dict)
    mission: list[MissionItem] = field(default_factory=list)
    mission_current: int | None = None     # the waypoint flown to, once known
    home: MissionItem | None = None
    last_data_t_s: float | None = None
    flowing: bool = False
    heartbeat_wall_s: float | None = None

    def __post_init__(self):
        self.mav = mav.MAVLink(self.link, srcSystem=self.sysid, srcComponent=COMPID)

    def send(self, msg) -> None:
        self.mav.send(msg)


class MavlinkBridge:
    """The vehicles' end of a MAVLink link: telemetry in, messages out, requests answered.

    Parameters
    ----------
    link : MavlinkLink
    clock : Clock
        Wall clock for the heartbeat period.
    calibration : IrCalibration
        Used for the attitude until the board's calibration packet arrives.
    telemetry_params, truth_params : dict
        The read-only parameter list of each vehicle (name -> value); ``truth_params``
        None: no truth vehicle.
    mission : list of MissionItem
        The telemetry vehicle's mission (empty: none known).
    home_alt_msl_m : float or None
        Altitude of home (m MSL): the ground under the flight, where a ground station
        measures ``relative_alt`` from; None: the first position's altitude.
    sysids : (int, int)
        System ids of the telemetry and the truth vehicle.
    """

    def __init__(self, link: MavlinkLink, clock: Clock, calibration: IrCalibration,
                 telemetry_params: dict[str, float], mission: Sequence[MissionItem] = (),
                 truth_params: dict[str, float] | None = None, home_alt_msl_m: float | None = None,
                 sysids: tuple[int, int] = (TELEMETRY_SYSID, TRUTH_SYSID)):
        from pymavlink import mavutil
        self.link, self.clock, self.calibration = link, clock, calibration
        self.home_alt_msl_m = home_alt_msl_m
        self.auto_mode = mavutil.mode_mapping_byname(mav.MAV_TYPE_FIXED_WING)["AUTO"]
        self.telemetry = Vehicle(sysids[0], link, dict(telemetry_params), list(mission))
        self.truth_vehicle = Vehicle(sysids[1], link, dict(truth_params)) if truth_params is not None else None
        self.vehicles = [v for v in (self.telemetry, self.truth_vehicle) if v is not None]
        self.parser = mav.MAVLink(None)
        self.parser.robust_parsing = True
        self.ground_stations: set[tuple[int, int]] = set()
        self.records = 0
        self._prev: Record | None = None
        self._text_id = 0
        self._t_s = 0.0

    # -- what the telemetry says -------------------------------------------------------------
    def calibration_packet(self, cal: Calibration, t_s: float) -> None:
        """The board's start-up calibration: from now on the attitude uses its Vmax."""
        self._t_s = t_s
        self.calibration = self.calibration.with_vmax(cal.vmax_v)
        self._set_param(self.telemetry, "IR_VMAX_V", cal.vmax_v)
        self.statustext(f"calibration packet: Vmax code {cal.vmax_code} = {cal.vmax_v:.3f} V",
                        mav.MAV_SEVERITY_INFO)

    def record(self, rec: Record, t_s: float) -> None:
        """One telemetry record at session time ``t_s`` (s): heartbeat, GPS_RAW_INT,
        GLOBAL_POSITION_INT, ATTITUDE, VFR_HUD and the two commands."""
        v = self.telemetry
        self._t_s = t_s
        if self.records == 0 and not self.calibration.from_board:
            self.statustext(f"no calibration packet seen: attitude assumes Vmax "
                            f"{self.calibration.vmax_v:.2f} V", mav.MAV_SEVERITY_WARNING)
        self.records += 1
        self._data_arrived(v, t_s, "telemetry")
        ms = round(t_s * 1000.0) & 0xFFFFFFFF
        lat = _within(None if rec.lat_deg is None else rec.lat_deg * 1e7, 900_000_000)
        lon = _within(None if rec.lon_deg is None else rec.lon_deg * 1e7, 1_800_000_000)
        alt_mm = _within(None if rec.alt_msl_m is None else rec.alt_msl_m * 1000.0, INT32_MAX)
        course = rec.course_deg if rec.course_deg is not None and 0.0 <= rec.course_deg < 360.0 else None
        gs_mps = None if rec.ground_speed_kmh is None else rec.ground_speed_kmh / 3.6
        vel = _within(None if gs_mps is None else gs_mps * 100.0, UNKNOWN_U16 - 1)
        cog = UNKNOWN_U16 if course is None else round(course * 100.0) % 36000
        have_pos = lat is not None and lon is not None
        fix = (mav.GPS_FIX_TYPE_3D_FIX if have_pos and alt_mm is not None
               else mav.GPS_FIX_TYPE_2D_FIX if have_pos else mav.GPS_FIX_TYPE_NO_FIX)
        v.send(v.mav.gps_raw_int_encode(round(t_s * 1e6), fix, lat or 0, lon or 0, alt_mm or 0,
                                        UNKNOWN_U16, UNKNOWN_U16, UNKNOWN_U16 if vel is None else vel,
                                        cog, UNKNOWN_SATELLITES))
        climb_mps = self._climb_mps(rec)
        if lat is not None and lon is not None and alt_mm is not None:
            home = v.home or self._set_home(v, lat, lon, alt_mm, t_s)
            speed = gs_mps or 0.0
            crs = math.radians(course or 0.0)
            v.send(v.mav.global_position_int_encode(
                ms, lat, lon, alt_mm, alt_mm - round(home.alt_msl_m * 1000.0),
                _clamp16(100.0 * speed * math.cos(crs)), _clamp16(100.0 * speed * math.sin(crs)),
                _clamp16(-100.0 * climb_mps), cog))
        att = attitude_rad(rec.ir_roll_code, rec.ir_pitch_code, self.calibration)
        if att is not None:
            # The board has no heading sensor: its course over ground stands in for yaw.
            v.send(v.mav.attitude_encode(ms, att[0], att[1], _wrap_pi(math.radians(course or 0.0)),
                                         0.0, 0.0, 0.0))
        # The record's airspeed is the firmware's constant placeholder: not a measurement.
        v.send(v.mav.vfr_hud_encode(math.nan, gs_mps or 0.0, int(course or 0.0), 0,
                                    (alt_mm or 0) / 1000.0, climb_mps))
        v.send(v.mav.named_value_float_encode(ms, b"pitch_cmd", rec.pitch_cmd_deg))
        v.send(v.mav.named_value_float_encode(ms, b"roll_cmd", rec.roll_cmd_deg))
        self._prev = rec

    def _climb_mps(self, rec: Record) -> float:
        """Climb rate from this and the previous record's altitude and GPS time (0 when
        they are not one to five seconds apart)."""
        prev = self._prev
        if prev is None or prev.alt_msl_m is None or rec.alt_msl_m is None \
                or prev.gps_time_s is None or rec.gps_time_s is None:
            return 0.0
        dt_s = (rec.gps_time_s - prev.gps_time_s) % 86_400
        return (rec.alt_msl_m - prev.alt_msl_m) / dt_s if 1 <= dt_s <= 5 else 0.0

    def truth(self, t_s: float, lat_deg: float, lon_deg: float, alt_msl_m: float, vn_mps: float,
              ve_mps: float, vd_mps: float, phi_rad: float, theta_rad: float, yaw_rad: float,
              airspeed_mps: float = math.nan, rates_rad_s: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
        """The simulated aircraft at session time ``t_s``: heartbeat, GLOBAL_POSITION_INT,
        ATTITUDE and VFR_HUD of the truth vehicle. Velocity NED (m/s), Euler angles (rad;
        yaw is the heading psi), true airspeed (m/s), body rates p, q, r (rad/s)."""
        v = self.truth_vehicle
        if v is None:
            return
        self._t_s = t_s
        self._data_arrived(v, t_s, "truth")
        ms = round(t_s * 1000.0) & 0xFFFFFFFF
        lat, lon = round(lat_deg * 1e7), round(lon_deg * 1e7)
        alt_mm = round(alt_msl_m * 1000.0)
        home = v.home or self._set_home(v, lat, lon, alt_mm, t_s)
        hdg = round(math.degrees(yaw_rad) * 100.0) % 36000
        v.send(v.mav.global_position_int_encode(
            ms, lat, lon, alt_mm, alt_mm - round(home.alt_msl_m * 1000.0),
            _clamp16(100 * vn_mps), _clamp16(100 * ve_mps), _clamp16(100 * vd_mps), hdg))
        v.send(v.mav.attitude_encode(ms, phi_rad, theta_rad, _wrap_pi(yaw_rad), *rates_rad_s))
        v.send(v.mav.vfr_hud_encode(airspeed_mps, math.hypot(vn_mps, ve_mps), round(math.degrees(yaw_rad)) % 360, 0,
                                    alt_msl_m, -vd_mps))

    def mission_progress(self, seq: int) -> None:
        """The waypoint being flown to (``len(mission)``: the last one was reached):
        MISSION_CURRENT with the mission's state, and MISSION_ITEM_REACHED for each one
        passed since the last call."""
        v = self.telemetry
        if not v.mission:
            return
        n = len(v.mission)
        seq = max(0, min(int(seq), n))
        if v.mission_current is not None:
            for reached in range(v.mission_current, seq):
                v.send(v.mav.mission_item_reached_encode(reached))
        v.mission_current = seq
        state = mav.MISSION_STATE_COMPLETE if seq >= n else mav.MISSION_STATE_ACTIVE
        # mission_mode 1: in a mode that flies the mission (AUTO)
        v.send(v.mav.mission_current_encode(min(seq, n - 1), n, state, 1))

    def nav_controller(self, roll_cmd_deg: float, pitch_cmd_deg: float, nav_bearing_deg: float,
                       target_bearing_deg: float, wp_dist_m: float, alt_error_m: float,
                       xtrack_error_m: float) -> None:
        """NAV_CONTROLLER_OUTPUT of the telemetry vehicle: the commanded roll and pitch
        (deg, NaN when the firmware's are), the desired course and the bearing to the
        waypoint flown to (deg), its distance (m), the altitude error (set point minus
        altitude, m) and the cross-track error (m)."""
        v = self.telemetry
        dist = round(wp_dist_m) if math.isfinite(wp_dist_m) else 0
        v.send(v.mav.nav_controller_output_encode(
            roll_cmd_deg, pitch_cmd_deg, _deg16(nav_bearing_deg), _deg16(target_bearing_deg),
            max(0, min(UNKNOWN_U16, dist)), alt_error_m, 0.0, xtrack_error_m))

    def statustext(self, text: str, severity: int = mav.MAV_SEVERITY_INFO, sysid: int | None = None) -> None:
        """A message for the ground station's log, from vehicle ``sysid`` (default: the
        telemetry's): in 50-character chunks (MAVLink 2's ``id``/``chunk_seq``) when longer."""
        v = self.truth_vehicle if self.truth_vehicle and sysid == self.truth_vehicle.sysid else self.telemetry
        data = text.encode("ascii", "replace")
        if len(data) <= STATUSTEXT_CHARS:
            v.send(v.mav.statustext_encode(severity, data))
            return
        self._text_id = self._text_id % 65535 + 1
        chunks = [data[i:i + STATUSTEXT_CHARS] for i in range(0, len(data), STATUSTEXT_CHARS)]
        if len(chunks[-1]) == STATUSTEXT_CHARS:
            chunks.append(b"")   # the last chunk is the one shorter than 50 (NUL-terminated)
        for k, chunk in enumerate(chunks):
            v.send(v.mav.statustext_encode(severity, chunk, self._text_id, k))

    # -- link upkeep ----------------------------------------------------------------------------
    def service(self, t_s: float | None = None) -> None:
        """Answer what has arrived, say when data stopped, send heartbeats that are due.

        ``t_s`` is the session time now (default: that of the last data)."""
        if t_s is not None:
            self._t_s = t_s
        data = self.link.read()
        if data:
            for msg in self.parser.parse_buffer(data) or ():
                self._handle(msg)
        now = self.clock.monotonic()
        for v in self.vehicles:
            # flowing is set with last_data_t_s (_data_arrived)
            if v.flowing and v.last_data_t_s is not None and self._t_s - v.last_data_t_s > FLOWING_S:
                v.flowing = False
                self.statustext(f"no {'truth' if v is self.truth_vehicle else 'telemetry'} for "
                                f"{FLOWING_S:g} s", mav.MAV_SEVERITY_WARNING, v.sysid)
                self._heartbeat(v)
            elif v.heartbeat_wall_s is None or now - v.heartbeat_wall_s >= HEARTBEAT_S:
                self._heartbeat(v)

    def close(self, text: str | None = None, severity: int = mav.MAV_SEVERITY_INFO) -> None:
        """Last words (``text``), heartbeats in standby, the tlog closed."""
        try:
            if text:
                self.statustext(text, severity)
            for v in self.vehicles:
                v.flowing = False
                self._heartbeat(v)
        finally:
            self.link.close()

    def _data_arrived(self, v: Vehicle, t_s: float, what: str) -> None:
        v.last_data_t_s = t_s
        if not v.flowing:
            v.flowing = True
            self.statustext(f"{what} flowing", mav.MAV_SEVERITY_INFO, v.sysid)
        self._heartbeat(v)

    def _heartbeat(self, v: Vehicle) -> None:
        v.heartbeat_wall_s = self.clock.monotonic()
        mode, state = (_ACTIVE_MODE, mav.MAV_STATE_ACTIVE) if v.flowing else (_STANDBY_MODE, mav.MAV_STATE_STANDBY)
        v.send(v.mav.heartbeat_encode(mav.MAV_TYPE_FIXED_WING, AUTOPILOT, mode, self.auto_mode, state))

    def _set_home(self, v: Vehicle, lat: int, lon: int, alt_mm: int, t_s: float) -> MissionItem:
        """Home under the first position (lat, lon in 1e-7 deg), on the ground when its
        altitude is known."""
        alt_m = self.home_alt_msl_m if self.home_alt_msl_m is not None else alt_mm / 1000.0
        v.home = MissionItem(lat / 1e7, lon / 1e7, alt_m)
        self._send_home(v, v.home, t_s)
        return v.home

    def _send_home(self, v: Vehicle, h: MissionItem, t_s: float) -> None:
        v.send(v.mav.home_position_encode(round(h.lat_deg * 1e7), round(h.lon_deg * 1e7),
                                          round(h.alt_msl_m * 1000.0), 0.0, 0.0, 0.0, [1.0, 0.0, 0.0, 0.0],
                                          0.0, 0.0, 0.0, round(t_s * 1e6)))

    def _set_param(self, v: Vehicle, name: str, value: float) -> None:
        """Change a parameter and say so (a vehicle announces its parameter changes)."""
        if name in v.params:
            v.params[name] = float(value)
            self._send_param(v, name)

    def _send_param(self, v: Vehicle, name: str) -> None:
        names = list(v.params)
        v.send(v.mav.param_value_encode(name.encode("ascii"), v.params[name], mav.MAV_PARAM_TYPE_REAL32,
                                        len(names), names.index(name)))

    # -- requests from a ground station ----------------------------------------------------------
    def _addressed(self, msg) -> list[Vehicle]:
        target = getattr(msg, "target_system", None)
        if target is None:
            return []
        comp = getattr(msg, "target_component", 0)
        return [v for v in self.vehicles if target in (0, v.sysid) and comp in (0, COMPID)]

    def _handle(self, msg) -> None:
        kind = msg.get_type()
        src = (msg.get_srcSystem(), msg.get_srcComponent())
        if kind == "BAD_DATA" or src[0] in (v.sysid for v in self.vehicles):
            return
        if kind == "HEARTBEAT":
            if src not in self.ground_stations:
                # A ground station just connected: answer at once rather than at the next tick.
                self.ground_stations.add(src)
                for v in self.vehicles:
                    self._heartbeat(v)
            return
        for v in self._addressed(msg):
            handler = getattr(self, "_on_" + kind.lower(), None)
            if handler is not None:
                handler(v, msg, src)
            elif kind in _REFUSED_MISSION_WRITES:
                v.send(v.mav.mission_ack_encode(*src, mav.MAV_MISSION_DENIED, getattr(msg, "mission_type", 0)))

    def _on_param_request_list(self, v: Vehicle, msg, src) -> None:
        for name in v.params:
            self._send_param(v, name)

    def _on_param_request_read(self, v: Vehicle, msg, src) -> None:
        names = list(v.params)
        if 0 <= msg.param_index < len(names):
            self._send_param(v, names[msg.param_index])
        elif msg.param_index < 0 and msg.param_id in v.params:
            self._send_param(v, msg.param_id)

    def _on_param_set(self, v: Vehicle, msg, src) -> None:
        if msg.param_id in v.params:
            self._send_param(v, msg.param_id)   # the value it keeps: the write is refused
            self.statustext(f"{msg.param_id} is read-only: the ground station only watches",
                            mav.MAV_SEVERITY_WARNING, v.sysid)

    def _on_mission_request_list(self, v: Vehicle, msg, src) -> None:
        kind = getattr(msg, "mission_type", mav.MAV_MISSION_TYPE_MISSION)
        count = len(v.mission) if kind == mav.MAV_MISSION_TYPE_MISSION else 0
        v.send(v.mav.mission_count_encode(*src, count, kind))

    def _mission_item(self, v: Vehicle, msg, src, as_int: bool) -> None:
        kind = getattr(msg, "mission_type", mav.MAV_MISSION_TYPE_MISSION)
        if kind != mav.MAV_MISSION_TYPE_MISSION or not 0 <= msg.seq < len(v.mission):
            v.send(v.mav.mission_ack_encode(*src, mav.MAV_MISSION_INVALID_SEQUENCE, kind))
            return
        w = v.mission[msg.seq]
        current = int(msg.seq == min(v.mission_current or 0, len(v.mission) - 1))
        if as_int:
            v.send(v.mav.mission_item_int_encode(*src, msg.seq, mav.MAV_FRAME_GLOBAL, mav.MAV_CMD_NAV_WAYPOINT,
                                                 current, 1, 0.0, 0.0, 0.0, math.nan, round(w.lat_deg * 1e7),
                                                 round(w.lon_deg * 1e7), w.alt_msl_m, kind))
        else:
            v.send(v.mav.mission_item_encode(*src, msg.seq, mav.MAV_FRAME_GLOBAL, mav.MAV_CMD_NAV_WAYPOINT,
                                             current, 1, 0.0, 0.0, 0.0, math.nan, w.lat_deg, w.lon_deg,
                                             w.alt_msl_m, kind))

    def _on_mission_request_int(self, v: Vehicle, msg, src) -> None:
        self._mission_item(v, msg, src, as_int=True)

    def _on_mission_request(self, v: Vehicle, msg, src) -> None:
        self._mission_item(v, msg, src, as_int=False)

    def _on_mission_set_current(self, v: Vehicle, msg, src) -> None:
        if v.mission:   # unchanged: the firmware switches waypoints itself
            self.mission_progress(v.mission_current or 0)

    def _on_command_long(self, v: Vehicle, msg, src) -> None:
        cmd, result = msg.command, mav.MAV_RESULT_UNSUPPORTED
        if cmd == mav.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES or (
                cmd == mav.MAV_CMD_REQUEST_MESSAGE and round(msg.param1) == mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION):
            v.send(v.mav.autopilot_version_encode(_CAPABILITIES, 0, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8,
                                                  0, 0, v.sysid))
            result = mav.MAV_RESULT_ACCEPTED
        elif cmd == mav.MAV_CMD_REQUEST_MESSAGE and round(msg.param1) == mav.MAVLINK_MSG_ID_HOME_POSITION:
            if v.home is not None:
                self._send_home(v, v.home, self._t_s)
                result = mav.MAV_RESULT_ACCEPTED
            else:
                result = mav.MAV_RESULT_TEMPORARILY_REJECTED
        elif cmd == mav.MAV_CMD_REQUEST_MESSAGE:
            result = mav.MAV_RESULT_DENIED
        v.send(v.mav.command_ack_encode(cmd, result, 0, 0, *src))

    _on_command_int = _on_command_long
