"""The checks that involve more than one key, and the warnings of a legal configuration.

Each refusal is one :meth:`~hil.config.layers.Provenance.error` naming the key at fault
and the layer (file, ``--set``, scenario, sweep, test) that gave it or a key it involves.
"""

import datetime
import math
from typing import Any

from hil.config.keys import Key, keys_of, fmt, phrase
from hil.config.layers import ConfigError, Provenance
from hil.config.schema import (LISTING_UART0_BAUD, START_OFFSET_WARN_M, WIND_CHANGE_MAX_MPS, FirmwareConfig,
                               ScenarioConfig)
from hil.config.sections import BenchConfig
from hil.config.tomltext import shown, toml_value
from hil.config.windows import FaultsConfig, PilotConfig


def bad_value(ctx: Provenance, where: str, k: Key, v: Any, by: tuple[str, str],
              table: dict | None = None) -> ConfigError:
    """``LAYER: where key: expected <what the key accepts>, got <v>``."""
    return ctx.error(where, k.name, f"expected {phrase(k, table)}, got {shown(v)}", by)


def _divides(rate_hz: float, step_rate_hz: float) -> bool:
    n = step_rate_hz / rate_hz
    return rate_hz <= step_rate_hz * (1 + 1e-12) and abs(n - round(n)) < 1e-9 * n


def check_across(cfg: BenchConfig, ctx: Provenance) -> None:
    """Checks that involve more than one key."""
    sc, board = cfg.scenario, cfg.board
    lo, hi = (datetime.date.fromisoformat(keys_of(ScenarioConfig)["start_date"].x(b)) for b in ("ge_date", "le_date"))
    if not lo <= sc.start_date <= hi:
        raise bad_value(ctx, "[scenario]", keys_of(ScenarioConfig)["start_date"], sc.start_date,
                        ("scenario", "start_date"))
    t = sc.start_utc
    if t.tzinfo is not None or t.microsecond:
        raise bad_value(ctx, "[scenario]", keys_of(ScenarioConfig)["start_utc"], t, ("scenario", "start_utc"))
    steps_per_s = 1.0 / sc.dt_s
    if abs(steps_per_s - round(steps_per_s)) > 1e-9 * steps_per_s:
        raise ctx.error("[scenario]", "dt_s", f"expected a step that divides 1 s (e.g. 0.01), got {shown(sc.dt_s)}",
                        ("scenario", "dt_s"))
    for section, name in (("ir", "update_hz"), ("output", "states_rate_hz")):
        rate = getattr(getattr(cfg, section), name)
        if not _divides(rate, round(steps_per_s)):
            raise ctx.error(f"[{section}]", name, f"expected a rate that divides the step rate 1/dt_s = "
                            f"{round(steps_per_s)} Hz, got {shown(rate)}", (section, name), ("scenario", "dt_s"))
    if cfg.output.plots and not cfg.output.logs:
        raise ctx.error("[output]", "plots", "expected false when logs = false (the plots are drawn from "
                        "states.csv), got true", ("output", "plots"), ("output", "logs"))
    if board.kind == "native" and not board.firmware.strip():
        raise ctx.error("[board]", "firmware", 'expected the firmware\'s C files when kind = "native", got ""',
                        ("board", "firmware"), ("board", "kind"))
    if board.kind == "serial" and not board.uart0:
        raise ctx.error("[board]", "uart0", 'expected a port path or pyserial URL when kind = "serial", got ""',
                        ("board", "uart0"), ("board", "kind"))
    gps = cfg.gps
    if gps.start != "running":
        from nmea.profiles import PROFILES
        profile = PROFILES[gps.receiver]
        if getattr(profile, f"{gps.start}_start_s") is None:
            stated = [k for k in ("hot", "warm", "cold") if getattr(profile, f"{k}_start_s") is not None]
            raise ctx.error("[gps]", "start", f"expected one of the start times the {gps.receiver} profile states "
                            f"({', '.join(stated)}), got {shown(gps.start)}", ("gps", "start"), ("gps", "receiver"))
    from hil.bounded import input_problem    # "a directory", "no such file", ...
    if gps.capture and (problem := input_problem(gps.capture)):
        raise ctx.error("[gps]", "capture", f"expected a readable NMEA log file, got {shown(gps.capture)} "
                        f"({problem})", ("gps", "capture"))
    if board.kind == "serial" and board.command_source == "dac" and not board.io:
        raise ctx.error("[board]", "io", 'expected a port path or pyserial URL when command_source = "dac" '
                        'and kind = "serial", got ""', ("board", "io"), ("board", "command_source"), ("board", "kind"))
    f = cfg.faults
    for section, cls in (("faults", FaultsConfig), ("pilot", PilotConfig)):
        for kind, k in keys_of(cls).items():
            if k.base == "windows" and k.window.conflicts_by is not None:
                _check_overlaps(getattr(getattr(cfg, section), kind), kind, k.window.conflicts_by, ctx, section)
    p = cfg.pilot
    if not p.pwm_off_us < p.threshold_us < p.pwm_on_us:
        raise ctx.error("[pilot]", "threshold_us", f"expected a number between pwm_off_us ({fmt(p.pwm_off_us)}) and "
                        f"pwm_on_us ({fmt(p.pwm_on_us)}), got {shown(p.threshold_us)}", ("pilot", "threshold_us"),
                        ("pilot", "pwm_off_us"), ("pilot", "pwm_on_us"))
    for i, w in enumerate(f.ir_vmax):
        voffset = getattr(cfg.ir, f"{w.pair}_voffset_v")
        if not w.vmax_v > voffset:
            raise ctx.error(f"[[faults.ir_vmax]] #{i + 1}", "vmax_v", f"expected a number > [ir] {w.pair}_voffset_v "
                            f"({fmt(voffset)}), got {shown(w.vmax_v)}", ("faults", "ir_vmax"), ("ir", f"{w.pair}_voffset_v"))
    _check_sums(cfg, ctx)


def _check_sums(cfg: BenchConfig, ctx: Provenance) -> None:
    """What several keys add up to: the latency of a fix, and the change of the wind."""
    f = cfg.faults
    for i, w in enumerate(f.gps_latency):   # windows of a kind do not overlap
        if not cfg.gps.latency_s + w.extra_s < 1:
            raise ctx.error(f"[[faults.gps_latency]] #{i + 1}", "extra_s", f"expected a number < 1 - [gps] latency_s "
                            f"({fmt(cfg.gps.latency_s)}): the fix must stay younger than the previous one, got "
                            f"{shown(w.extra_s)}", ("faults", "gps_latency"), ("gps", "latency_s"))
    for axis in ("north_mps", "east_mps", "down_mps"):
        change = (abs(sum(getattr(w, axis) for w in f.wind_step)) + sum(abs(getattr(w, axis)) for w in f.wind_gust))
        if change > WIND_CHANGE_MAX_MPS:
            raise ctx.error("[faults]", f"wind_step/wind_gust {axis}", f"expected the steps and gusts to change the "
                            f"wind by at most {fmt(WIND_CHANGE_MAX_MPS)} m/s, got up to {fmt(change)} m/s",
                            ("faults", "wind_step"), ("faults", "wind_gust"))


def _check_overlaps(windows: tuple, kind: str, by: tuple, ctx: Provenance, section: str = "faults") -> None:
    for i, a in enumerate(windows):
        for j in range(i):
            b = windows[j]
            same_target = all(getattr(a, k) == getattr(b, k) or "both" in (getattr(a, k), getattr(b, k))
                              or "all" in (getattr(a, k), getattr(b, k)) for k in by)
            if same_target and a.start_s < b.end_s and b.start_s < a.end_s:
                raise ctx.error(f"[[{section}.{kind}]] #{i + 1}", "start_s",
                                f"expected no overlap with #{j + 1} ({fmt(b.start_s)} to {fmt(b.end_s)} s), "
                                f"got {fmt(a.start_s)} to {fmt(a.end_s)} s", (section, kind))

def firmware_differs_from_listing(cfg: BenchConfig) -> list[str]:
    """The ``[firmware]`` build constants that differ from the Appendix C listing.

    Returns
    -------
    list of str
        One ``"[firmware] key = value (listing: value)"`` line per difference; empty for
        the listing's build.
    """
    listing = FirmwareConfig()
    out = []
    for name in FirmwareConfig.__struct_fields__:
        ours, theirs = getattr(cfg.firmware, name), getattr(listing, name)
        if ours != theirs:
            out.append(f"[firmware] {name} = {toml_value(ours)} (listing: {toml_value(theirs)})")
    return out


def config_warnings(cfg: BenchConfig) -> list[str]:
    """Legal but suspicious settings, one message each (the bench prints them, runs on).

    Covers a scenario origin, path or start that differs from the firmware build, a
    uart0 rate the emulated firmware was not built for, waypoints the firmware divides
    by zero on, and faults scheduled after the end of the run.
    """
    sc, fw, src = cfg.scenario, cfg.firmware, cfg.source or "<config>"
    out = []
    if (sc.origin_lat_deg, sc.origin_lon_deg) != (fw.origin_lat_deg, fw.origin_lon_deg):
        out.append(f"{src}: [scenario] origin ({fmt(sc.origin_lat_deg)}, {fmt(sc.origin_lon_deg)}) differs from "
                   f"the firmware's ({fmt(fw.origin_lat_deg)}, {fmt(fw.origin_lon_deg)}): the board computes "
                   "positions from another origin than the host")
    if sc.waypoints != fw.waypoints:
        out.append(f"{src}: [scenario] waypoints differ from [firmware] waypoints: cross-track error is scored "
                   "against a path the firmware does not fly")
    n0, e0 = fw.waypoints[0]
    if math.hypot(sc.start_north_m - n0, sc.start_east_m - e0) > START_OFFSET_WARN_M:
        out.append(f"{src}: [scenario] start ({fmt(sc.start_north_m)}, {fmt(sc.start_east_m)}) m is not at the "
                   f"firmware's first waypoint ({fmt(n0)}, {fmt(e0)}) m")
    if sc.start_alt_msl_m != fw.h_d_m:
        out.append(f"{src}: [scenario] start_alt_msl_m = {fmt(sc.start_alt_msl_m)} differs from [firmware] "
                   f"h_d_m = {fw.h_d_m}")
    assert sc.start_alt_msl_m is not None  # load_config fills it from [firmware] h_d_m
    if sc.start_alt_msl_m <= sc.ground_alt_msl_m:
        out.append(f"{src}: [scenario] the start altitude {fmt(sc.start_alt_msl_m)} m is not above the ground "
                   f"(ground_alt_msl_m = {fmt(sc.ground_alt_msl_m)} m): the run ends at once with a ground impact")
    elif fw.h_d_m <= sc.ground_alt_msl_m:
        out.append(f"{src}: [firmware] h_d_m = {fw.h_d_m} m is not above the ground ([scenario] ground_alt_msl_m = "
                   f"{fmt(sc.ground_alt_msl_m)} m): the firmware's set point flies the aircraft into it")
    if cfg.board.kind == "serial" and not cfg.board.io:
        # Without io the host cannot send R: the board keeps its state between runs.
        out.append(f"{src}: [board] io is not set: the host cannot reset the board (R), so a run starts "
                   "from whatever state the last one left (waypoint index, calibration): power-cycle it first")
    if cfg.board.kind == "emulated" and cfg.board.baud != LISTING_UART0_BAUD:
        out.append(f"{src}: [board] baud = {cfg.board.baud}: the listing sets UART0 to {LISTING_UART0_BAUD} baud "
                   "(UBR0 = 3, UMCTL0 = 0x4A from ACLK); the emulated board is taken to be built for the new rate")
    for i in range(len(fw.waypoints) - 1):
        if fw.waypoints[i] == fw.waypoints[i + 1]:
            out.append(f"{src}: [firmware] waypoints {i} and {i + 1} coincide: the firmware divides 0 by 0 on that "
                       "leg (NaN commands)")
    for f in cfg.faults.schedule():
        if f["start_s"] >= sc.duration_s:
            out.append(f"{src}: [[faults.{f['kind']}]] at {fmt(f['start_s'])} s is after the end of the run "
                       f"({fmt(sc.duration_s)} s): never injected")
    pilot = cfg.pilot
    for i, w in enumerate(pilot.override):
        if w.start_s >= sc.duration_s:
            out.append(f"{src}: [[pilot.override]] #{i + 1} at {fmt(w.start_s)} s is after the end of the run "
                       f"({fmt(sc.duration_s)} s): the switch stays on")
    if pilot.stick and pilot.mode != "script":
        out.append(f'{src}: [[pilot.stick]] entries are flown only with [pilot] mode = "script" (mode is '
                   f'"{pilot.mode}")')
    if cfg.board.kind == "model" and (pilot.override or fw.override_isr):
        out.append(f"{src}: [board] kind = \"model\": the design board has no handler for the remote-pilot line "
                   "(the pilot's sticks still reach the FS-8)")
    if cfg.board.kind == "serial" and firmware_differs_from_listing(cfg):
        out.append(f"{src}: [firmware] differs from the listing; with a serial board it only sets what the host "
                   "expects (the flashed firmware decides)")
    return out
