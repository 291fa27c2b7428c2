"""Every value within a range the bench can run, refused at load time (exit 2, one line).

Each case used to pass validation and then crash, hang or go NaN (issue: "Every value
within a range, checked at load time").
"""
import datetime
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from firmware_model.build import FirmwareBuild, _INT16
from firmware_model.serve import build_from_json
from hil import compose, config
from hil.cli import main
from hil.config import ConfigError, loads_config

ROOT = Path(__file__).resolve().parents[1]
BENCH = str(ROOT / "bench.toml")


def refused(*overrides, text=""):
    with pytest.raises(ConfigError) as e:
        loads_config(text, "bench.toml", overrides)
    return str(e.value)


# (--set, the message's "[section] key: expected ..." part)
CASES = [
    ("scenario.start_airspeed_mps=1e6", "[scenario] start_airspeed_mps: expected a number in [18, 40], got 1000000.0"),
    ("scenario.start_airspeed_mps=1e-9", "[scenario] start_airspeed_mps: expected a number in [18, 40], got 1e-09"),
    ("firmware.h_d_m=40000", "[firmware] h_d_m: expected an integer in [-32768, 32767], got 40000"),
    ("firmware.tau_m=70000", "[firmware] tau_m: expected an integer in [1, 32767], got 70000"),
    ("aircraft.thrust=1e308", '[aircraft] thrust: expected "trim" or a number in [0, 50], got 1e+308'),
    ("scenario.dt_s=1e-9", "[scenario] dt_s: expected a number in [0.001, 0.02], got 1e-09"),
    ("scenario.duration_s=1e9", "[scenario] duration_s: expected a number in [1, 172800], got 1000000000.0"),
    ("faults.uart_garbage=[{t_s=1, nbytes=1e9}]",
     "[[faults.uart_garbage]] #1 nbytes: expected an integer in [1, 4096], got 1000000000"),
    ("board.board_timeout_s=1e300", "[board] board_timeout_s: expected a number in [0.1, 3600], got 1e+300"),
    ("ir.update_hz=1e-300", "[ir] update_hz: expected a number in [1, 1000], got 1e-300"),
    ("gps.hdop=0.3", "[gps] hdop: expected a number in [0.5, 99.9], got 0.3"),
    ("firmware.kp_roll=1e39", "[firmware] kp_roll: expected a number in [0, 150], got 1e+39"),
    ("wind.north_mps=1e6", "[wind] north_mps: expected a number in [-25, 25], got 1000000.0"),
    ("faults.ir_vmax=[{start_s=1, pair=\"pitch\", vmax_v=1.6}]",
     "[[faults.ir_vmax]] #1 vmax_v: expected a number > [ir] pitch_voffset_v (1.6), got 1.6"),
    ("faults.ir_bias=[{start_s=1, end_s=5}, {start_s=3}]",
     "[[faults.ir_bias]] #2 start_s: expected no overlap with #1 (1 to 5 s), got 3 to 130 s"),

    ("faults.wind_step=[{t_s=1, north_mps=8}, {t_s=2, north_mps=8}]",
     "[faults] wind_step/wind_gust north_mps: expected the steps and gusts to change the wind by at most 10 m/s, "
     "got up to 16 m/s"),
    ("scenario.start_date=9999-12-31", '[scenario] start_date: expected a date "YYYY-MM-DD" from 1980-01-06 to '
     "2079-12-31, got 9999-12-31"),
    ("scenario.start_utc=18:30:00.5", '[scenario] start_utc: expected a time "HH:MM:SS", got 18:30:00.500000'),
]


@pytest.mark.parametrize("override, message", CASES)
def test_out_of_range_names_file_set_section_and_key(override, message):
    assert refused(override) == f"bench.toml, --set {override}: {message}"


@pytest.mark.parametrize("override, message", CASES[:4] + CASES[14:15])
def test_hil_run_exits_2_with_one_line(tmp_path, override, message):
    result = CliRunner().invoke(main, ["run", BENCH, "--out", str(tmp_path / "run"), "--set", override])
    assert result.exit_code == 2
    assert result.stderr == f"hil: {BENCH}, --set {override}: {message}\n"
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("override, message", [
    ("gps.hdp=1", '[gps] hdp: unknown key (did you mean "hdop"?)'),
    ("gps.hdop=fast", '[gps] hdop: expected a number in [0.5, 99.9], got "fast"'),
    ("gps.hdop=[1,", '[gps] hdop: expected a number in [0.5, 99.9], got "[1,"'),
    ("gps", "expected SECTION.KEY=VALUE"),
    ("gps.hdop.x=1", "expected SECTION.KEY=VALUE"),
    ("gsp.hdop=1", "[gsp]: unknown section (did you mean [gps]?)"),
])
def test_a_bad_set_exits_2_with_one_line(tmp_path, override, message):
    result = CliRunner().invoke(main, ["run", BENCH, "--out", str(tmp_path / "run"), "--set", override])
    assert result.exit_code == 2
    assert result.stderr.count("\n") == 1 and message in result.stderr and "Traceback" not in result.stderr


def test_latency_and_its_fault_stay_under_a_second():
    assert refused("gps.latency_s=0.5", "faults.gps_latency=[{start_s=1, extra_s=0.6}]") == (
        "bench.toml, --set faults.gps_latency=[{start_s=1, extra_s=0.6}]: [[faults.gps_latency]] #1 extra_s: "
        "expected a number < 1 - [gps] latency_s (0.5): the fix must stay younger than the previous one, got 0.6")
    assert loads_config("", "b", ["gps.latency_s=0.5", "faults.gps_latency=[{start_s=1, extra_s=0.49}]"])


def test_an_overlap_in_the_file_names_no_set():
    text = "[[faults.ir_bias]]\nstart_s = 1\nend_s = 5\n[[faults.ir_bias]]\nstart_s = 3\n"
    assert refused(text=text).startswith("bench.toml: [[faults.ir_bias]] #2 start_s: expected no overlap")


def test_a_derived_default_is_always_in_its_own_range():
    # [scenario] origin, path and start altitude follow [firmware]: every firmware value
    # must be a valid scenario value, so the scenario's ranges hold the firmware's.
    for k in config.keys_of(config.ScenarioConfig).values():
        if k.x("derived"):
            src = config.keys_of(config.FirmwareConfig)[k.x("derived").split(".")[1]]
            m, n = k.meta, src.meta
            if k.base == "points":
                assert n.min_length >= m.min_length and n.max_length <= m.max_length
            else:
                assert m.ge <= n.ge and n.le <= m.le, k.name


def test_a_cross_key_check_names_the_set_of_either_key():
    assert refused("ir.roll_voffset_v=3.2").startswith("bench.toml, --set ir.roll_voffset_v=3.2: [ir] roll_vmax_v:")
    assert refused("scenario.dt_s=0.02", text="[ir]\nupdate_hz = 20\n").startswith(
        "bench.toml, --set scenario.dt_s=0.02: [ir] update_hz: expected a rate that divides the step rate")
    assert refused("ir.pitch_voffset_v=2.5", text="[[faults.ir_vmax]]\nstart_s = 1\npair = \"pitch\"\n"
                   "vmax_v = 2.4\n").startswith("bench.toml, --set ir.pitch_voffset_v=2.5: [[faults.ir_vmax]] #1")


def test_native_toml_date_and_time_are_accepted():
    cfg = loads_config("[scenario]\nstart_date = 2010-03-04\nstart_utc = 06:07:08\n")
    assert cfg.scenario.start_date == datetime.date(2010, 3, 4)
    assert cfg.scenario.start_utc == datetime.time(6, 7, 8)
    gps = compose.gps_config(cfg)
    assert (gps.start_date, gps.start_utc_s) == (datetime.date(2010, 3, 4), 6 * 3600 + 7 * 60 + 8)
    # strings as before, and the same values
    assert loads_config('[scenario]\nstart_date = "2010-03-04"\nstart_utc = "06:07:08"\n') == cfg
    assert "got 2010-03-04T00:00:00" in refused(text="[scenario]\nstart_date = 2010-03-04T00:00:00\n")
    assert 'expected a time "HH:MM:SS", got 06:07:08+00:00' in refused(text='[scenario]\nstart_utc = "06:07:08Z"\n')


def test_every_numeric_key_has_a_range():
    for section, cls in config.SECTIONS.items():
        tables = [cls] + [k.item for k in config.keys_of(cls).values() if k.item is not None]
        for c in tables:
            for k in config.keys_of(c).values():
                if k.base in (float, int) and not k.choices:
                    m = k.meta
                    assert (m.ge is not None or m.gt is not None) and (m.le is not None or m.lt is not None), \
                        (section, c.__name__, k.name)


def test_the_doc_lists_every_range():
    doc = (ROOT / "docs" / "configuration.md").read_text()
    ranges = doc.split("### Ranges", 1)[1]
    for section, cls in config.SECTIONS.items():
        for k in config.keys_of(cls).values():
            if config.range_text(k):
                assert f"| `[{section}] {k.name}` | {config._md(config.range_text(k))} |" in ranges, (section, k.name)


# The board's build: integers are 16-bit C ints (firmware_model/build.py _INT16), floats
# binary32 (numpy's float32 is IEEE 754 binary32).
def test_integer_build_constants_stay_in_the_boards_int16():
    assert (config.C_INT_MIN, config.C_INT_MAX) == (_INT16.start, _INT16.stop - 1)
    assert config.FLT_MAX == float(np.finfo(np.float32).max)
    for k in config.keys_of(config.FirmwareConfig).values():
        if k.base is int:
            assert _INT16.start <= k.meta.ge and k.meta.le < _INT16.stop, k.name
            for end in (k.meta.ge, k.meta.le):   # both ends build on the board
                build_from_json(compose.firmware_build_json(loads_config("", "t", [f"firmware.{k.name}={end}"])))
            assert refused(f"firmware.{k.name}={k.meta.le + 1}")
            if k.meta.le == config.C_INT_MAX:
                # what the host refuses at load time, the board refuses too
                target = [t for t, _ in k.targets if t.startswith("build.")][0][len("build."):]
                with pytest.raises(ValueError, match="16-bit C int"):
                    FirmwareBuild(**{target: k.meta.le + 1})
        elif k.base is float:
            for bound in (k.meta.ge, k.meta.gt, k.meta.le, k.meta.lt):
                assert bound is None or math.isfinite(np.float32(bound)), k.name
