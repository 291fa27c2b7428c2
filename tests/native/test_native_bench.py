"""The native board in the whole bench: hil run, its findings, coverage and timing proxy,
failures and their exit statuses, the O0/O2 check, real time, a sweep and the pytest
plugin, each with a firmware written here (tests/native/firmwares)."""
from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from tests.native.conftest import FIRMWARES, needs_gcc

pytestmark = needs_gcc
ROOT = Path(__file__).resolve().parents[2]
RECORD = f"{FIRMWARES / 'record.c'} {FIRMWARES / 'record_fields.c'}"


def hil(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "hil", *args], capture_output=True, text=True, cwd=ROOT,
                          env={**os.environ, **(env or {})}, timeout=600)


def native_run(out: Path, firmware: str, *sets: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return hil("run", "bench.toml", "--board", "native", "--set", f"board.firmware={json.dumps(firmware)}",
               "--set", "scenario.duration_s=20", "--set", "output.plots=false", "--out", str(out), "--quiet",
               *[a for s in sets for a in ("--set", s)], env=env)


@pytest.fixture(scope="module")
def cache_env(tmp_path_factory) -> dict:
    return {"HIL_NATIVE_CACHE": str(tmp_path_factory.mktemp("native-cache"))}


@pytest.fixture(scope="module")
def checked_run(tmp_path_factory, cache_env):
    out = tmp_path_factory.mktemp("runs") / "checked"
    proc = native_run(out, RECORD, "board.sanitize=true", "board.coverage=true", env=cache_env)
    return proc, out


def test_a_native_run_flies_and_decodes_a_record_per_fix(checked_run):
    proc, out = checked_run
    assert proc.returncode in (0, 1), proc.stderr      # complete: the FS-8 alone switches no waypoint
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] and summary["epochs"] == 20
    rows = (out / "epochs.csv").read_text().splitlines()[1:]
    header = (out / "epochs.csv").read_text().splitlines()[0].split(",")
    records = [int(r.split(",")[header.index("tlm_records")]) for r in rows]
    assert sum(records) >= 18     # one record per fix once the first fix is in (record.c)


def test_the_hello_and_the_properties_name_the_build(checked_run):
    _, out = checked_run
    hello = next(line for line in (out / "io.log").read_text().splitlines() if " < H " in f" {line}")
    name = hello.split()[3]
    assert name.startswith("native-") and len(name) == len("native-") + 12 and hello.endswith(" 1 lockstep")
    props = json.loads((out / "properties.json").read_text())
    assert props["firmware_build"] == name and props["board"] == "native"


def test_the_summary_has_the_timing_proxy_and_the_coverage(checked_run):
    _, out = checked_run
    native = json.loads((out / "summary.json").read_text())["native"]
    isrs = native["timing_proxy"]["isrs"]
    assert set(isrs) == {"sentence_rx", "codes_ready"}
    # One RX interrupt per byte on uart0 (uart0-rx.bin), one ADC12 interrupt per 0.1 s.
    assert isrs["sentence_rx"]["runs"] == len((out / "uart0-rx.bin").read_bytes())
    assert abs(isrs["codes_ready"]["runs"] - 10 * (20 + 0.5)) <= 2
    assert isrs["sentence_rx"]["worst_blocks"] >= isrs["sentence_rx"]["median_blocks"] > 0
    cov = native["coverage"]
    assert set(cov["files"]) == {"record.c", "record_fields.c"}
    # Every line runs in flight; the buffer guard's other branch (a sentence past 95
    # bytes) never does.
    assert cov["line_percent"] > 50 and 0 < cov["branch_percent"] < 100
    text = (out / "coverage.txt").read_text()
    assert "record_fields.c" in text and "TOTAL" in text


def test_sanitizer_and_coverage_leave_the_bytes_as_they_are(checked_run, tmp_path, cache_env):
    _, out = checked_run
    plain = tmp_path / "plain"
    proc = native_run(plain, RECORD, env=cache_env)
    assert proc.returncode in (0, 1), proc.stderr
    sha = [json.loads((d / "summary.json").read_text())["uart0_tx_sha256"] for d in (out, plain)]
    assert sha[0] == sha[1]
    again = tmp_path / "again"
    native_run(again, RECORD, env=cache_env)
    assert (again / "uart0-tx.bin").read_bytes() == (plain / "uart0-tx.bin").read_bytes()
    assert (again / "io.log").read_text().splitlines()[1:] == (plain / "io.log").read_text().splitlines()[1:]


def test_a_crashing_firmware_is_a_board_failure_naming_signal_and_function(tmp_path, cache_env):
    out = tmp_path / "crash"
    proc = native_run(out, str(FIRMWARES / "crash.c"), env=cache_env)
    assert proc.returncode == 3, proc.stderr
    log = (out / "board-stderr.log").read_text()
    assert "SIGSEGV" in log and "in write_null" in log
    assert json.loads((out / "summary.json").read_text())["passed"] is False


def test_a_firmware_that_does_not_compile_is_exit_2_with_file_and_line(tmp_path, cache_env):
    proc = native_run(tmp_path / "bad", str(FIRMWARES / "syntax_error.c"), env=cache_env)
    assert proc.returncode == 2
    assert "syntax_error.c:5: error: expected ';'" in proc.stderr and "Traceback" not in proc.stderr


def test_no_compiler_is_exit_2_saying_what_to_install(tmp_path):
    proc = native_run(tmp_path / "nocc", str(FIRMWARES / "uart_echo.c"),
                      env={"CC": "no-such-gcc", "HIL_NATIVE_CACHE": str(tmp_path / "cache")})
    assert proc.returncode == 2
    assert "no C compiler" in proc.stderr and "apt-get install gcc" in proc.stderr


def test_kind_native_without_firmware_is_a_configuration_error(tmp_path):
    proc = hil("run", "bench.toml", "--board", "native", "--out", str(tmp_path / "x"))
    assert proc.returncode == 2 and "[board] firmware" in proc.stderr


_LOG = """\
$GPGGA,183000,3333.8820,N,10152.6780,W,1,08,0.9,992.0,M,-24.0,M,,*4A
$GPVTG,090,T,,M,055.0,N,0101.9,K*4E
$GPGGA,183001,3333.8820,N,10152.6600,W,1,08,0.9,992.0,M,-24.0,M,,*4E
$GPVTG,090,T,,M,055.0,N,0101.9,K*4E
"""


def test_check_reports_where_o0_and_o2_part(tmp_path, cache_env):
    log = tmp_path / "two.nmea"
    log.write_text(_LOG)
    proc = subprocess.run([sys.executable, "-m", "firmware_model", "native", "check",
                           str(FIRMWARES / "flag_not_volatile.c"), "--nmea", str(log)],
                          capture_output=True, text=True, env={**os.environ, **cache_env}, timeout=300)
    assert proc.returncode == 1, proc.stderr
    lines = proc.stdout.splitlines()
    # At O0 main answers each sentence's '*' with 'A' (0x41); at O2 it never does.
    assert "-O0: summary: 2 bursts, 4 bytes on TXBUF0" in lines[0]
    assert "-O2: summary: 2 bursts, 0 bytes on TXBUF0" in lines[1]
    assert "part at output line" in lines[2] and "TX0 41" in lines[3]


def test_check_of_a_firmware_that_does_not_depend_on_the_optimiser_agrees(tmp_path, cache_env):
    log = tmp_path / "two.nmea"
    log.write_text(_LOG)
    proc = subprocess.run([sys.executable, "-m", "firmware_model", "native", "check",
                           str(FIRMWARES / "uart_echo.c"), "--nmea", str(log)],
                          capture_output=True, text=True, env={**os.environ, **cache_env}, timeout=300)
    assert proc.returncode == 0 and "give the same" in proc.stdout


def test_real_time_on_an_injected_clock(build_firmware):
    """firmware-model serve --realtime with a native build: the clock drives Timer A and
    the ADC12 (adc_dac.c's DAC frame comes at the first OUT1 rise, 1639 ticks)."""
    from firmware_model.native.board import NativeBoard
    from firmware_model.serve import BoardServer
    from tests.link.test_serve import Clock, FakeLink
    board = NativeBoard(build_firmware("adc_dac").directory)
    board.set_analog_inputs(0.0, 1.65, 0.0, 0.0)
    board.power_on()
    clock, uart0, io = Clock(), FakeLink(), FakeLink()
    server = BoardServer(board, uart0, io, clock=clock)
    server.hello()
    clock.now_s = server._t0_s + 1638 / 32768
    assert server.step_realtime()
    assert b"D " not in bytes(io.written)
    clock.now_s = server._t0_s + 1639 / 32768
    assert server.step_realtime()
    lines = bytes(io.written).decode().splitlines()
    code = round(4095 * 1.65 / 3.3)
    assert lines[0].startswith("H native-") and lines[0].endswith(" 1 realtime")
    assert f"D ef {code >> 8:02x}" in lines and f"D ef {code & 0xFF:02x}" in lines


def test_a_sweep_of_native_runs_merges_their_coverage(tmp_path, cache_env):
    sweep = tmp_path / "native.toml"
    sweep.write_text(f"""base = "{ROOT / 'bench.toml'}"
[sweep]
name = "native-coverage"
mode = "list"
set = ["board.kind='native'", "board.firmware='{RECORD}'", "board.coverage=true",
       "scenario.duration_s=10"]
[[sweep.param]]
key = "wind.east_mps"
values = [0.0, 3.0]
""")
    proc = hil("sweep", str(sweep), "--out", str(tmp_path / "out"), "--workers", "1", "--no-plots", env=cache_env)
    summary = json.loads((tmp_path / "out" / "sweep.json").read_text())
    assert summary["coverage"]["runs"] == 2, proc.stderr
    assert summary["coverage"]["line_percent"] > 50 and 0 < summary["coverage"]["branch_percent"] < 100
    assert (tmp_path / "out" / "coverage.txt").is_file()


def test_the_pytest_plugin_flies_a_native_firmware(tmp_path, cache_env):
    (tmp_path / "bench.toml").write_text((ROOT / "bench.toml").read_text())
    (tmp_path / "test_mine.py").write_text("""
def test_my_firmware_sends_records(hil_run):
    result = hil_run(set={"scenario.duration_s": 8, "output.plots": False})
    assert result.summary["native"]["build"].startswith("native-")
    assert result.summary["telemetry_records"] >= 6
""")
    firmware = [a for f in shlex.split(RECORD) for a in ("--hil-firmware", f)]
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--hil-board", "native",
                           *firmware, "test_mine.py"], capture_output=True, text=True, cwd=tmp_path,
                          env={**os.environ, **cache_env}, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
