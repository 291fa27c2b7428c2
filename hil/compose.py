"""Every component's parameters, derived from the one configuration model.

The model (:mod:`hil.config`) says on each key which parameter it sets (``to``) and how
the value is transformed on the way (``via``); this module gathers them into the records
the components take: the GPS receiver's :class:`~hil.sensors.gps.GpsConfig`, the
emulated firmware's build constants (``firmware-model serve --build-json``), the IR
pairs, the co-pilot, the wind and the host's waypoint monitor. Nothing else maps
configuration keys to parameters.
"""
from __future__ import annotations

import functools
import hashlib
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from hil import config as _config

#: The transforms a key may name in ``via``.
TRANSFORMS: dict[str, Callable[[Any], Any]] = {
    "": lambda v: v,
    "float": float,
    "radians": math.radians,
    # The listing stores the origin longitude west positive (101.878); the host east positive.
    "west_positive": lambda lon_deg: -lon_deg,
    # JSON has no tuples: waypoints go to the board as lists of [north_m, east_m].
    "pairs": lambda points: [list(p) for p in points],
    # "profile": the receiver profile's own talker (the receiver model takes "").
    "profile_talker": lambda talker: "" if talker == "profile" else talker,
    "seconds_of_day": lambda t: t.hour * 3600 + t.minute * 60 + t.second,
}


def params(cfg: "_config.BenchConfig", component: str) -> dict[str, Any]:
    """The parameters of ``component`` the configuration sets, by the model's ``to``/``via``.

    Parameters
    ----------
    cfg : hil.config.BenchConfig
    component : str
        ``build``, ``gps``, ``copilot``, ``ir_roll``, ``ir_pitch``, ``ir_vertical``,
        ``wind``, ``monitor``, ``switch``, ``f2012`` or ``home``.

    Returns
    -------
    dict
        Parameter name -> value, in the order of the keys in the model.
    """
    out: dict[str, Any] = {}
    for section, cls in _config.SECTIONS.items():
        values = getattr(cfg, section)
        for k in _config.keys_of(cls).values():
            for target, via in k.targets:
                name, _, param = target.partition(".")
                if name == component:
                    out[param] = TRANSFORMS[via](getattr(values, k.name))
    return out


def firmware_build(cfg) -> dict[str, Any]:
    """The emulated firmware's build constants (listing names) from ``[firmware]``."""
    return params(cfg, "build")


def firmware_build_json(cfg) -> str:
    """The build constants as ``firmware-model serve --build-json`` takes them."""
    return json.dumps(firmware_build(cfg))


def gps_config(cfg):
    """The receiver model's fault-free settings from ``[scenario]`` and ``[gps]`` (its
    faults, dropouts and glitches among them, are :class:`hil.faults.FaultyReceiver`'s)."""
    from hil.sensors.gps import GpsConfig
    from nmea.profiles import PROFILES
    sc, g = cfg.scenario, cfg.gps
    profile = PROFILES[g.receiver]
    return GpsConfig(
        start_utc_s=TRANSFORMS["seconds_of_day"](sc.start_utc), start_date=sc.start_date,
        **params(cfg, "gps"),
        # The profile states its own acquisition times; the keys pick which apply.
        ttff_s=0.0 if g.start == "running" else getattr(profile, f"{g.start}_start_s"),
        reacquisition_s=(profile.reacquisition_s or 0.0) if g.reacquisition else 0.0)


def ir_pairs(cfg) -> tuple:
    """The roll, pitch and vertical :class:`~hil.sensors.ir.IrPairParams` of ``[ir]``."""
    from hil.sensors.ir import IrPairParams
    return tuple(IrPairParams(**params(cfg, f"ir_{pair}")) for pair in ("roll", "pitch", "vertical"))


def copilot_params(cfg, elevator_trim_rad: float = 0.0):
    """The FS-8 :class:`~hil.actuation.copilot.CopilotParams` of ``[copilot]``, with the
    transmitter's elevator trim (rad; the trim solution's elevator)."""
    from hil.actuation.copilot import CopilotParams
    return CopilotParams(**params(cfg, "copilot"), elevator_trim_rad=elevator_trim_rad)


def wind_ned_mps(cfg) -> tuple[float, float, float]:
    """The steady wind of ``[wind]`` (m/s, towards north, east, down)."""
    w = params(cfg, "wind")
    return float(w["north_mps"]), float(w["east_mps"]), float(w["down_mps"])


def waypoint_monitor(cfg):
    """The host's :class:`~hil.guidance.WaypointMonitor`: the scored path of
    ``[scenario]`` followed by the firmware's switching and vector-field constants."""
    from hil.guidance import WaypointMonitor
    return WaypointMonitor([tuple(w) for w in cfg.scenario.waypoints], **params(cfg, "monitor"))


def pilot_setup(cfg):
    """The safety pilot's :class:`~hil.pilot.session.PilotSetup` from ``[pilot]`` (switch
    PWM, F2012, the "home" pilot) and the switch glitches of ``[faults]``."""
    from hil.pilot.f2012 import F2012Params
    from hil.pilot.pilots import HomeParams, StickEntry
    from hil.pilot.session import PilotSetup
    from hil.pilot.switch import SwitchGlitch, SwitchPwm, Window
    p, sc = cfg.pilot, cfg.scenario
    return PilotSetup(
        mode=p.mode, windows=tuple(Window(w.start_s, w.end_s) for w in p.override),
        sticks=tuple(StickEntry(s.t_s, s.roll_deg, s.pitch_deg) for s in p.stick),
        glitches=tuple(SwitchGlitch(g.start_s, g.end_s, g.rate, g.width_us) for g in cfg.faults.pilot_switch_glitch),
        pwm=SwitchPwm(**params(cfg, "switch")), f2012=F2012Params(**params(cfg, "f2012")),
        home=HomeParams(**params(cfg, "home")), duration_s=sc.duration_s, seed=sc.seed)


def envelope_limits(cfg):
    """The :class:`~hil.envelope.EnvelopeLimits` of ``[aircraft]`` and the ground of ``[scenario]``."""
    from hil.envelope import EnvelopeLimits
    a = cfg.aircraft
    return EnvelopeLimits(alpha_min_deg=a.alpha_min_deg, alpha_max_deg=a.alpha_max_deg, beta_max_deg=a.beta_max_deg,
                          airspeed_min_mps=a.airspeed_min_mps, airspeed_max_mps=a.airspeed_max_mps,
                          ground_alt_msl_m=cfg.scenario.ground_alt_msl_m)


@dataclass(frozen=True)
class ModelBoardSetup:
    """What the design board (:mod:`hil.model.board`) takes from the configuration.

    Attributes
    ----------
    origin_lat_deg, origin_lon_deg : float
        The firmware's origin (deg, east positive): where its local frame is.
    roll_pair, pitch_pair : hil.sensors.ir.IrPairParams
        The IR pairs the design inverts eq. 4.1 with.
    pitot : bool
        Airspeed from the pitot sensor on A0 (else the ground speed).
    truth : bool
        ``[model] measurements = "truth"``: the state from the world, not the sensors.
    thrust_n : float
        The thrust chapter 6.1.4 takes as known (N).
    dac_vmax_v, dac_voffset_v : float
        The listing's actuatePitch/actuateBank constants (V).
    framing : str
        The telemetry record's framing (``[firmware] framing``).
    new_computer : callable
        A fresh design computer, at each power-on (:func:`design_computer`).
    """

    origin_lat_deg: float
    origin_lon_deg: float
    roll_pair: Any
    pitch_pair: Any
    pitot: bool
    truth: bool
    thrust_n: float
    dac_vmax_v: float
    dac_voffset_v: float
    framing: str
    new_computer: Callable[[], Any]


def known_thrust_n(cfg) -> float:
    """The thrust chapter 6.1.4 takes as known (N): the configured one, or the trim thrust
    the world starts with."""
    thrust, sc = cfg.aircraft.thrust, cfg.scenario
    if thrust != "trim":
        return float(thrust)
    from hil.dynamics.trim import trim
    return trim(sc.start_airspeed_mps, altitude_m=sc.start_alt_msl_m).thrust_n


def model_board_setup(cfg) -> ModelBoardSetup:
    """The :class:`ModelBoardSetup` of ``[firmware]``, ``[ir]``, ``[pressure]``, ``[model]``
    and the known thrust."""
    fw, pressure = cfg.firmware, cfg.pressure
    roll, pitch, _vertical = ir_pairs(cfg)
    return ModelBoardSetup(
        origin_lat_deg=fw.origin_lat_deg, origin_lon_deg=fw.origin_lon_deg, roll_pair=roll, pitch_pair=pitch,
        pitot=pressure.enabled and pressure.sensor == "airspeed", truth=cfg.model.measurements == "truth",
        thrust_n=known_thrust_n(cfg), dac_vmax_v=fw.vmax_v, dac_voffset_v=fw.voffset_v, framing=fw.framing,
        new_computer=functools.partial(design_computer, cfg))


def start_utc_iso(cfg) -> str:
    """The flight's start as summary.json and properties.json write it, ``YYYY-MM-DDTHH:MM:SSZ``."""
    sc = cfg.scenario
    return f"{sc.start_date}T{sc.start_utc}Z"


def run_settings(cfg) -> dict[str, Any]:
    """The settings that identify a run in ``properties.json`` (beside the firmware build
    and the changes from the file): what was flown, on which board, in which conditions."""
    b, sc = cfg.board, cfg.scenario
    return {"scenario": sc.name, "seed": sc.seed, "duration_s": sc.duration_s, "board": b.kind,
            "uart0": b.uart0 or None, "io": b.io or None, "baud": b.baud,
            "start_utc": start_utc_iso(cfg), "ground_alt_msl_m": sc.ground_alt_msl_m,
            "wind_ned_mps": list(wind_ned_mps(cfg)),
            "gps_pos_noise_m": cfg.gps.pos_noise_m, "ir_noise_v": cfg.ir.noise_v}


def pilot_session(cfg, trim_theta_rad: float):
    """The run's :class:`~hil.pilot.session.PilotSession`, or None when nothing in the
    configuration involves the F2012's line: no override windows, no switch glitches,
    and a build that does not listen to it (the listing's does not). A run without one
    imports nothing of hil.pilot but its package module.

    Parameters
    ----------
    trim_theta_rad : float
        The trim solution's pitch (rad): where the pilot's sticks start.
    """
    if not (cfg.pilot.override or cfg.faults.pilot_switch_glitch or cfg.firmware.override_isr):
        return None
    from hil.pilot.session import PilotSession
    return PilotSession(pilot_setup(cfg), trim_theta_rad)


def flight_steps(cfg) -> tuple[int, int]:
    """(physics steps per second, steps of the whole flight) of ``[scenario]``."""
    steps_per_s = round(1.0 / cfg.scenario.dt_s)
    return steps_per_s, round(cfg.scenario.duration_s * steps_per_s)


def steps(cfg):
    """The loop's :class:`~hil.loop.schedule.Steps` from ``[scenario]``, ``[ir] update_hz``
    and ``[output]`` (the configuration guarantees the rates divide the step rate; no
    states rows at all, but the first, when the logs are not written)."""
    from hil.loop.schedule import StepClock, Steps
    sps, total = flight_steps(cfg)
    out = cfg.output
    state_period = max(1, round(sps / out.states_rate_hz)) if out.logs else total + 1
    return Steps(sps, total, round(sps / cfg.ir.update_hz), state_period, StepClock(sps))


def loop_params(cfg):
    """The :class:`~hil.loop.params.LoopParams` of the bench's loop."""
    import datetime

    from hil.loop.params import LoopParams
    sc, fw, b = cfg.scenario, cfg.firmware, cfg.board
    return LoopParams(
        baud=b.baud, boot_s=b.boot_s, board_kind=b.kind, command_source=b.command_source,
        silent_limit=b.no_telemetry_timeout_epochs,
        start_utc=datetime.datetime.fromisoformat(f"{sc.start_date}T{sc.start_utc}"), track_name=sc.name,
        origin_deg=(sc.origin_lat_deg, sc.origin_lon_deg), seed=sc.seed, dac_v=(fw.vmax_v, fw.voffset_v),
        h_d_m=fw.h_d_m, criteria=cfg.criteria)


def fault_plan(cfg):
    """The run's :class:`~hil.faults.FaultPlan` from ``[faults]`` (None of them: no
    wrappers), the scenario seed, ``[ir] noise_v`` and the steady wind."""
    from hil.faults import FaultPlan
    return FaultPlan(cfg.faults if cfg.faults.any() else None, cfg.scenario.seed, cfg.ir.noise_v,
                     wind_ned_mps(cfg), flight_steps(cfg)[0])


def gps_source(cfg, frame, faults):
    """The run's :class:`~hil.loop.gps.GpsSource`: the receiver model of ``[gps]`` in
    its faults, or a recorded log (``gps.capture``) played at ``board.baud``."""
    from hil.loop.gps import GpsSource
    from hil.sensors.gps import GpsReceiver
    receiver = faults.receiver(GpsReceiver(gps_config(cfg), frame, seed=cfg.scenario.seed))
    capture = None
    if cfg.gps.capture:
        from hil.sensors.capture import CapturePlayer, read_capture
        capture = CapturePlayer(read_capture(cfg.gps.capture), cfg.board.baud)
    # The receiver needs the truth of every step when its fix is older than its epoch.
    observes = cfg.gps.latency_s > 0 or bool(cfg.faults.gps_latency)
    return GpsSource(receiver, capture, observes, flight_steps(cfg)[0])


def board(cfg, run_dir, io_log, wait: bool = True):
    """The run's board per ``[board]``: the emulated or native firmware (on ptys, or in
    this process over memory links), a real board on serial ports, or the design board.
    ``wait=False``: an emulated board's process is left to boot (``become_ready()``).
    Raises BoardFailure, LinkError, or FirmwareBuildError (a bad input) for a native build."""
    from hil.boards import EmulatedBoard, InProcessBoard, SerialBoard
    b = cfg.board
    if b.kind == "model":
        from hil.model.board import ModelBoard
        return ModelBoard(model_board_setup(cfg), timeout_s=b.board_timeout_s, io_log=io_log)
    stderr_path = run_dir / "board-stderr.log"
    common = {"timeout_s": b.board_timeout_s, "io_log": io_log, "stderr_path": stderr_path}
    if b.kind == "emulated":
        if b.link == "memory":
            return InProcessBoard(firmware_build_json(cfg), **common)
        return EmulatedBoard(firmware_build_json(cfg), wait=wait, **common)
    if b.kind == "native":
        from hil.firmware_build import build_firmware
        from hil.report.native import COVERAGE_DIR, NATIVE_STATS
        built = build_firmware(b)       # FirmwareBuildError: a bad input (exit 2)
        native = {"directory": built.directory, "stats": str(run_dir / NATIVE_STATS),
                  "coverage": str(run_dir / COVERAGE_DIR) if b.coverage else None}
        if b.link == "memory" and not b.coverage:     # gcov counts per process: a coverage build gets its own
            return InProcessBoard(native=native, **common)
        return EmulatedBoard("{}", wait=wait, native=native, **common)
    return SerialBoard(b.uart0, b.io or None, baud=b.baud, timeout_s=b.board_timeout_s, io_log=io_log,
                       io_baud=b.io_baud)


def run_outputs(cfg):
    """The :class:`~hil.loop.params.RunOutputs` of ``[output]``, ``[board]`` and ``[scenario]``."""
    from hil.loop.params import RunOutputs
    return RunOutputs(plots=cfg.output.plots, logs=cfg.output.logs, board_kind=cfg.board.kind,
                      scenario_name=cfg.scenario.name, out_dir=cfg.output.dir)


def capture_setup(cfg):
    """The configuration a capture run flies, the log and what to tell the user about it.

    With ``gps.capture_origin = "first-fix"`` the world origin is the log's first fix and
    the emulated firmware's origin is that fix as the firmware reads it, so that the
    board's positions are relative to where the log starts. Returns ``(cfg, capture,
    notes)``; without a capture ``(cfg, None, [])``. Raises CaptureError (a ConfigError)
    for a log that cannot be played.
    """
    if not cfg.gps.capture:
        return cfg, None, []
    import dataclasses

    import msgspec

    from hil.sensors.capture import capture_notes, read_capture
    capture = read_capture(cfg.gps.capture)
    notes, origins = capture_notes(capture)
    if origins is None or cfg.gps.capture_origin != "first-fix":
        return cfg, capture, notes
    lat, lon, fw_lat, fw_lon = origins
    sc = msgspec.structs.replace(cfg.scenario, origin_lat_deg=lat, origin_lon_deg=lon)
    fw = msgspec.structs.replace(cfg.firmware, origin_lat_deg=fw_lat, origin_lon_deg=fw_lon)
    notes.append(f"[gps] capture {capture.path}: world origin at the first fix ({lat:.6f}, "
                 f"{lon:.6f}); emulated firmware origin ({fw_lat:.6f}, {fw_lon:.6f})")
    return dataclasses.replace(cfg, scenario=sc, firmware=fw), capture, notes


def world_setup(cfg):
    """The :class:`~hil.world_setup.WorldSetup` of ``[scenario]``, ``[gps]``,
    ``[aircraft]``, ``[ir]`` and ``[pressure]``."""
    from hil.world_setup import WorldSetup
    sc, a, pc = cfg.scenario, cfg.aircraft, cfg.pressure
    return WorldSetup(
        start_airspeed_mps=sc.start_airspeed_mps, start_alt_msl_m=sc.start_alt_msl_m,
        start_heading_deg=sc.start_heading_deg, start_north_m=sc.start_north_m, start_east_m=sc.start_east_m,
        start_trimmed=sc.start_trimmed, geoid_sep_m=cfg.gps.geoid_sep_m,
        thrust_n=None if a.thrust == "trim" else float(a.thrust), ir_noise_v=cfg.ir.noise_v,
        pressure_sensor=pc.sensor if pc.enabled else None, pressure_noise_v=pc.noise_v)


def run_context(cfg):
    """The :class:`~hil.groundstation.context.RunContext` of ``[scenario]`` and the altitude
    set point, as the run's ``summary.json`` will say it."""
    from hil.earth import LocalFrame
    from hil.groundstation.context import RunContext, utc_of
    sc = cfg.scenario
    frame = LocalFrame(sc.origin_lat_deg, sc.origin_lon_deg, 0.0)
    return RunContext([tuple(frame.ned_to_geodetic(n, e, 0.0)[:2]) for n, e in sc.waypoints],
                      float(cfg.firmware.h_d_m), utc_of(start_utc_iso(cfg)), sc.name,
                      float(sc.ground_alt_msl_m))


def telemetry_decoder(cfg):
    """The run's one decoder of the board's downlink (uart0 TX): the firmware's framing,
    the hemispheres of the first waypoint (the board sends unsigned degrees)."""
    from hil.telemetry import TelemetryDecoder
    return TelemetryDecoder(cfg.firmware.framing, *run_context(cfg).hemispheres)


def ground_station(cfg):
    """What ``hil run``'s ground station is built from
    (:class:`~hil.groundstation.context.RunSetup`): the run's context, the IR pairs'
    neutral outputs of ``[ir]``, the firmware build and the simulation's settings as the
    vehicles' parameters."""
    from hil.groundstation.attitude import IrCalibration
    from hil.groundstation.context import RunSetup
    fw, sc = cfg.firmware, cfg.scenario
    firmware = {
        "FW_KP_ROLL": fw.kp_roll, "FW_KP_PITCH": fw.kp_pitch, "FW_KI_PITCH": fw.ki_pitch,
        "FW_MAX_BANK_DEG": fw.max_bank_deg, "FW_MAX_PITCH_DEG": fw.max_pitch_deg,
        "FW_H_D_M": fw.h_d_m, "FW_TAU_M": fw.tau_m, "FW_CHI_INF_DEG": fw.chi_inf_deg,
        "FW_VF_EXP": fw.vf_exponent, "FW_SWITCH_THR": fw.switch_threshold,
        "FW_VMAX_V": fw.vmax_v, "FW_VOFFSET_V": fw.voffset_v}
    truth = {
        "SIM_SEED": sc.seed, "SIM_DT_S": sc.dt_s, "WIND_N_MPS": cfg.wind.north_mps,
        "WIND_E_MPS": cfg.wind.east_mps, "WIND_D_MPS": cfg.wind.down_mps, "IR_NOISE_V": cfg.ir.noise_v,
        "GPS_NOISE_M": cfg.gps.pos_noise_m}
    return RunSetup(
        context=run_context(cfg),
        calibration=IrCalibration(roll_voffset_v=cfg.ir.roll_voffset_v, pitch_voffset_v=cfg.ir.pitch_voffset_v),
        firmware_params={k: float(v) for k, v in firmware.items()},
        truth_params={k: float(v) for k, v in truth.items()},
        origin_lat_lon_deg=(sc.origin_lat_deg, sc.origin_lon_deg),
        waypoints_ne_m=tuple((float(n), float(e)) for n, e in sc.waypoints), paced=cfg.board.kind == "emulated")


#: Environment variable naming the firmware build under test (a real board's image hash,
#: a commit id); without it an emulated build is named by the hash of its constants.
FIRMWARE_BUILD_ENV = "HIL_FIRMWARE_BUILD"


def firmware_build_name(cfg, board_kind: str) -> str:
    """The firmware build's name: ``$HIL_FIRMWARE_BUILD``, else for a board the host
    builds (emulated) ``emulated-`` and the first 16 hex digits of the SHA-256 of its
    build constants, for a native board its build's name (``native-`` and the first 12 of
    its hash), else ``unknown`` (a real board says nothing about its image)."""
    given = os.environ.get(FIRMWARE_BUILD_ENV, "").strip()
    if given:
        return given
    if board_kind == "serial":
        return "unknown"
    if board_kind == "native":
        from hil.firmware_build import build_firmware
        return build_firmware(cfg.board).name      # built already for the run: remembered
    return "emulated-" + hashlib.sha256(firmware_build_json(cfg).encode()).hexdigest()[:16]


def config_changes(cfg) -> dict[str, dict] | None:
    """Where the run's configuration differs from its file (``--set``, ``--board`` ...):
    ``{"firmware.override_isr": {"file": false, "run": true}}``; None when the file
    cannot be read again (a configuration from text, a file gone since)."""
    import msgspec

    from hil.config import SECTIONS, ConfigError, load_config
    try:
        base = load_config(cfg.source) if cfg.source and Path(cfg.source).is_file() else None
    except ConfigError:
        base = None
    if base is None:
        return None
    out = {}
    for section in SECTIONS:
        ran, filed = (msgspec.to_builtins(getattr(c, section)) for c in (cfg, base))
        for name in ran:
            if ran[name] != filed.get(name):
                out[f"{section}.{name}"] = {"file": filed.get(name), "run": ran[name]}
    return out


def run_identity(cfg, scenario_file: str | None = None) -> dict:
    """The identifying settings of a run, as ``properties.json`` holds them: what was
    flown, the conditions it was flown in (start, wind, noise) and the differences from
    the configuration file."""
    settings = run_settings(cfg)
    head = {k: settings.pop(k) for k in ("scenario", "seed", "duration_s")}
    return {"config": str(cfg.source or ""), "scenario_file": scenario_file, **head,
            "firmware_build": firmware_build_name(cfg, settings["board"]), **settings,
            "config_changes": config_changes(cfg)}


def recorder_params(cfg):
    """The :class:`~hil.loop.params.RecorderParams` of the run's epoch recorder."""
    from hil.loop.params import RecorderParams
    sc = cfg.scenario
    return RecorderParams(decoder=telemetry_decoder(cfg), logs=bool(cfg.output.logs), scenario=sc.name,
                          start_utc_iso=start_utc_iso(cfg), h_d_m=cfg.firmware.h_d_m)


def board_link(cfg) -> str:
    """``[board] link``: ``pty`` or ``memory``."""
    return cfg.board.link


def kept_board(cfg) -> tuple[str | None, float]:
    """What a sweep's spare board is matched by: (the build constants of an emulated board
    on ptys, the only kind worth keeping between runs, or None; the board timeout, s)."""
    b = cfg.board
    keepable = b.kind == "emulated" and b.link != "memory"
    return (firmware_build_json(cfg) if keepable else None), b.board_timeout_s


def scored_waypoints_ne_m(cfg) -> list[tuple[float, float]]:
    """The scored path of ``[scenario]``: (north_m, east_m) of each waypoint."""
    assert cfg.scenario.waypoints is not None  # load_config fills it from [firmware]
    return [tuple(w) for w in cfg.scenario.waypoints]


def design_computer(cfg):
    """The model board's :class:`~hil.model.computer.DesignComputer`: the design of
    ``[model]`` on the ``[firmware]`` path (see docs/design.md)."""
    from hil.model.aero import DesignAirframe
    from hil.model.autopilot_fl import FlAutopilot, FlGains
    from hil.model.autopilot_pi import PiAutopilot, PiGains
    from hil.model.computer import DesignComputer
    from hil.model.guidance import VectorFieldParams
    fw, md = cfg.firmware, cfg.model
    field = VectorFieldParams(tuple(tuple(map(float, w)) for w in fw.waypoints), tau_m=float(fw.tau_m),
                              chi_inf_rad=math.radians(fw.chi_inf_deg), exponent=float(fw.vf_exponent),
                              switch_threshold=fw.switch_threshold, rate_term=md.vf_rate_term)
    bank_max, pitch_max = math.radians(md.max_bank_deg), math.radians(md.max_pitch_deg)
    autopilot: PiAutopilot | FlAutopilot
    if md.autopilot == "pi":
        autopilot = PiAutopilot(PiGains(md.kp_roll, md.kp_pitch, md.ki_pitch, bank_max, pitch_max))
    else:
        autopilot = FlAutopilot(FlGains(md.a_chi, md.k1, md.k2, bank_max, pitch_max))
    return DesignComputer(field, float(fw.h_d_m), autopilot, DesignAirframe(),
                          observer_gains=(md.epsilon, md.epsilon_h), climb_filter_s=md.climb_filter_s)
