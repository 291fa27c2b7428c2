"""bench.toml schema, validation, overrides and the generated reference."""
import math
import re
from pathlib import Path

import pytest
from hypothesis import given, strategies as st

from hil import config
from hil.config import (ConfigError, CriteriaConfig, config_warnings, default_config, firmware_differs_from_listing,
                        load_config, loads_config, to_toml)

ROOT = Path(__file__).resolve().parents[1]

# The thesis square (Appendix C initWaypoints, thesis ch. 7.4), typed from the listing.
THESIS_SQUARE = ((0, 0), (400, 0), (400, 400), (0, 400), (0, 0), (400, 0), (400, 400), (0, 400), (0, 0))


def all_keys():
    """(section, key) of every scalar key and ("section.kind", key) of every window key."""
    for name, cls in config.SECTIONS.items():
        for k in config.keys_of(cls).values():
            yield name, k.name
            if k.item is not None:
                for g in config.keys_of(k.item):
                    yield f"{name}.{k.name}", g


def test_defaults_are_the_thesis_scenario():
    cfg = default_config()
    sc, fw = cfg.scenario, cfg.firmware
    assert sc.duration_s == 130.0            # mainScript.m tspan = [0,130]
    assert sc.start_airspeed_mps == 27.88    # mainScript.m VcI
    assert (fw.origin_lat_deg, fw.origin_lon_deg) == (33.5647, -101.878)   # listing, west negative here
    assert fw.waypoints == THESIS_SQUARE
    assert fw.h_d_m == 992
    assert fw.kp_roll == 3 * 0.5 and fw.kp_pitch == 0.025 and fw.ki_pitch == 0.003
    assert (fw.max_bank_deg, fw.max_pitch_deg, fw.switch_threshold) == (45, 10, 0.8)
    assert (fw.vmax_v, fw.voffset_v, fw.tau_m, fw.vf_exponent) == (3.0, 1.65, 20, 5)
    # derived defaults follow the firmware build
    assert (sc.origin_lat_deg, sc.origin_lon_deg, sc.waypoints) == (33.5647, -101.878, THESIS_SQUARE)
    assert sc.start_alt_msl_m == 992.0
    # Appendix B attitudeStabilization gains and limits
    cp = cfg.copilot
    assert (cp.roll_kp, cp.roll_ki, cp.roll_kd, cp.pitch_kp, cp.pitch_ki, cp.pitch_kd) == (1, 0.5, 0, 10, 1, 1)
    assert (cp.aileron_limit_deg, cp.elevator_limit_deg) == (45, 60)
    assert not cfg.faults.any() and cfg.faults.schedule() == []
    assert firmware_differs_from_listing(cfg) == []
    assert config_warnings(cfg) == []


def test_repo_bench_toml_is_the_default_and_lists_every_key():
    text = (ROOT / "bench.toml").read_text()
    assert load_config(ROOT / "bench.toml") == default_config()
    for section, name in all_keys():
        if "." in section:
            line = re.search(rf"^#   \[\[{re.escape(section)}\]\] (.*)$", text, re.M)
            assert line and name in line.group(1), f"[[{section}]] {name} not listed in bench.toml"
            continue
        assert f"[{section}]" in text
        if config.keys_of(config.SECTIONS[section])[name].base == "windows":
            assert f"[[{section}.{name}]]" in text
        else:
            assert re.search(rf"^(# )?{name} = ", text, re.M), f"[{section}] {name} missing from bench.toml"


def test_sections_are_frozen():
    cfg = default_config()
    with pytest.raises(AttributeError):
        cfg.gps.pos_noise_m = 3.0
    with pytest.raises(AttributeError):
        cfg.faults = None


def test_ints_accepted_for_numbers_and_stored_as_float():
    cfg = loads_config("[scenario]\nduration_s = 60\n[wind]\nnorth_mps = -3")
    assert cfg.scenario.duration_s == 60.0 and isinstance(cfg.scenario.duration_s, float)
    assert cfg.wind.north_mps == -3.0


@pytest.mark.parametrize("text, message", [
    ("[gps]\npos_noise_m = -1", "bench.toml: [gps] pos_noise_m: expected a number in [0, 1000], got -1"),
    ("[gps]\npos_noise_m = \"2\"", 'bench.toml: [gps] pos_noise_m: expected a number in [0, 1000], got "2"'),
    ("[gps]\npos_noise_m = true", "bench.toml: [gps] pos_noise_m: expected a number in [0, 1000], got true"),
    ("[gps]\npos_noise_m = nan", "bench.toml: [gps] pos_noise_m: expected a number in [0, 1000], got nan"),
    ("[gps]\npos_noise = 1", 'bench.toml: [gps] pos_noise: unknown key (did you mean "pos_noise_m"?)'),
    ("[gsp]\nhdop = 1", "bench.toml: [gsp]: unknown section (did you mean [gps]?)"),
    ("gps = 3", "bench.toml: [gps]: expected a table, got 3"),
    ("[scenario]\nduration_s = -5", "[scenario] duration_s: expected a number in [1, 172800], got -5"),
    ("[scenario]\nduration_s = 0", "[scenario] duration_s: expected a number in [1, 172800], got 0"),
    ("[scenario]\nseed = 1.5", "[scenario] seed: expected an integer in [0, 9223372036854775807], got 1.5"),
    ("[scenario]\nstart_utc = \"25:00:00\"", '[scenario] start_utc: expected a time "HH:MM:SS", got "25:00:00"'),
    ("[scenario]\nstart_date = \"2009-02-30\"", '[scenario] start_date: expected a date "YYYY-MM-DD"'),
    ("[scenario]\nstart_heading_deg = 360", "[scenario] start_heading_deg: expected a number in [0, 360), got 360"),
    ("[scenario]\ndt_s = 0.015", "[scenario] dt_s: expected a step that divides 1 s"),
    ("[scenario]\ndt_s = 0.05", "[scenario] dt_s: expected a number in [0.001, 0.02], got 0.05"),
    ("[ir]\nupdate_hz = 7", "[ir] update_hz: expected a rate that divides the step rate 1/dt_s = 100 Hz"),
    ("[output]\nstates_rate_hz = 200", "[output] states_rate_hz: expected a rate that divides"),
    ("[ir]\nroll_voffset_v = 3.2", "[ir] roll_vmax_v: expected a number in (0, 3.3] > roll_voffset_v (3.2), got 3.0"),
    ("[firmware]\nwaypoints = [[0, 0]]",
     "[firmware] waypoints: expected an array of 2 to 15 [north_m, east_m] number pairs, each in [-20000, 20000], "
     "got [[0, 0]]"),
    ("[firmware]\nwaypoints = [[0, 0], [20001, 0]]", "[firmware] waypoints: expected an array of 2 to 15"),
    ("[firmware]\nwaypoints = [[0, 0], [1, 2, 3]]", "[firmware] waypoints: expected an array of 2 to 15"),
    ("[firmware]\nwaypoints = [" + ", ".join(["[0, 0]"] * 16) + "]", "[firmware] waypoints: expected"),
    ("[firmware]\nh_d_m = 992.5", "[firmware] h_d_m: expected an integer in [-32768, 32767], got 992.5"),
    ("[firmware]\nframing = \"framed\"", '[firmware] framing: expected one of "listing", "table-7.1", got "framed"'),
    ("[board]\nbaud = 9601", "[board] baud: expected one of 300, 600, 1200, 2400, 4800, 9600, 19200"),
    ("[board]\nbaud = 14400", "[board] baud: expected one of 300, 600"),
    ("[board]\nkind = \"serial\"", '[board] uart0: expected a port path or pyserial URL when kind = "serial", got ""'),
    ("[board]\nkind = \"serial\"\nuart0 = \"/dev/ttyUSB0\"\ncommand_source = \"dac\"", "[board] io: expected"),
    ("[aircraft]\nthrust = \"full\"", '[aircraft] thrust: expected "trim" or a number in [0, 50], got "full"'),
    ("[criteria]\ncross_track_max_m = -1", "[criteria] cross_track_max_m: expected a number in [0, 100000] or false, got -1"),
    ("[criteria]\nmin_waypoint_switches = true", "[criteria] min_waypoint_switches: expected an integer in [0, 100000] or false, got true"),
    ("[faults]\ngps_dropout = 1",
     "[faults] gps_dropout: expected an array of tables ([[faults.gps_dropout]]), got 1"),
    ("[faults]\nuart_rx_loss_rate = 1.5", "[faults] uart_rx_loss_rate: expected a number in [0, 1], got 1.5"),
    ("[[faults.gps_dropout]]\nstart_s = 30\nend_s = 20",
     "[[faults.gps_dropout]] #1 end_s: expected a number in [0, 172800] > start_s (30), got 20"),
    ("[[faults.gps_dropout]]\nstart_s = 30\nend_s = 30", "[[faults.gps_dropout]] #1 end_s: expected a number in [0, 172800] > start_s (30), got 30"),
    ("[[faults.gps_dropout]]\nend_s = 3", "[[faults.gps_dropout]] #1 start_s: missing, expected a number in [0, 172800]"),
    ("[[faults.gps_dropout]]\nstart_s = 1\nmode = \"off\"", '#1 mode: expected one of "no-fix", "silence", got "off"'),
    ("[[faults.gps_glitch]]\nstart_s = 1\nnorth = 5", '[[faults.gps_glitch]] #1 north: unknown key (did you mean "north_m"?)'),
    ("[[faults.board_reset]]\nt_s = -1", "[[faults.board_reset]] #1 t_s: expected a number in [0, 172800], got -1"),
    ("[[faults.ir_bias]]\nstart_s = 1\nend_s = 5\n[[faults.ir_bias]]\nstart_s = 3",
     "[[faults.ir_bias]] #2 start_s: expected no overlap with #1 (1 to 5 s), got 3 to 130 s"),
    ("[[faults.uart_cut]]\nstart_s = 1\nend_s = 5\ndirection = \"rx\"\n[[faults.uart_cut]]\nstart_s = 4\nend_s = 6",
     "[[faults.uart_cut]] #2 start_s: expected no overlap with #1"),
])
def test_bad_values_name_file_key_and_expectation(text, message):
    with pytest.raises(ConfigError) as e:
        loads_config(text, "bench.toml")
    assert message in str(e.value)
    assert str(e.value).startswith("bench.toml")


def test_windows_on_different_targets_may_overlap():
    cfg = loads_config('[[faults.ir_bias]]\nstart_s = 1\npair = "roll"\nbias_v = 0.1\n'
                       '[[faults.ir_bias]]\nstart_s = 1\npair = "pitch"\nbias_v = -0.1\n'
                       '[[faults.uart_cut]]\nstart_s = 1\nend_s = 2\ndirection = "rx"\n'
                       '[[faults.uart_cut]]\nstart_s = 1\nend_s = 2\ndirection = "tx"\n')
    assert [w.pair for w in cfg.faults.ir_bias] == ["roll", "pitch"]
    assert len(cfg.faults.uart_cut) == 2


def test_syntax_error_names_line_and_column():
    with pytest.raises(ConfigError, match=r"^bench\.toml: line 3, column 7: TOML syntax error"):
        loads_config("[gps]\nhdop = 1\nbad = = 2\n", "bench.toml")


def test_unreadable_file(tmp_path):
    missing = tmp_path / "none.toml"
    with pytest.raises(ConfigError, match=re.escape(str(missing)) + ": cannot read"):
        load_config(missing)
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\xff\xfe[gps]")
    with pytest.raises(ConfigError, match="not UTF-8"):
        load_config(binary)


def test_overrides_parse_toml_values_and_bare_strings(tmp_path):
    path = tmp_path / "b.toml"
    path.write_text("[gps]\npos_noise_m = 1\n")
    cfg = load_config(path, ["gps.pos_noise_m=2", "scenario.duration_s=60",
                             "firmware.waypoints=[[0,0],[400,0]]", "board.kind=serial",
                             "board.uart0=/dev/ttyUSB0", "output.plots=false"])
    assert cfg.gps.pos_noise_m == 2.0
    assert cfg.scenario.duration_s == 60.0
    assert cfg.firmware.waypoints == ((0, 0), (400, 0))
    assert cfg.scenario.waypoints == ((0, 0), (400, 0))   # follows the firmware build
    assert (cfg.board.kind, cfg.board.uart0, cfg.output.plots) == ("serial", "/dev/ttyUSB0", False)
    assert firmware_differs_from_listing(cfg) == [
        "[firmware] waypoints = [[0.0, 0.0], [400.0, 0.0]] (listing: [[0.0, 0.0], [400.0, 0.0], [400.0, 400.0], "
        "[0.0, 400.0], [0.0, 0.0], [400.0, 0.0], [400.0, 400.0], [0.0, 400.0], [0.0, 0.0]])"]


def test_overrides_apply_in_order_and_replace_fault_tables():
    cfg = loads_config("[[faults.gps_dropout]]\nstart_s = 1\nend_s = 2\n", overrides=[
        "gps.hdop=3", "gps.hdop=4", 'faults.gps_dropout=[{start_s=30, end_s=35, mode="silence"}]'])
    assert cfg.gps.hdop == 4.0
    assert cfg.faults.gps_dropout == (config.GpsDropout(start_s=30.0, end_s=35.0, mode="silence"),)


@pytest.mark.parametrize("override, message", [
    ("gps.pos_noise_m=-1", "bench.toml, --set gps.pos_noise_m=-1: [gps] pos_noise_m: expected a number in [0, 1000], got -1"),
    ("gpz.hdop=1", "bench.toml, --set gpz.hdop=1: [gpz]: unknown section (did you mean [gps]?)"),
    ("gps.hdp=1", 'bench.toml, --set gps.hdp=1: [gps] hdp: unknown key (did you mean "hdop"?)'),
    ("scenario.duration_s=abc", 'expected a number in [1, 172800], got "abc"'),
    ("nope", "--set nope: expected SECTION.KEY=VALUE"),
    ("a.b.c=1", "--set a.b.c=1: expected SECTION.KEY=VALUE"),
])
def test_bad_overrides(override, message):
    with pytest.raises(ConfigError) as e:
        loads_config("", "bench.toml", [override])
    assert message in str(e.value)


@given(st.floats(allow_nan=False, allow_infinity=False, width=64))
def test_noise_override_accepted_iff_in_range(x):
    try:
        cfg = loads_config("", "b", [f"gps.pos_noise_m={x!r}"])
    except ConfigError as e:
        assert not 0 <= x <= 1000 and "expected a number in [0, 1000]" in str(e)
    else:
        assert 0 <= x <= 1000 and cfg.gps.pos_noise_m == x


def test_derived_defaults_follow_firmware_unless_set():
    cfg = loads_config("[firmware]\nh_d_m = 1000\norigin_lat_deg = 30.0")
    assert cfg.scenario.start_alt_msl_m == 1000.0 and cfg.scenario.origin_lat_deg == 30.0
    assert config_warnings(cfg) == []
    assert firmware_differs_from_listing(cfg) == ["[firmware] origin_lat_deg = 30.0 (listing: 33.5647)",
                                                  "[firmware] h_d_m = 1000 (listing: 992)"]
    cfg = loads_config("[scenario]\nstart_alt_msl_m = 900\norigin_lon_deg = -101.0\n"
                       "waypoints = [[0, 0], [100, 0]]\nstart_north_m = 50")
    warnings = "\n".join(config_warnings(cfg))
    assert "start_alt_msl_m = 900 differs from [firmware] h_d_m = 992" in warnings
    assert "origin (33.5647, -101) differs from the firmware's (33.5647, -101.878)" in warnings
    assert "[scenario] waypoints differ from [firmware] waypoints" in warnings
    assert "start (50, 0) m is not at the firmware's first waypoint (0, 0) m" in warnings


def test_other_warnings():
    cfg = loads_config("[board]\nbaud = 4800\n[firmware]\nwaypoints = [[0, 0], [0, 0], [100, 0]]\n"
                       "[[faults.board_reset]]\nt_s = 200", "b.toml")
    warnings = config_warnings(cfg)
    assert len(warnings) == 3, warnings
    assert "listing sets UART0 to 9600 baud" in warnings[0]
    assert "waypoints 0 and 1 coincide" in warnings[1]
    assert "[[faults.board_reset]] at 200 s is after the end of the run (130 s)" in warnings[2]


def test_criteria_false_disables():
    cfg = loads_config("[criteria]\ncross_track_max_m = false\nmin_waypoint_switches = false\n"
                       "altitude_rms_max_m = 3")
    assert cfg.criteria.cross_track_max_m is None and cfg.criteria.min_waypoint_switches is None
    assert cfg.criteria.altitude_rms_max_m == 3.0
    assert cfg.criteria.cross_track_rms_max_m == CriteriaConfig().cross_track_rms_max_m   # left out: default stays


def test_fault_windows_schedule():
    cfg = loads_config("""
[scenario]
duration_s = 100
[faults]
uart_tx_bitflip_rate = 1e-4
[[faults.gps_glitch]]
start_s = 50
end_s = 52
north_m = 30
[[faults.gps_dropout]]
start_s = 20
end_s = 25
[[faults.ir_vmax]]
start_s = 0
pair = "pitch"
vmax_v = 2.5
[[faults.wind_step]]
t_s = 40
east_mps = 5
""")
    f = cfg.faults
    assert f.gps_dropout[0].mode == "no-fix" and f.gps_dropout[0].end_s == 25.0
    assert f.ir_vmax[0].end_s == 100.0   # open window: to the end of the run
    assert f.gps_glitch[0] == config.GpsGlitch(start_s=50.0, end_s=52.0, north_m=30.0, east_m=0.0, up_m=0.0)
    kinds = [(d["kind"], d["start_s"], d["end_s"]) for d in f.schedule()]
    assert kinds == [("ir_vmax", 0.0, 100.0), ("uart_tx_bitflip_rate", 0.0, None), ("gps_dropout", 20.0, 25.0),
                     ("wind_step", 40.0, 40.0), ("gps_glitch", 50.0, 52.0)]
    assert f.schedule()[1]["rate"] == 1e-4
    assert f.schedule()[3]["east_mps"] == 5.0


def test_to_toml_round_trip():
    cfg = loads_config("""
[criteria]
cross_track_max_m = false
[scenario]
name = "a \\"quoted\\" name"
[board]
kind = "serial"
uart0 = "spy:///dev/ttyUSB0?file=log.txt"
[[faults.uart_garbage]]
t_s = 12.5
nbytes = 7
direction = "tx"
[[faults.gps_time_decimals]]
start_s = 1
""", overrides=["gps.pos_noise_m=0.1", "firmware.waypoints=[[0,0],[1e3,-2.5]]"])
    text = to_toml(cfg)
    back = loads_config(text)
    assert back == cfg
    assert "origin_lat_deg = 33.5647" in text   # derived values written out


def test_doc_reference_is_current_and_complete():
    doc = (ROOT / "docs" / "configuration.md").read_text()
    assert config.doc_with_reference(doc) == doc, "run: python -m hil.config --write-doc docs/configuration.md"
    for section, name in all_keys():
        heading = f"### [{section}]" if "." not in section else f"#### [[{section}]]"
        part = doc.split(heading, 1)[1]
        assert f"| `{name}` |" in part.split("\n###", 1)[0], (section, name)


def test_every_key_has_help_and_numbers_have_units():
    for section, name in all_keys():
        sec, _, kind = section.partition(".")
        cls = config.keys_of(config.SECTIONS[sec])[kind].item if kind else config.SECTIONS[sec]
        k = config.keys_of(cls)[name]
        if k.base == "windows":
            continue
        assert k.doc, (section, name)
        if name.endswith(("_m", "_s", "_deg", "_v", "_hz", "_mps", "_us")):
            assert k.unit, (section, name)


def test_check_value_rejects_infinite_bounds():
    # inf is a TOML float; no key accepts it
    with pytest.raises(ConfigError, match=r"\[wind\] north_mps: expected a number in \[-25, 25\], got inf"):
        loads_config("[wind]\nnorth_mps = inf")
    assert math.isfinite(default_config().scenario.duration_s)


def test_write_doc_to_a_missing_file_is_one_line_not_a_traceback(tmp_path, capsys):
    from hil.config.cli import main
    assert main(["--write-doc", str(tmp_path / "nowhere" / "configuration.md")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "configuration.md" in err and "No such file" in err
