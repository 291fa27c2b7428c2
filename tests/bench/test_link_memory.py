"""``board.link = "memory"``: the board in the host's process gives the run a pty board
process gives, byte for byte (docs/architecture.md, "Links").

The reference is not a stored value but the pty run itself, flown here from the same
configuration: the two differ only in the pipe, so any difference at all (tolerance:
none, the files are compared as bytes) is a defect of the in-memory link or of the
synchronous server.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from hil.boards import BoardFailure, InProcessBoard
from hil.config import load_config
from hil.link import LinkError
from hil.link import io_protocol as iop
from hil.runner import run_bench

ROOT = Path(__file__).resolve().parents[2]
FIRMWARES = ROOT / "tests" / "native" / "firmwares"
#: Every output of a run whose bytes do not depend on the wall clock or the run directory.
SAME_BYTES = ("io.log", "epochs.csv", "states.csv", "uart0-tx.bin", "uart0-rx.bin", "gps.nmea",
              "board-stderr.log", "track.kml", "track.gpx")
#: summary.json fields that are wall-clock figures or the board's process id.
WALL_FIELDS = ("pid", "wall_seconds", "real_time_factor", "startup_seconds")


def _summary_without_wall(path: Path) -> dict:
    def scrub(x):
        if isinstance(x, dict):
            return {k: scrub(v) for k, v in x.items() if k not in WALL_FIELDS and not k.startswith(("timing", "lateness"))}
        if isinstance(x, list):
            return [scrub(v) for v in x]
        return x
    return scrub(json.loads(path.read_text()))


def _fly_both(tmp_path: Path, config: Path, sets: list) -> tuple[Path, Path]:
    dirs = []
    for link in ("pty", "memory"):
        cfg = load_config(config, [*sets, f"board.link={link}", "output.plots=false"])
        result = run_bench(cfg, tmp_path / link)
        assert result.error is None, result.error
        dirs.append(tmp_path / link)
    return dirs[0], dirs[1]


def _assert_same(pty: Path, memory: Path) -> None:
    a, b = _summary_without_wall(pty / "summary.json"), _summary_without_wall(memory / "summary.json")
    assert b["uart0_tx_sha256"] == a["uart0_tx_sha256"]
    assert b["complete"] and a["complete"]
    for name in SAME_BYTES:
        if (pty / name).exists() or (memory / name).exists():
            assert (memory / name).read_bytes() == (pty / name).read_bytes(), name
    assert b == a


@pytest.mark.parametrize("config", ["bench.toml", *sorted(p.name for p in (ROOT / "scenarios").glob("*.toml"))])
def test_memory_link_gives_the_pty_runs_bytes(tmp_path, config):
    path = ROOT / config if config == "bench.toml" else ROOT / "scenarios" / config
    pty, memory = _fly_both(tmp_path, path, [])
    _assert_same(pty, memory)


def test_memory_link_with_faults_and_pilot_line(tmp_path):
    """uart0 garbage both ways (runs written as handed over, not ahead) and the pilot line's
    G edges: the exchange's other paths."""
    pty, memory = _fly_both(tmp_path, ROOT / "bench.toml", [
        "scenario.duration_s=40", "firmware.override_isr=true", "pilot.override=[{start_s=15.0, end_s=22.0}]",
        'faults.uart_garbage=[{t_s=5.5, nbytes=200, direction="rx"}, {t_s=25.0, nbytes=150, direction="tx"}]'])
    _assert_same(pty, memory)


@pytest.mark.skipif(shutil.which("gcc") is None, reason="the native board needs gcc")
def test_memory_link_native_board(tmp_path, monkeypatch):
    """A native firmware (tests/native/firmwares/record.c) loaded with ctypes into the
    host's process answers as its board process does; native.json is written at its stop."""
    monkeypatch.setenv("HIL_NATIVE_CACHE", str(tmp_path / "cache"))
    sources = f"{FIRMWARES / 'record.c'} {FIRMWARES / 'record_fields.c'}"
    pty, memory = _fly_both(tmp_path, ROOT / "bench.toml", [
        'board.kind="native"', f'board.firmware="{sources}"', f'board.cflags="-I {FIRMWARES}"',
        "scenario.duration_s=30"])
    _assert_same(pty, memory)
    stats_pty, stats_mem = (json.loads((d / "native.json").read_text()) for d in (pty, memory))
    assert stats_mem["timing_proxy"] == stats_pty["timing_proxy"]


def test_memory_board_that_is_not_answered_fails_at_once(tmp_path):
    """A barrier for uart0 bytes never written: a pty board would wait until the watchdog;
    the board in this process cannot be written to by anyone else, so the failure is
    immediate and says what happened."""
    board = InProcessBoard(timeout_s=3600.0, stderr_path=tmp_path / "board-stderr.log")
    try:
        assert board.hello is not None and board.hello.lockstep
        board.send_io_lines([iop.sync_line(5)])
        with pytest.raises((BoardFailure, LinkError)):
            board.collect(acks=1)
        assert "uart0 bytes the host never wrote" in (board.exit_status() or "")
    finally:
        board.close()


def test_memory_board_refuses_a_bad_build(tmp_path):
    with pytest.raises(BoardFailure, match="unknown build constant"):
        InProcessBoard('{"no_such_constant": 1}')


def test_hil_run_link_option(tmp_path):
    """``hil run --link memory``: no board process (no pid), and the run's properties
    say the link was changed from the file's."""
    import subprocess
    import sys
    proc = subprocess.run([sys.executable, "-m", "hil", "run", str(ROOT / "bench.toml"), "--link", "memory",
                           "--set", "scenario.duration_s=5", "--set", "output.plots=false", "--quiet",
                           "--out", str(tmp_path / "run")], capture_output=True, text=True, timeout=120)
    assert proc.returncode in (0, 1), proc.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["complete"] and summary["board"]["pid"] is None
    changes = json.loads((tmp_path / "run" / "properties.json").read_text())["config_changes"]
    assert changes["board.link"] == {"file": "pty", "run": "memory"}
    bad = subprocess.run([sys.executable, "-m", "hil", "run", str(ROOT / "bench.toml"), "--link", "socket"],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "--link" in bad.stderr
