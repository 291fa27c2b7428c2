"""Every component's parameters come from the configuration model, key by key.

Each table below is written from the component's own definition (the listing's names
in firmware_model/build.py, GpsConfig's fields, CopilotParams', the IR pairs'), not from
the model's ``to``/``via`` declarations: a wrong mapping in the model (another build
constant, a lost sign flip, degrees where radians are due) fails here.
"""
import dataclasses
import datetime
import math

import pytest

from firmware_model.build import LISTING_BUILD
from firmware_model.serve import build_from_json
from hil import compose, config
from hil.config import default_config, loads_config
from hil.pilot.pilots import StickEntry
from hil.pilot.switch import SwitchGlitch, Window
from hil.sensors.gps import GpsConfig
from hil.world import World


def keys(section):
    return set(config.keys_of(config.SECTIONS[section]))


def changed(a, b) -> dict:
    """The fields of two dataclass records that differ: name -> value in ``b``."""
    return {f.name: getattr(b, f.name) for f in dataclasses.fields(a) if getattr(a, f.name) != getattr(b, f.name)}


def with_set(section, name, value):
    return loads_config("", "t.toml", [f"{section}.{name}={value}"])


# [firmware] key -> (another valid value as TOML, build constant, its value in the build).
# Build constant names and units: firmware_model/build.py (the listing's names); the
# listing stores the origin longitude west positive, the host east positive.
FIRMWARE = {
    "origin_lat_deg": ("30.25", "origin_lat_deg", 30.25),
    "origin_lon_deg": ("-97.75", "origin_lon_deg", 97.75),
    "waypoints": ("[[0, 0], [250, -100]]", "waypoints", ((0.0, 0.0), (250.0, -100.0)) + ((0.0, 0.0),) * 13),
    "h_d_m": ("1200", "h_d", 1200),
    "kp_roll": ("2.0", "kProll", 2.0),
    "kp_pitch": ("0.05", "kPpitch", 0.05),
    "ki_pitch": ("0.001", "kIpitch", 0.001),
    "max_bank_deg": ("30", "maxBank", 30),
    "max_pitch_deg": ("15", "maxPitch", 15),
    "switch_threshold": ("0.9", "switch_threshold", 0.9),
    "tau_m": ("35", "tau", 35),
    "chi_inf_deg": ("60", "xe_deg", 60),
    "vf_exponent": ("3", "kp", 3),
    "vmax_v": ("3.2", "Vmax", 3.2),
    "voffset_v": ("1.5", "Voffset", 1.5),
    "framing": ('"table-7.1"', "framing", "table-7.1"),
    "override_isr": ("true", "override_isr", True),
}


def test_the_default_firmware_section_builds_the_listing():
    assert build_from_json(compose.firmware_build_json(default_config())) == LISTING_BUILD


def test_every_firmware_key_is_in_the_table():
    assert set(FIRMWARE) == keys("firmware")


@pytest.mark.parametrize("name", sorted(FIRMWARE))
def test_each_firmware_key_changes_exactly_its_build_constant(name):
    value, constant, expected = FIRMWARE[name]
    build = build_from_json(compose.firmware_build_json(with_set("firmware", name, value)))
    assert changed(LISTING_BUILD, build) == {constant: expected}
    assert type(getattr(build, constant)) is type(getattr(LISTING_BUILD, constant))


# [firmware] keys the host's waypoint monitor takes too (hil/guidance.py: the switching
# rule and the vector field, with the approach angle in radians).
MONITOR = {
    "switch_threshold": ("0.9", "switch_threshold", 0.9),
    "tau_m": ("35", "tau_m", 35.0),
    "chi_inf_deg": ("60", "chi_inf_rad", math.pi / 3),
    "vf_exponent": ("3", "kp", 3.0),
}


def test_the_default_monitor_is_the_listings():
    m = compose.waypoint_monitor(default_config())
    assert (m.switch_threshold, m.tau_m, m.chi_inf_rad, m.kp) == (0.8, 20.0, math.radians(45), 5.0)
    assert m.waypoints_ne_m == [tuple(p) for p in default_config().scenario.waypoints]


@pytest.mark.parametrize("name", sorted(MONITOR))
def test_firmware_keys_reach_the_waypoint_monitor(name):
    value, param, expected = MONITOR[name]
    base, mon = compose.waypoint_monitor(default_config()), compose.waypoint_monitor(with_set("firmware", name, value))
    diff = {f: getattr(mon, f) for f in ("switch_threshold", "tau_m", "chi_inf_rad", "kp")
            if getattr(mon, f) != getattr(base, f)}
    assert diff.keys() == {param} and diff[param] == pytest.approx(expected, rel=1e-15)


# [section] key -> (another valid value as TOML, GpsConfig field, its value there).
# Field names and units: hil/sensors/gps.py GpsConfig; course_mag switches the IGRF
# magnetic variation on; start and reacquisition take the Garmin GPS 15L's times from its
# Technical Specifications 1.5.4.2 (warm start 15 s, reacquisition 2 s).
GPS = {
    ("gps", "receiver"): ('"sirf-nmea"', "receiver", "sirf-nmea"),
    ("gps", "start"): ('"warm"', "ttff_s", 15.0),
    ("gps", "reacquisition"): ("true", "reacquisition_s", 2.0),
    ("gps", "dgps"): ('"rtcm"', "dgps", "rtcm"),
    ("gps", "dgps_age_s"): ("7.5", "dgps_age_s", 7.5),
    ("gps", "dgps_station"): ("513", "dgps_station", 513),
    ("gps", "talker"): ('"GN"', "talker", "GN"),
    ("gps", "geoid_sep_m"): ("-30.5", "geoid_sep_m", -30.5),
    ("gps", "hdop"): ("2.5", "hdop", 2.5),
    ("gps", "num_sats"): ("5", "num_sats", 5),
    ("gps", "pos_noise_m"): ("3", "pos_noise_m", 3.0),
    ("gps", "alt_noise_m"): ("4", "alt_noise_m", 4.0),
    ("gps", "vel_noise_mps"): ("0.5", "vel_noise_mps", 0.5),
    ("gps", "latency_s"): ("0.25", "latency_s", 0.25),
    ("gps", "mode_field"): ("true", "mode_field", True),
    ("gps", "course_mag"): ("true", "magnetic", True),
    ("scenario", "start_utc"): ('"12:00:01"', "start_utc_s", 12 * 3600 + 1),
    ("scenario", "start_date"): ("2010-01-02", "start_date", datetime.date(2010, 1, 2)),
}


def test_the_default_gps_section_is_the_receivers_default():
    assert compose.gps_config(default_config()) == GpsConfig()


#: [gps] keys the receiver model does not take: a capture replaces it (hil/sensors/capture.py).
NOT_RECEIVER = {"capture", "capture_origin"}


def test_every_gps_key_is_in_the_table():
    assert {name for section, name in GPS if section == "gps"} == keys("gps") - NOT_RECEIVER


@pytest.mark.parametrize("section, name", sorted(GPS))
def test_each_gps_key_changes_exactly_its_receiver_setting(section, name):
    value, param, expected = GPS[section, name]
    gps = compose.gps_config(with_set(section, name, value))
    assert changed(GpsConfig(), gps) == {param: expected}


# World: [ir] -> the three IR pairs (hil/sensors/ir.py IrPairParams), [copilot] ->
# CopilotParams (hil/actuation/copilot.py; limits in radians), [wind] -> the NED wind,
# [aircraft] thrust -> the thrust control. Each entry: what the world holds.
def ir_pairs(w):
    return {f"{p}.{f}": getattr(getattr(w.ir, p), f) for p in ("roll", "pitch", "vertical")
            for f in ("vmax_v", "voffset_v")}


WORLD = {
    ("ir", "roll_vmax_v"): ("2.8", ir_pairs, "roll.vmax_v", 2.8),
    ("ir", "roll_voffset_v"): ("1.5", ir_pairs, "roll.voffset_v", 1.5),
    ("ir", "pitch_vmax_v"): ("2.9", ir_pairs, "pitch.vmax_v", 2.9),
    ("ir", "pitch_voffset_v"): ("1.4", ir_pairs, "pitch.voffset_v", 1.4),
    ("ir", "vertical_vmax_v"): ("3.1", ir_pairs, "vertical.vmax_v", 3.1),
    ("ir", "vertical_voffset_v"): ("1.7", ir_pairs, "vertical.voffset_v", 1.7),
    ("wind", "north_mps"): ("3", lambda w: dict(enumerate(w.wind_ned_mps)), 0, 3.0),
    ("wind", "east_mps"): ("-4", lambda w: dict(enumerate(w.wind_ned_mps)), 1, -4.0),
    ("wind", "down_mps"): ("0.5", lambda w: dict(enumerate(w.wind_ned_mps)), 2, 0.5),
    ("aircraft", "thrust"): ("20", lambda w: {"thrust": w.controls[3]}, "thrust", 20.0),
}
COPILOT = {
    "voffset_v": ("1.5", "voffset_v", 1.5),
    "vmax_v": ("3.1", "vmax_v", 3.1),
    "roll_kp": ("2", "roll_kp", 2.0),
    "roll_ki": ("0.25", "roll_ki", 0.25),
    "roll_kd": ("0.1", "roll_kd", 0.1),
    "pitch_kp": ("8", "pitch_kp", 8.0),
    "pitch_ki": ("0.5", "pitch_ki", 0.5),
    "pitch_kd": ("2", "pitch_kd", 2.0),
    "aileron_limit_deg": ("30", "aileron_limit_rad", math.pi / 6),
    "elevator_limit_deg": ("40", "elevator_limit_rad", 40 * math.pi / 180),
}


@pytest.fixture(scope="module")
def default_world():
    return World(default_config())


def test_every_component_key_of_the_world_is_in_a_table():
    assert {n for s, n in WORLD if s == "ir"} == keys("ir") - {"noise_v", "update_hz"}
    assert {n for s, n in WORLD if s == "wind"} == keys("wind")
    assert set(COPILOT) == keys("copilot")


@pytest.mark.parametrize("section, name", sorted(WORLD))
def test_each_world_key_changes_exactly_its_parameter(default_world, section, name):
    value, view, param, expected = WORLD[section, name]
    before, after = view(default_world), view(World(with_set(section, name, value)))
    assert {p: v for p, v in after.items() if before[p] != v} == {param: expected}


@pytest.mark.parametrize("name", sorted(COPILOT))
def test_each_copilot_key_changes_exactly_its_parameter(default_world, name):
    value, param, expected = COPILOT[name]
    world = World(with_set("copilot", name, value))
    diff = changed(default_world.copilot.params, world.copilot.params)
    assert diff.keys() == {param} and diff[param] == pytest.approx(expected, rel=1e-15)


def test_the_copilots_defaults_are_appendix_b(default_world):
    p = default_world.copilot.params
    # Appendix B attitudeStabilization: gains pitch 10/1/1, roll 1/0.5/0, limits 45 and 60 deg.
    assert (p.roll_kp, p.roll_ki, p.roll_kd, p.pitch_kp, p.pitch_ki, p.pitch_kd) == (1, 0.5, 0, 10, 1, 1)
    assert (p.aileron_limit_rad, p.elevator_limit_rad) == (math.radians(45), math.radians(60))
    assert p.elevator_trim_rad == math.radians(default_world.trim.elevator_deg)


def test_pressure_keys_reach_the_a0_voltage(default_world):
    from hil.sensors.pressure import pressure_sensor_v, static_pressure_sensor_v
    q_pa = default_world.outputs().dynamic_pressure_pa
    assert default_world.pressure_v() == pressure_sensor_v(q_pa)
    assert World(with_set("pressure", "enabled", "false")).pressure_v() == 0.0
    static = World(with_set("pressure", "sensor", '"static"'))
    assert static.pressure_v() == static_pressure_sensor_v(static.alt_msl_m())


@pytest.mark.parametrize("wind", [(10.0, 0.0, 0.0), (-25.0, 25.0, 0.0), (25.0, 0.0, 0.0), (0.0, 0.0, 10.0)])
def test_the_start_airspeed_is_relative_to_the_air(wind):
    # A tail wind as fast as the aircraft used to leave it no airspeed (a division by
    # zero in the first step); the start is trimmed in the air mass instead.
    n, e, d = wind
    cfg = loads_config("", "t.toml", [f"wind.north_mps={n}", f"wind.east_mps={e}", f"wind.down_mps={d}"])
    world = World(cfg)
    assert world.outputs().airspeed_mps == pytest.approx(cfg.scenario.start_airspeed_mps, rel=1e-12)
    assert world.outputs().alpha_rad == pytest.approx(math.radians(world.trim.alpha_deg), abs=1e-12)
    world.step(cfg.scenario.dt_s, 100)
    assert all(math.isfinite(x) for x in world.state)


# [section] key -> (another valid value as TOML, field of the safety pilot's PilotSetup,
# its value there). Field names and units: hil/pilot/switch.py (SwitchPwm, Window,
# SwitchGlitch), hil/pilot/f2012.py (F2012Params), hil/pilot/pilots.py (HomeParams,
# StickEntry); the home pilot's gains stay in degrees (per degree, per metre).
PILOT = {
    ("pilot", "mode"): ('"home"', "mode", "home"),
    ("pilot", "override"): ("[{start_s=5, end_s=9}]", "windows", (Window(5.0, 9.0),)),
    ("pilot", "stick"): ("[{t_s=6, roll_deg=10, pitch_deg=-2}]", "sticks", (StickEntry(6.0, 10.0, -2.0),)),
    ("pilot", "pwm_on_us"): ("2000", "pwm.on_us", 2000.0),
    ("pilot", "pwm_off_us"): ("1000", "pwm.off_us", 1000.0),
    ("pilot", "threshold_us"): ("1600", "f2012.threshold_us", 1600.0),
    ("pilot", "debounce_frames"): ("5", "f2012.debounce_frames", 5),
    ("pilot", "home_max_bank_deg"): ("20", "home.max_bank_deg", 20.0),
    ("pilot", "home_kp_course"): ("2", "home.kp_course", 2.0),
    ("pilot", "home_max_pitch_deg"): ("5", "home.max_pitch_deg", 5.0),
    ("pilot", "home_kp_alt"): ("1.5", "home.kp_alt_deg_per_m", 1.5),
    ("faults", "pilot_switch_glitch"): ("[{start_s=3, end_s=4, rate=0.5, width_us=0}]", "glitches",
                                        (SwitchGlitch(3.0, 4.0, 0.5, 0.0),)),
    ("scenario", "duration_s"): ("60", "duration_s", 60.0),
    ("scenario", "seed"): ("7", "seed", 7),
}


def flat(setup) -> dict:
    """PilotSetup's fields, nested records spelt ``pwm.on_us``."""
    out = {}
    for f in dataclasses.fields(setup):
        v = getattr(setup, f.name)
        if dataclasses.is_dataclass(v):
            out.update({f"{f.name}.{g.name}": getattr(v, g.name) for g in dataclasses.fields(v)})
        else:
            out[f.name] = v
    return out


def test_every_pilot_key_is_in_the_table():
    assert {n for s, n in PILOT if s == "pilot"} == keys("pilot")


def test_the_default_pilot_is_the_documented_one():
    # docs/pilot-override.md: 1900 / 1100 us switch, 1500 us threshold, 3 frames debounce.
    setup = compose.pilot_setup(default_config())
    assert (setup.pwm.on_us, setup.pwm.off_us, setup.f2012.threshold_us, setup.f2012.debounce_frames) == (
        1900.0, 1100.0, 1500.0, 3)
    assert (setup.mode, setup.windows, setup.sticks, setup.glitches) == ("level", (), (), ())


@pytest.mark.parametrize("section, name", sorted(PILOT))
def test_each_pilot_key_changes_exactly_its_setting(section, name):
    value, param, expected = PILOT[section, name]
    base, got = flat(compose.pilot_setup(default_config())), flat(compose.pilot_setup(with_set(section, name, value)))
    assert {p: v for p, v in got.items() if base[p] != v} == {param: expected}


def test_one_list_of_baud_rates():
    from hil import link
    assert link.STANDARD_BAUD_RATES is config.STANDARD_BAUDS


def test_receiver_names_of_the_model_are_the_profiles():
    import typing

    from hil.config import Receiver
    from nmea.profiles import PROFILES
    assert set(typing.get_args(Receiver)) == set(PROFILES)
