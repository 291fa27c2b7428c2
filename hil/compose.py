"""Every component's parameters, derived from the one configuration model.

The model (:mod:`hil.config`) says on each key which parameter it sets (``to``) and how
the value is transformed on the way (``via``); this module gathers them into the records
the components take: the GPS receiver's :class:`~hil.sensors.gps.GpsConfig`, the
emulated firmware's build constants (``firmware-model serve --build-json``), the IR
pairs, the co-pilot, the wind and the host's waypoint monitor. Nothing else maps
configuration keys to parameters.
"""
from __future__ import annotations

import json
import math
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
    """The receiver model's settings from ``[scenario]``, ``[gps]`` and the GPS faults
    that are windows in the receiver's own model (dropouts, glitches)."""
    from hil.sensors.gps import Dropout, Glitch, GpsConfig
    from nmea.profiles import PROFILES
    f, sc, g = cfg.faults, cfg.scenario, cfg.gps
    profile = PROFILES[g.receiver]
    return GpsConfig(
        start_utc_s=TRANSFORMS["seconds_of_day"](sc.start_utc), start_date=sc.start_date,
        **params(cfg, "gps"),
        # The profile states its own acquisition times; the keys pick which apply.
        ttff_s=0.0 if g.start == "running" else getattr(profile, f"{g.start}_start_s"),
        reacquisition_s=(profile.reacquisition_s or 0.0) if g.reacquisition else 0.0,
        dropouts=tuple(Dropout(w.start_s, w.end_s, w.mode) for w in f.gps_dropout),
        glitches=tuple(Glitch(w.start_s, w.end_s, w.north_m, w.east_m, -w.up_m) for w in f.gps_glitch))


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


def run_context(cfg):
    """The :class:`~hil.groundstation.context.RunContext` of ``[scenario]`` and the altitude
    set point, as the run's ``summary.json`` will say it."""
    from hil.earth import LocalFrame
    from hil.groundstation.context import RunContext, utc_of
    sc = cfg.scenario
    frame = LocalFrame(sc.origin_lat_deg, sc.origin_lon_deg, 0.0)
    return RunContext([tuple(frame.ned_to_geodetic(n, e, 0.0)[:2]) for n, e in sc.waypoints],
                      float(cfg.firmware.h_d_m), utc_of(f"{sc.start_date}T{sc.start_utc}Z"), sc.name,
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
